"""/healthz: is the API up and can it reach Redis?"""

from __future__ import annotations

from fastapi import APIRouter
from rq import Worker

from api.deps import RedisDep
from api.problems import PROBLEM_RESPONSES
from api.schemas import Health

router = APIRouter(tags=["health"])


@router.get("/healthz", response_model=Health, responses={503: PROBLEM_RESPONSES[503]})
def health(connection: RedisDep) -> Health:
    connection.ping()
    return Health(status="ok", redis="reachable", workers=Worker.count(connection=connection))
