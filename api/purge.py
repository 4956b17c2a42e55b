"""A deleted study leaves no work behind: its queued rq jobs (evaluations, validations, verifications) are
removed, its running ones are asked to stop, and the outcome and beat keys of its jobs are deleted.

Every job of a study has an id that starts with the study's id and a dash (`worker.protocol.job_id`,
`api.validation`, `api.verification.run_job_id`), so the study's jobs are found by that prefix in every queue of
the stack, without reading the study's own keys (which DELETE removes next). A running job whose rq job is gone
posts nothing when it ends (a job's outcome is posted only while its rq job exists).
"""

from __future__ import annotations

import contextlib

import redis
from rq import Queue
from rq.command import send_stop_job_command
from rq.exceptions import InvalidJobOperation, NoSuchJobError
from rq.job import Job
from rq.registry import StartedJobRegistry
from rq.serializers import JSONSerializer

from worker import keys


def purge_jobs(connection: redis.Redis, study: str) -> int:
    """Remove the study's jobs and their keys; returns how many jobs were removed or stopped."""
    prefix = f"{study}-"
    removed = 0
    taken = _untake(connection, prefix)
    for queue in Queue.all(connection=connection, serializer=JSONSerializer):
        running = [j for j in StartedJobRegistry(queue=queue).get_job_ids() if j.startswith(prefix)]
        for job_id in running:
            with contextlib.suppress(InvalidJobOperation, NoSuchJobError, redis.RedisError):
                send_stop_job_command(connection, job_id, serializer=JSONSerializer)
        queued = [j for j in queue.get_job_ids() if j.startswith(prefix)]
        for job_id in {*queued, *running}:
            with contextlib.suppress(NoSuchJobError):
                Job.fetch(job_id, connection=connection, serializer=JSONSerializer).delete(remove_from_queue=True)
                removed += 1
    for job_id in taken:  # taken and not started yet (or its registry entry already cleaned)
        with contextlib.suppress(NoSuchJobError):
            Job.fetch(job_id, connection=connection, serializer=JSONSerializer).delete(remove_from_queue=True)
            removed += 1
    stale = [
        key
        for pattern in (keys.job_outcome("*", f"{prefix}*"), keys.job_beat("*", f"{prefix}*"))
        for key in connection.scan_iter(match=pattern, count=1000)
    ]
    if stale:
        connection.unlink(*stale)
    return removed


def _untake(connection: redis.Redis, prefix: str) -> set[str]:
    """Drop the study's job ids from every worker's taken list (api.custody); returns them."""
    dropped: set[str] = set()
    for taken in connection.scan_iter(match=keys.worker_taken("*"), count=1000):
        for job_id in {j.decode() for j in connection.lrange(taken, 0, -1) if j.decode().startswith(prefix)}:
            connection.lrem(taken, 0, job_id)
            dropped.add(job_id)
    return dropped
