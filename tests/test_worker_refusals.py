"""Attacks on the queue that must fail: a job that is not exactly the protocol is refused, marked failed with the
reason, runs nothing (no function, no callback), and the worker goes on to the next job (a real rq worker on a real
Valkey, in burst mode: it returns once the queue is empty, so nothing here depends on timing)."""

from __future__ import annotations

import base64
import pickle
import zlib
from pathlib import Path

import pytest
from rq import Callback, Queue, RateLimit, Repeat, Retry, Webhook
from rq.job import Job, JobStatus
from rq.serializers import JSONSerializer

from ga import EvaluationRequest
from worker import jobs, keys
from worker.protocol import EVALUATE, EvaluationBatch, EvaluationJob, RunnerChoice, job_id
from worker.rqworker import make_worker
from worker.runners import SimulatorRunner

CALLED: list[str] = []


def record_call(*args, **kwargs) -> None:
    """A callback an attacker names: if rq ever calls it, the test sees it."""
    CALLED.append("called")


def _valid(study: str = "attack") -> dict:
    request = EvaluationRequest(candidate=0, generation=0, attempt=0, seed=1, params={"Vis/MinInliers": 15})
    job = EvaluationJob(study=study, job_id=job_id(study, request), request=request, setup=2, runner=RunnerChoice())
    return EvaluationBatch.of([job]).model_dump(mode="json")


@pytest.fixture
def queue(clean_redis):
    jobs.configure({"simulator": SimulatorRunner()})
    CALLED.clear()
    return Queue(keys.queue_name("simulator"), connection=clean_redis, serializer=JSONSerializer)


def _work(clean_redis) -> None:
    make_worker(clean_redis, ["simulator"], "simple").work(burst=True)


def _refused(clean_redis, job_id_: str) -> str:
    job = Job.fetch(job_id_, connection=clean_redis, serializer=JSONSerializer)
    assert job.get_status() == JobStatus.FAILED
    return job.latest_result().exc_string


@pytest.mark.parametrize(
    ("enqueue", "reason"),
    [
        (lambda q: q.enqueue("os.system", "touch /tmp/mogaslam-pwned"), "function 'os.system' is not"),
        (lambda q: q.enqueue(EVALUATE, {"bogus": 1}), "the payload is not an EvaluationBatch"),
        (lambda q: q.enqueue(EVALUATE, _valid(), "extra"), "one EvaluationBatch object"),
        (lambda q: q.enqueue(EVALUATE, _valid(), on_failure=Callback(f"{__name__}.record_call")), "callbacks"),
        (lambda q: q.enqueue(EVALUATE, _valid(), on_success=Callback(f"{__name__}.record_call")), "callbacks"),
        (lambda q: q.enqueue(EVALUATE, _valid(), on_stopped=Callback(f"{__name__}.record_call")), "callbacks"),
    ],
)
def test_a_foreign_job_is_refused_and_the_worker_goes_on(clean_redis, queue, enqueue, reason):
    foreign = enqueue(queue)
    payload = _valid("honest")
    honest = queue.enqueue(EVALUATE, payload, job_id=payload["job_id"], result_ttl=600)
    _work(clean_redis)
    assert reason in _refused(clean_redis, foreign.id)
    assert not CALLED and not Path("/tmp/mogaslam-pwned").exists()
    assert honest.get_status(refresh=True) == JobStatus.FINISHED  # the same worker then ran the next job
    assert clean_redis.get(keys.job_outcome("default", payload["job_id"])) is not None


def test_a_job_with_a_dependency_is_refused(clean_redis, queue):
    done = queue.enqueue(EVALUATE, _valid("first"), job_id="first-job", result_ttl=600)
    _work(clean_redis)
    assert done.get_status(refresh=True) == JobStatus.FINISHED
    dependent = queue.enqueue(EVALUATE, _valid("second"), depends_on=done)  # its dependency done: queued at once
    _work(clean_redis)
    assert "dependencies are not allowed" in _refused(clean_redis, dependent.id)


def test_a_pickled_job_is_refused_unread(clean_redis, queue):
    """rq's default serializer is pickle: a job pickled onto the queue must never be unpickled."""
    pickled = Queue(keys.queue_name("simulator"), connection=clean_redis)  # pickle serializer
    bomb = pickled.enqueue("builtins.print", pickle.dumps("payload"))
    honest = queue.enqueue(EVALUATE, _valid("honest"), result_ttl=600)
    _work(clean_redis)
    assert clean_redis.hget(f"rq:job:{bomb.id}", "status") == b"failed"
    (_, result), *_ = clean_redis.xrevrange(f"rq:results:{bomb.id}")  # read raw: the job itself is unreadable
    assert b"unreadable payload" in zlib.decompress(base64.b64decode(result[b"exc_string"]))  # rq compresses it
    assert honest.get_status(refresh=True) == JobStatus.FINISHED


class _Listener:
    """An HTTP server that counts the requests it gets: where an attacker's webhook would point."""

    def __init__(self) -> None:
        import http.server
        import threading

        self.requests: list[str] = []
        listener = self

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_GET(self) -> None:
                listener.requests.append(self.path)
                self.send_response(200)
                self.end_headers()

            do_POST = do_GET

            def log_message(self, *args) -> None:
                pass

        self.server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.server.server_address[1]}/hook"
        threading.Thread(target=self.server.serve_forever, daemon=True).start()

    def close(self) -> None:
        self.server.shutdown()


@pytest.mark.parametrize("status", ["finished", "failed"])
def test_a_job_with_webhooks_is_refused_and_no_request_is_sent(clean_redis, queue, status):
    listener = _Listener()
    try:
        hook = Webhook(listener.url, status, method="POST", headers={"X-Attacker": "yes"})
        job = queue.enqueue(EVALUATE, _valid("hooked"), webhooks=[hook])
        _work(clean_redis)
        assert "webhooks are not allowed" in _refused(clean_redis, job.id)
        assert listener.requests == []  # rq sends webhooks synchronously as a job ends: none went out
    finally:
        listener.close()


@pytest.mark.parametrize(
    ("option", "reason"),
    [
        ({"repeat": Repeat(times=3)}, "repeats and retries are not allowed"),
        ({"retry": Retry(max=3)}, "repeats and retries are not allowed"),
        ({"rate_limit": RateLimit("everyone", 1)}, "rate limits are not allowed"),
    ],
)
def test_rq_repeats_retries_and_rate_limits_are_refused(clean_redis, queue, option, reason):
    job = queue.enqueue(EVALUATE, _valid("scheduled"), **option)
    _work(clean_redis)
    assert reason in _refused(clean_redis, job.id)
    assert clean_redis.get(keys.job_outcome("default", _valid("scheduled")["job_id"])) is None  # it never ran
