"""/healthz: is the API up, can it reach Redis, and how many workers are alive (by their beats)?"""

from __future__ import annotations

from fastapi import APIRouter

from api.deps import RedisDep
from api.problems import PROBLEM_RESPONSES
from api.routers.workers import live_workers
from api.schemas import Health

router = APIRouter(tags=["health"])


@router.get("/healthz", response_model=Health, responses={503: PROBLEM_RESPONSES[503]})
def health(connection: RedisDep) -> Health:
    """Is the API up, can it reach Redis/Valkey (503 if not), and how many workers are alive by their beats."""
    connection.ping()
    return Health(status="ok", redis="reachable", workers=len(live_workers(connection)))
