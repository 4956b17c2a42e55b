"""/workers: the live rq workers, their queues (runners) and current jobs."""

from __future__ import annotations

from fastapi import APIRouter
from rq import Worker

from api.deps import RedisDep
from api.problems import PROBLEM_RESPONSES
from api.schemas import WorkerPublic
from worker import keys

router = APIRouter(tags=["workers"])
QUEUE_PREFIX = keys.queue_name("")


def live_workers(connection) -> list[WorkerPublic]:
    workers = []
    for w in Worker.all(connection=connection):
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
    return live_workers(connection)
