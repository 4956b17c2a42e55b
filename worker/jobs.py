"""The rq job function: evaluate a batch of candidates with the named runner, beating while it runs.

A job may run more than once (a worker lost mid-run is retried elsewhere, and the lost one may still finish);
the controller keeps the first result per (generation, candidate, attempt), so a duplicate is harmless.
"""

from __future__ import annotations

import contextlib
import logging
import os
import socket
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

import redis
from rq import get_current_job
from rq.job import Job
from rq.timeouts import JobTimeoutException, UnixSignalDeathPenalty

from worker import keys
from worker.identity import whoami
from worker.keys import BEAT_TTL_S
from worker.protocol import ERROR_CHARS, EvaluationBatch, EvaluationJob, EvaluationOutcome
from worker.repeats import run_repeated
from worker.runners import BUILTIN_RUNNERS, Runner

BEAT_INTERVAL_S = 2.0

log = logging.getLogger(__name__)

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
def beating(connection: redis.Redis | None, key: str) -> Iterator[None]:
    """Refresh the job's beat `key` every BEAT_INTERVAL_S from a thread while the body runs.

    On success the beat is deleted after the body, which posts the outcome first: the controller never sees a
    started job with neither beat nor outcome (it would call it lost). On an exception the beat is left to expire
    (BEAT_TTL_S): rq marks the job failed meanwhile, so the controller records the real reason, not "lost"."""
    if connection is None:
        yield
        return
    stop = threading.Event()
    connection.set(key, "1", ex=BEAT_TTL_S)

    def beat() -> None:
        """Beats on through a lost Redis: a blip shorter than BEAT_TTL_S costs a long run nothing."""
        while not stop.wait(BEAT_INTERVAL_S):
            with contextlib.suppress(redis.exceptions.RedisError):
                connection.set(key, "1", ex=BEAT_TTL_S)

    thread = threading.Thread(target=beat, name=f"beat-{key}", daemon=True)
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
    """rq entry point: an EvaluationBatch's JSON in; each member's EvaluationOutcome posted as it finishes.

    A member's outcome goes to its own key under this worker's Valkey user (no rq result fetch), echoing the job
    it ran and the controller's seal over it (api.seal), so the controller collects a batch with one MGET and a
    worker lost mid-batch loses only the members it had not finished. A member that
    raises is posted as failed with its reason and the batch goes on; the controller is woken once, after the last
    member (it collects a batch when its last member is in). Only a timeout or a runner this worker lacks fails
    the whole job.
    """
    batch = EvaluationBatch.model_validate(payload)
    runner = offered().get(batch.runner.name)
    if runner is None:
        raise LookupError(f"this worker does not offer runner {batch.runner.name!r} (it offers {sorted(offered())})")
    current = get_current_job()
    worker = (current.worker_name if current is not None else None) or f"{socket.gethostname()}:{os.getpid()}"
    user = whoami(current.connection) if current is not None else ""
    jobs = batch.jobs()
    with beating(current.connection if current is not None else None, keys.job_beat(user, batch.job_id)):
        for index, (member, job) in enumerate(zip(batch.members, jobs, strict=True)):
            outcome = _evaluate_one(runner, job, batch.member_timeout_s)
            outcome = outcome.model_copy(update={"worker": worker, "job": job, "seal": member.seal})
            if current is not None:  # posted while the beat still runs: see beating()
                _post(current, keys.job_outcome(user, job.job_id), outcome, wake=index == len(jobs) - 1)
    return {"evaluated": len(jobs)}


def _evaluate_one(runner: Runner, job: EvaluationJob, timeout_s: int | None) -> EvaluationOutcome:
    """One member's run, timed and within its time limit; an exception becomes the member's failure (what a
    traceback's last line says). A timeout of the whole rq job is not caught: it ends the batch."""
    started_at, started = time.time(), time.perf_counter()
    try:
        with _time_limit(timeout_s):
            outcome = run_repeated(runner, job) if job.repeats > 1 else runner.run(job)
    except MemberTimeout:
        outcome = EvaluationOutcome(error=f"timed out after {timeout_s} s (the study's evaluation_timeout_s)")
    except JobTimeoutException:
        raise
    except Exception as exc:
        outcome = EvaluationOutcome(error=f"{type(exc).__name__}: {exc}"[-ERROR_CHARS:])
    return outcome.model_copy(update={"started_at": started_at, "duration_s": time.perf_counter() - started})


class MemberTimeout(Exception):
    """One member overran its time limit (raised by SIGALRM, as rq's own job timeout is)."""


def _time_limit(seconds: int | None) -> contextlib.AbstractContextManager:
    """SIGALRM after `seconds`, where signals can be had (the worker's main thread, or its work horse's); it
    replaces rq's alarm for the whole job, which every member's own then bounds."""
    if seconds is None or threading.current_thread() is not threading.main_thread():
        return contextlib.nullcontext()
    return UnixSignalDeathPenalty(seconds, MemberTimeout)


POST_ATTEMPTS = 5


def _post(batch: Job, key: str, outcome: EvaluationOutcome, wake: bool) -> None:
    """Post a member's outcome (and, after a batch's last member, a wake) only while its batch's rq job exists:
    the controller deletes the job of a batch it declared lost and retried, and that batch's worker, back from a
    partition, then posts nothing (its outcome would never be collected). A transaction watching the job's hash,
    not a Lua script: a worker user may run no script at all. rq writing the hash meanwhile only means a retry."""
    with batch.connection.pipeline() as pipe:
        for _ in range(POST_ATTEMPTS):
            try:
                pipe.watch(batch.key)
                if not pipe.exists(batch.key):
                    return
                pipe.multi()
                pipe.set(key, outcome.model_dump_json(), ex=keys.OUTCOME_TTL_S)
                if wake:
                    keys.wake(pipe)
                pipe.execute()
                return
            except redis.WatchError:
                continue
        log.warning("job %s: its hash kept changing; outcome for %s not posted", batch.id, key)


__all__ = ["EvaluationOutcome", "configure", "evaluate", "offered"]
