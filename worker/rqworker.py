"""mogaslam's rq workers: JSON-serialised, allow-listed, tuned for quick recovery.

Two classes, chosen by measurement (bench/queue_overhead.py): `simple` runs jobs in the worker process (no fork, a few
ms per job), `fork` runs each in a forked work horse (isolation, ~20 ms per job). Both refuse, before rq runs or
imports anything for it, a job that is not exactly the protocol: another function (rq would import and run any
dotted path a job names), success/failure/stopped callbacks (rq would import and call those too), webhooks (rq
would send HTTP requests to the job's URLs), dependencies, rq's own repeats, retries and rate limits, or a payload
that is not one EvaluationBatch. A refused job is marked failed with the reason; the worker goes on.

Both take a job by moving its id from the queue into the worker's own taken list in one LMOVE (TakingQueue), and
register under their Valkey user's name: that is how the controller knows which worker holds a job, and why no
other credential can answer for it (api.custody).
"""

from __future__ import annotations

import contextlib
import itertools
import logging
import threading
import time
import uuid
from collections.abc import Sequence
from datetime import UTC, datetime

import redis
from pydantic import ValidationError
from rq import Queue, SimpleWorker, Worker
from rq.exceptions import DequeueTimeout
from rq.job import Job, JobStatus
from rq.serializers import JSONSerializer

from worker import keys
from worker.identity import whoami, worker_name
from worker.protocol import EVALUATE, EvaluationBatch

log = logging.getLogger(__name__)

JOB_MONITORING_INTERVAL_S = 5
MAINTENANCE_INTERVAL_S = 30
WORKER_TTL_S = 30
"""rq's own recovery: an idle worker wakes every WORKER_TTL_S − 15 s, cleans registries every
MAINTENANCE_INTERVAL_S, and moves a dead worker's job to failed ≈ 60 s after its last heartbeat. The
controller does not wait for that: a job whose beat key lapses (6 s) is retried at once."""


def refusal(job: Job) -> str | None:
    """Why the job is not one this worker runs, or None for a protocol job. Reads only the job's own fields
    (never imports what it names)."""
    callbacks = [job._success_callback_name, job._failure_callback_name, job._stopped_callback_name]
    if any(callbacks):
        return f"callbacks are not allowed ({', '.join(c for c in callbacks if c)})"
    if job._dependency_ids:
        return "dependencies are not allowed"
    if job.webhooks:  # rq would send requests, with the job's headers, to the job's URLs (SSRF)
        return f"webhooks are not allowed ({len(job.webhooks)})"
    if job.repeats_left or job.retries_left:  # rq would run it again: the controller alone decides retries
        return "rq repeats and retries are not allowed (the controller retries evaluations)"
    if job.rate_limit_key:
        return "rate limits are not allowed"
    try:
        function, args, kwargs = job.func_name, job.args, job.kwargs
    except Exception as exc:  # an unreadable payload (pickle, garbage) is a refusal, whatever rq raises
        return f"unreadable payload ({type(exc).__name__})"
    if function != EVALUATE:
        return f"function {function!r} is not {EVALUATE!r}"
    if kwargs or len(args) != 1 or not isinstance(args[0], dict):
        return "the payload must be one EvaluationBatch object"
    try:
        EvaluationBatch.model_validate(args[0])
    except ValidationError as exc:
        return f"the payload is not an EvaluationBatch ({exc.error_count()} problem(s))"
    return None


class _AllowList:
    """Runs protocol jobs only; marks anything else failed (no callback, no retry, no dependents) and goes on."""

    def execute_job(self, job: Job, queue: Queue):
        reason = refusal(job)
        if reason is None:
            return super().execute_job(job, queue)  # type: ignore[misc]
        log.warning("refusing job %s from %s: %s", job.id, queue.name, reason)
        job.ended_at = datetime.now(UTC)
        with self.connection.pipeline() as pipeline:  # type: ignore[attr-defined]
            job.set_status(JobStatus.FAILED, pipeline=pipeline)
            job._handle_failure(f"refused by {self.name}: {reason}", pipeline, worker_name=self.name)  # type: ignore[attr-defined]
            keys.wake(pipeline)
            pipeline.execute()
        return None


class _WakesOnFailure:
    """A job that fails as a whole (its timeout, a runner this worker lacks) posts no outcome, so nothing else
    would wake the controller: it would see the failure only at its next interval tick."""

    def handle_job_failure(self, job: Job, queue: Queue, *args, **kwargs) -> None:
        super().handle_job_failure(job, queue, *args, **kwargs)  # type: ignore[misc]
        with contextlib.suppress(redis.exceptions.RedisError), self.connection.pipeline() as pipe:  # type: ignore[attr-defined]
            keys.wake(pipe)
            pipe.execute()


PUBSUB_POLL_S = 1.0


class _QuickListener:
    """rq's command listener (a pub/sub thread) wakes every PUBSUB_POLL_S instead of every 60 s: redis-py's
    `stop()` now waits for that thread, so a burst worker's exit, and every restart after Valkey comes back, took
    up to a minute (measured: 60 s for the first burst worker of a process)."""

    def subscribe(self) -> None:
        self.pubsub = self.connection.pubsub()  # type: ignore[attr-defined]
        self.pubsub.subscribe(**{self.pubsub_channel_name: self.handle_payload})  # type: ignore[attr-defined]
        self.pubsub_thread = self.pubsub.run_in_thread(
            sleep_time=PUBSUB_POLL_S,
            daemon=True,
            exception_handler=self._pubsub_exception_handler,  # type: ignore[attr-defined]
        )


RECONNECT_MAX_S = 10.0
"""A worker whose link comes back is serving again within this long (a PING every 10 s costs nothing)."""


class _QuickReconnect:
    """An idle worker that lost Redis stays in rq's dequeue loop, retrying after 1, 2, 4 … s: capped at
    RECONNECT_MAX_S, not rq's 60 s, as serve() caps a busy one's (which rq's worker leaves)."""

    max_connection_wait_time = RECONNECT_MAX_S


class _StaysRegistered:
    """rq registers a worker once, at birth. Valkey back from an outage longer than the worker key's TTL (90 s) has
    expired the key meanwhile: the worker serves on, but /workers and /healthz no longer see it, nor the runners it
    offers. Each heartbeat (one round trip instead of rq's three) also asks whether the registration is still
    there, and writes it again if not."""

    def heartbeat(self, timeout: int | None = None, pipeline=None) -> None:
        if pipeline is not None or self.birth_date is None:  # type: ignore[attr-defined]
            super().heartbeat(timeout, pipeline)  # type: ignore[misc]
            return
        with self.connection.pipeline() as pipe:  # type: ignore[attr-defined]
            super().heartbeat(timeout, pipe)  # type: ignore[misc]
            pipe.hexists(self.key, "birth")  # type: ignore[attr-defined]
            *_, registered = pipe.execute()
        if not registered:
            self._register_again()

    def _register_again(self) -> None:
        """rq's own birth, after dropping the lone field the heartbeat just wrote (rq refuses a live-looking key)."""
        name = self.name  # type: ignore[attr-defined]
        log.warning("worker %s: its registration was gone (Valkey back from a long outage?): registering again", name)
        self.connection.delete(self.key)  # type: ignore[attr-defined]
        self.register_birth()  # type: ignore[attr-defined]
        self.set_state(self._state)  # type: ignore[attr-defined]


MULTI_QUEUE_WAIT_S = 1
"""A worker on several queues blocks on its first and looks at the others this often (Valkey has no blocking
move from several lists)."""


class TakingQueue(Queue):
    """Dequeues by moving the job id into the worker's taken list (`taken_key`, set per worker by
    `taking_queue`) in one atomic LMOVE: the job is never out of every list, and its place names its holder. rq's
    own single-queue path moves it to a shared intermediate list, and its several-queue path pops it into nowhere."""

    taken_key = ""

    @classmethod
    def lmove(cls, connection: redis.Redis, queue_key: str, timeout: int | None):
        return cls.lpop([queue_key], timeout, connection=connection)

    @classmethod
    def lpop(cls, queue_keys: Sequence[str], timeout: int | None, connection: redis.Redis | None = None):
        assert connection is not None and cls.taken_key
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            for queue_key in queue_keys:
                if (job_id := connection.lmove(queue_key, cls.taken_key, "LEFT", "RIGHT")) is not None:
                    return cls._taken(connection, queue_key, job_id)
            if deadline is None:
                return None
            left = deadline - time.monotonic()
            if left <= 0:
                raise DequeueTimeout(timeout, queue_keys)
            wait = left if len(queue_keys) == 1 else min(left, MULTI_QUEUE_WAIT_S)
            job_id = connection.blmove(queue_keys[0], cls.taken_key, wait, "LEFT", "RIGHT")
            if job_id is not None:
                return cls._taken(connection, queue_keys[0], job_id)

    @classmethod
    def _taken(cls, connection: redis.Redis, queue_key: str, job_id):
        connection.ltrim(cls.taken_key, -keys.TAKEN_KEPT, -1)
        return queue_key, job_id


def taking_queue(user: str) -> type[TakingQueue]:
    """The queue class of a worker logged in as `user`."""
    return type(f"TakingQueue[{user}]", (TakingQueue,), {"taken_key": keys.worker_taken(user)})


class EvaluationWorker(_StaysRegistered, _QuickReconnect, _QuickListener, _WakesOnFailure, _AllowList, SimpleWorker):
    """No fork: the job runs in the worker process."""


class ForkingEvaluationWorker(_StaysRegistered, _QuickReconnect, _QuickListener, _WakesOnFailure, _AllowList, Worker):
    """A forked work horse per job."""


WORKER_CLASSES: dict[str, type[Worker] | type[SimpleWorker]] = {
    "simple": EvaluationWorker,
    "fork": ForkingEvaluationWorker,
}


def make_worker(connection, runners: list[str], worker_class: str = "simple", name: str | None = None):
    """An rq worker listening on the queues of `runners`, named `<its Valkey user>.<name or a random id>`."""
    user = whoami(connection)
    queue_class = taking_queue(user)
    queues = [queue_class(keys.queue_name(r), connection=connection, serializer=JSONSerializer) for r in runners]
    return WORKER_CLASSES[worker_class](
        queues,
        connection=connection,
        serializer=JSONSerializer,
        name=worker_name(user, name or uuid.uuid4().hex),
        queue_class=queue_class,
        worker_ttl=WORKER_TTL_S,
        job_monitoring_interval=JOB_MONITORING_INTERVAL_S,
        maintenance_interval=MAINTENANCE_INTERVAL_S,
    )


UNREACHABLE = (redis.exceptions.ConnectionError, redis.exceptions.TimeoutError)
"""How a lost Redis shows: refused or reset (ConnectionError), or a link that went silent (TimeoutError)."""


def serve(
    connection: redis.Redis,
    runners: list[str],
    worker_class: str = "simple",
    name: str | None = None,
    burst: bool = False,
    stop: threading.Event | None = None,
) -> None:
    """Run a worker until told to stop; when Redis goes away (rq's worker then quits), wait for it with backoff
    (1, 2, 4, 8, then every 10 s, each wait logged) and start a fresh worker. A job lost meanwhile is retried by the
    controller once its beat lapses. `stop` (for tests) ends the waiting, and with it the serving."""
    stop = stop or threading.Event()
    for restart in itertools.count():
        worker = make_worker(connection, runners, worker_class, name=f"{name}-{restart}" if name and restart else name)
        with contextlib.suppress(*UNREACHABLE):  # rq's teardown could not reach Redis either
            worker.work(burst=burst, with_scheduler=False, logging_level="WARNING")
        if burst or _asked_to_stop(worker) or stop.is_set():
            return
        _wait_for_redis(connection, stop)
        _retire(worker)
        if stop.is_set():
            return


def _asked_to_stop(worker: Worker) -> bool:
    """Did work() return because someone asked (SIGINT, SIGTERM, rq's shutdown command), not because Redis went
    away? An idle worker asked to stop leaves by an exception that sets no `_stop_requested`, only the date."""
    return worker._stop_requested or worker._shutdown_requested_date is not None


def _retire(worker: Worker) -> None:
    """Finish the teardown rq could not do while Redis was unreachable: deregister the worker (else its
    registration, beating until the cut, counts beside its successor in /workers and /healthz until the beat lapses)
    and stop its pub/sub thread (else every reconnection leaves one behind, subscribed again by redis-py)."""
    with contextlib.suppress(redis.exceptions.RedisError):
        worker.teardown()


def _wait_for_redis(connection: redis.Redis, stop: threading.Event) -> None:
    delay = 1.0
    while not stop.is_set():
        try:
            connection.ping()
            log.warning("Redis is back: starting a new worker")
            return
        except redis.exceptions.RedisError as exc:
            log.warning("Redis unreachable (%s): retrying in %.0f s", exc, delay)
        stop.wait(delay)
        delay = min(2 * delay, RECONNECT_MAX_S)
