"""/workers: the live rq workers, their queues (runners) and current jobs."""

from __future__ import annotations

from datetime import UTC, datetime

from fastapi import APIRouter
from rq import Worker

from api.deps import RedisDep
from api.problems import PROBLEM_RESPONSES
from api.schemas import WorkerPublic
from worker import keys
from worker.rqworker import WORKER_TTL_S

router = APIRouter(tags=["workers"])
QUEUE_PREFIX = keys.queue_name("")


def _alive(worker: Worker, connection, now: datetime) -> bool:
    """Beats, not registrations: rq's heartbeat within WORKER_TTL_S (an idle worker beats every 15 s), or, busy,
    its job's own beat (refreshed every 2 s while the job runs). A SIGKILLed worker, or one cut off with its Valkey,
    stays registered for a while: it is not counted."""
    beat = worker.last_heartbeat
    if beat is not None:
        beat = beat if beat.tzinfo else beat.replace(tzinfo=UTC)
        if (now - beat).total_seconds() <= WORKER_TTL_S:
            return True
    job = worker.get_current_job_id()
    user = worker.name.partition(".")[0]  # rq names a worker `<its Valkey user>.…` (worker.identity)
    return job is not None and bool(connection.exists(keys.job_beat(user, job)))


def live_workers(connection) -> list[WorkerPublic]:
    workers = []
    now = datetime.now(UTC)
    for w in Worker.all(connection=connection):
        if not _alive(w, connection, now):
            continue
        queues = w.queue_names()
        workers.append(
            WorkerPublic(
                name=w.name,
                queues=queues,
                runners=[q.removeprefix(QUEUE_PREFIX) for q in queues if q.startswith(QUEUE_PREFIX)],
                state=str(w.get_state()),
                current_job=w.get_current_job_id(),
                last_heartbeat=w.last_heartbeat.isoformat() if w.last_heartbeat else None,
                successful_jobs=w.successful_job_count,
                failed_jobs=w.failed_job_count,
            )
        )
    return sorted(workers, key=lambda w: w.name)


def offered_runners(connection) -> set[str]:
    """Runners a study may name: the built-in simulator (any worker runs it) and those live workers serve."""
    return {"simulator"} | {r for w in live_workers(connection) for r in w.runners}


@router.get("/workers", response_model=list[WorkerPublic], responses={503: PROBLEM_RESPONSES[503]})
def list_workers(connection: RedisDep) -> list[WorkerPublic]:
    """Live workers (those that beat): name, queues, runners offered, state, current job, counts."""
    return live_workers(connection)
