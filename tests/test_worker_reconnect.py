"""A worker that lost Valkey mid-job comes back as a new rq worker, and its previous self is gone: not registered
(else /workers and /healthz count it beside its successor until its beat lapses) and not subscribed (else every
reconnection leaves a pub/sub thread behind); its job's beat thread lives through the loss. A real Valkey, stopped
from inside the job and started again once the worker says it is waiting: events, not timing.

A worker whose registration expired while Valkey was down registers again; and a worker asked to stop while idle
stops (it used to take rq's exit for a lost Valkey and start again)."""

from __future__ import annotations

import logging
import signal
import threading

import pytest
import redis
from conftest import free_port, wait_until
from rq import Queue, Worker
from rq.command import send_shutdown_command
from rq.serializers import JSONSerializer

from ga import EvaluationRequest
from mogaslam.embedded import start_valkey
from worker import jobs, keys
from worker.identity import worker_name
from worker.protocol import EVALUATE, EvaluationBatch, EvaluationJob, RunnerChoice, job_id
from worker.rqworker import make_worker, serve
from worker.runners import Runner

NAME = "reconnecting"
USER = "default"
"""Every client of a Valkey without users is `default`: rq names its workers `default.<name>` (worker.identity)."""


class _StopsValkey(Runner):
    """Stops Valkey (gracefully: its AOF keeps the worker's registration) while the job runs."""

    name = "simulator"

    def __init__(self, server) -> None:
        self.server = server

    def run(self, job: EvaluationJob):
        self.server.stop()
        raise RuntimeError("Valkey went away")


class _Waiting(logging.Handler):
    """Sets `event` once serve() logs that Redis is unreachable: the old worker has quit."""

    def __init__(self) -> None:
        super().__init__()
        self.event = threading.Event()

    def emit(self, record: logging.LogRecord) -> None:
        if "Redis unreachable" in record.getMessage():
            self.event.set()


def _enqueue_one(connection: redis.Redis) -> None:
    request = EvaluationRequest(candidate=0, generation=0, attempt=0, seed=1, params={"Vis/MinInliers": 15})
    job = EvaluationJob(study="s1", job_id=job_id("s1", request), request=request, setup=2, runner=RunnerChoice())
    queue = Queue(keys.queue_name("simulator"), connection=connection, serializer=JSONSerializer)
    queue.enqueue(EVALUATE, EvaluationBatch.of([job]).model_dump(mode="json"), job_id=job.job_id, result_ttl=0)


@pytest.fixture
def waiting() -> _Waiting:
    handler, logger = _Waiting(), logging.getLogger("worker.rqworker")
    logger.addHandler(handler)
    yield handler
    logger.removeHandler(handler)


def _channel(worker: str) -> str:
    return f"rq:pubsub:{worker}"  # rq's command channel of a worker


def _subscribers(connection: redis.Redis, channel: str) -> int:
    return dict(connection.pubsub_numsub(channel))[channel.encode()]


def _waits_for_jobs(connection: redis.Redis, name: str) -> bool:
    """Registered, subscribed and with its signal handlers installed: rq does all that before its first wait."""
    return any(w.name == name and w.get_state() == "idle" for w in Worker.all(connection=connection))


@pytest.mark.filterwarnings("error::pytest.PytestUnhandledThreadExceptionWarning")  # the beat thread must not die
def test_a_reconnected_worker_leaves_no_trace_of_its_previous_self(tmp_path, waiting):
    port, data, successor = free_port(), tmp_path / "valkey", worker_name(USER, f"{NAME}-1")
    servers = [start_valkey(data, port)]
    connection = redis.Redis(port=port)
    stop, seen = threading.Event(), {}

    def restart_and_look() -> None:
        """Starts Valkey again once the worker waits for it, looks at the registrations once the successor is in,
        and shuts the successor down (rq's shutdown command: a SIGINT to this process, which rq's handler takes)."""
        if not waiting.event.wait(120):
            stop.set()
            return
        servers.append(start_valkey(data, port))
        wait_until(lambda: _waits_for_jobs(connection, successor), 60, "the successor")
        seen["registered"] = {w.name for w in Worker.all(connection=connection)}
        seen["subscribed"] = _subscribers(connection, _channel(worker_name(USER, NAME)))
        send_shutdown_command(connection, successor)

    jobs.configure({"simulator": _StopsValkey(servers[0])})
    helper = threading.Thread(target=restart_and_look, daemon=True)
    try:
        _enqueue_one(connection)
        helper.start()
        serve(connection, ["simulator"], "simple", name=NAME, stop=stop)
        helper.join(60)
        assert seen["registered"] == {successor}
        assert seen["subscribed"] == 0
    finally:
        stop.set()
        jobs.configure({})
        if len(servers) > 1:  # the first one the job stopped
            servers[-1].stop()


def test_an_idle_worker_asked_to_stop_stops(processes, clean_redis):
    worker = processes.worker("--name", "asked")
    wait_until(lambda: _waits_for_jobs(clean_redis, worker_name(USER, "asked")), 60, "the worker")
    worker.send_signal(signal.SIGTERM)
    assert worker.wait(timeout=60) == 0
    assert "starting a new worker" not in (processes.logs / "worker-0.log").read_text()


def test_a_worker_whose_registration_expired_registers_again(clean_redis):
    worker = make_worker(clean_redis, ["simulator"], "simple", name="forgotten")
    worker.register_birth()
    worker.set_state("idle")
    clean_redis.delete(worker.key)  # its TTL ran out while Valkey was down (expiry times are absolute)
    assert Worker.all(connection=clean_redis) == []  # rq forgets it; the worker itself would serve on unseen

    worker.heartbeat()

    [seen] = Worker.all(connection=clean_redis)
    expected = (worker_name(USER, "forgotten"), [keys.queue_name("simulator")], "idle")
    assert (seen.name, seen.queue_names(), seen.get_state()) == expected
    assert 0 < clean_redis.ttl(worker.key) <= worker.worker_ttl + 60
    clean_redis.hset(worker.key, "pid", -1)
    worker.heartbeat()  # still registered: the heartbeat writes nothing else
    assert clean_redis.hget(worker.key, "pid") == b"-1"
