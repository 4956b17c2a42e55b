"""mogaslam's rq workers: JSON-serialised, allow-listed, tuned for quick recovery.

Two classes, chosen by measurement (bench/queue_overhead.py): `simple` runs jobs in the worker process (no fork, a few
ms per job), `fork` runs each in a forked work horse (isolation, ~20 ms per job). Both refuse any job
function but `worker.jobs.evaluate`: rq would otherwise import and run whatever dotted path a job names.
"""

from __future__ import annotations

from rq import Queue, SimpleWorker, Worker
from rq.job import Job
from rq.serializers import JSONSerializer

from worker import keys
from worker.protocol import EVALUATE

JOB_MONITORING_INTERVAL_S = 5
MAINTENANCE_INTERVAL_S = 30
WORKER_TTL_S = 30
"""rq's own recovery: an idle worker wakes every WORKER_TTL_S − 15 s, cleans registries every
MAINTENANCE_INTERVAL_S, and moves a dead worker's job to failed ≈ 60 s after its last heartbeat. The
controller does not wait for that: a job whose beat key lapses (6 s) is retried at once."""


class ForbiddenJob(Exception):
    pass


class _AllowList:
    """Refuses foreign job functions: rq would otherwise import and run any dotted path a job names."""

    def execute_job(self, job: Job, queue: Queue):
        if job.func_name != EVALUATE:
            raise ForbiddenJob(f"refusing job {job.id}: function {job.func_name!r} is not {EVALUATE!r}")
        return super().execute_job(job, queue)  # type: ignore[misc]


class EvaluationWorker(_AllowList, SimpleWorker):
    """No fork: the job runs in the worker process."""


class ForkingEvaluationWorker(_AllowList, Worker):
    """A forked work horse per job."""


WORKER_CLASSES: dict[str, type[Worker] | type[SimpleWorker]] = {
    "simple": EvaluationWorker,
    "fork": ForkingEvaluationWorker,
}


def make_worker(connection, runners: list[str], worker_class: str = "simple", name: str | None = None):
    """An rq worker listening on the queues of `runners`."""
    queues = [Queue(keys.queue_name(r), connection=connection, serializer=JSONSerializer) for r in runners]
    return WORKER_CLASSES[worker_class](
        queues,
        connection=connection,
        serializer=JSONSerializer,
        name=name,
        worker_ttl=WORKER_TTL_S,
        job_monitoring_interval=JOB_MONITORING_INTERVAL_S,
        maintenance_interval=MAINTENANCE_INTERVAL_S,
    )
