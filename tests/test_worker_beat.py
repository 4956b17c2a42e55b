"""A finished job never looks lost: it posts its outcome while its beat still runs (a real rq worker, a real Valkey,
the order read off Valkey's own MONITOR stream, so nothing here depends on timing)."""

from __future__ import annotations

import threading

import pytest
import redis
from rq import Queue
from rq.serializers import JSONSerializer

from ga import EvaluationRequest
from worker import jobs, keys
from worker.protocol import EVALUATE, EvaluationBatch, EvaluationJob, RunnerChoice, job_id
from worker.rqworker import make_worker
from worker.runners import SimulatorRunner

STOP = "test-monitor-stop"


def _commands_during(connection: redis.Redis, action) -> list[str]:
    """Every command Valkey executed while `action` ran, in order (on a connection of its own with no read timeout:
    MONITOR waits as long as the server is quiet)."""
    seen: list[str] = []
    ready = threading.Event()
    kwargs = connection.connection_pool.connection_kwargs
    where = {k: kwargs[k] for k in ("host", "port", "db", "username", "password") if k in kwargs}
    watcher = redis.Redis(**where, socket_timeout=None)  # MONITOR may wait on a quiet server: no read timeout

    def watch() -> None:
        with watcher.monitor() as monitor:
            ready.set()
            for entry in monitor.listen():
                seen.append(entry["command"])
                if STOP in entry["command"]:
                    return

    thread = threading.Thread(target=watch, daemon=True)
    thread.start()
    assert ready.wait(30)
    connection.ping()  # MONITOR is registered once a command after it shows up
    action()
    connection.echo(STOP)
    thread.join(30)
    watcher.close()
    assert not thread.is_alive(), "MONITOR never saw the end marker"
    return seen


@pytest.mark.filterwarnings("error::pytest.PytestUnhandledThreadExceptionWarning")
def test_the_outcome_is_posted_before_the_beat_is_deleted(clean_redis):
    request = EvaluationRequest(candidate=0, generation=0, attempt=0, seed=1, params={"Vis/MinInliers": 15})
    job = EvaluationJob(study="s1", job_id=job_id("s1", request), request=request, setup=2, runner=RunnerChoice())
    jobs.configure({"simulator": SimulatorRunner()})
    queue = Queue(keys.queue_name("simulator"), connection=clean_redis, serializer=JSONSerializer)
    queue.enqueue(EVALUATE, EvaluationBatch.of([job]).model_dump(mode="json"), job_id=job.job_id, result_ttl=0)
    worker = make_worker(clean_redis, ["simulator"], "simple")

    commands = _commands_during(clean_redis, lambda: worker.work(burst=True))

    outcome, beat = keys.job_outcome("default", job.job_id), keys.job_beat("default", job.job_id)
    posted = next(i for i, c in enumerate(commands) if c.startswith(f"SET {outcome}"))
    stopped = next(i for i, c in enumerate(commands) if c.startswith("DEL") and beat in c)
    assert posted < stopped
    assert clean_redis.get(beat) is None and clean_redis.get(outcome) is not None
