"""The rq job function: evaluate one candidate with the named runner, beating while it runs.

A job may run more than once (a worker lost mid-run is retried elsewhere, and the lost one may still finish);
the controller keeps the first result per (generation, candidate, attempt), so a duplicate is harmless.
"""

from __future__ import annotations

import os
import socket
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

from rq import get_current_job

from worker import keys
from worker.protocol import EvaluationJob, EvaluationOutcome
from worker.repeats import run_repeated
from worker.runners import BUILTIN_RUNNERS, Runner

BEAT_INTERVAL_S = 2.0
BEAT_TTL_S = 6
"""A job whose beat is missing for this long is declared lost by the controller (worker SIGKILLed, partitioned)."""

_runners: dict[str, Runner] = {}


def configure(runners: dict[str, Runner]) -> None:
    """The runners this worker process offers (set by `mogaslam worker`; the simulator by default)."""
    _runners.clear()
    _runners.update(runners)


def offered() -> dict[str, Runner]:
    if not _runners:
        configure({name: cls() for name, cls in BUILTIN_RUNNERS.items()})
    return _runners


@contextmanager
def beating(job_id: str) -> Iterator[None]:
    """Refresh the job's beat key every BEAT_INTERVAL_S from a thread while the body runs.

    On success the beat is deleted after the body, which posts the outcome first: the controller never sees a
    started job with neither beat nor outcome (it would call it lost). On an exception the beat is left to expire
    (BEAT_TTL_S): rq marks the job failed meanwhile, so the controller records the real reason, not "lost"."""
    current = get_current_job()
    connection = current.connection if current is not None else None
    if connection is None:
        yield
        return
    key, stop = keys.job_beat(job_id), threading.Event()
    connection.set(key, "1", ex=BEAT_TTL_S)

    def beat() -> None:
        while not stop.wait(BEAT_INTERVAL_S):
            connection.set(key, "1", ex=BEAT_TTL_S)

    thread = threading.Thread(target=beat, name=f"beat-{job_id}", daemon=True)
    thread.start()
    try:
        yield
    except BaseException:
        stop.set()
        thread.join()
        raise
    stop.set()
    thread.join()
    connection.delete(key)


def evaluate(payload: dict) -> dict:
    """rq entry point: EvaluationJob JSON in, EvaluationOutcome JSON out. Exceptions fail the job.

    The outcome is also posted to the job's outcome key and the controller woken, in one round trip, so the
    controller collects every finished job with one MGET instead of one rq result fetch each.
    """
    job = EvaluationJob.model_validate(payload)
    runner = offered().get(job.runner.name)
    if runner is None:
        raise LookupError(f"this worker does not offer runner {job.runner.name!r} (it offers {sorted(offered())})")
    started = time.perf_counter()
    current = get_current_job()
    worker = (current.worker_name if current is not None else None) or f"{socket.gethostname()}:{os.getpid()}"
    with beating(job.job_id):
        outcome = run_repeated(runner, job) if job.repeats > 1 else runner.run(job)
        outcome = outcome.model_copy(update={"worker": worker, "duration_s": time.perf_counter() - started})
        if current is not None:  # posted while the beat still runs: see beating()
            with current.connection.pipeline() as pipe:
                pipe.set(keys.job_outcome(job.job_id), outcome.model_dump_json(), ex=keys.OUTCOME_TTL_S)
                pipe.lpush(keys.WAKE, 1)
                pipe.ltrim(keys.WAKE, 0, 63)
                pipe.execute()
    return outcome.model_dump()


__all__ = ["EvaluationOutcome", "configure", "evaluate", "offered"]
