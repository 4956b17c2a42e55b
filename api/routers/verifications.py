"""/studies/{id}/verifications: the recommendation against the defaults on held-out seeds, with statistics."""

from __future__ import annotations

from typing import Literal

from fastapi import APIRouter, HTTPException, Response, status

from api.deps import RedisDep, StoreDep
from api.problems import PROBLEM_RESPONSES, StateConflict
from api.routers.workers import offered_runners
from api.verification import VerificationCreate, VerificationPublic, VerificationStore

router = APIRouter(prefix="/studies/{study}", tags=["verifications"])
RESPONSES = {404: PROBLEM_RESPONSES[404], 503: PROBLEM_RESPONSES[503]}


@router.post(
    "/verifications",
    response_model=VerificationPublic,
    status_code=status.HTTP_202_ACCEPTED,
    responses={
        **RESPONSES,
        409: {
            "description": "The study is still running or has no finished generation, or no live worker offers "
            "the runner"
        },
        422: PROBLEM_RESPONSES[422],
    },
)
def verify(study: str, spec: VerificationCreate, store: StoreDep, connection: RedisDep) -> VerificationPublic:
    """Run a candidate (default: the recommended one) and the defaults on `seeds` held-out seeds each, paired by
    seed, on the study's world and any others named; the verdict per measure comes with its interval and p."""
    if not store.exists(study):
        raise HTTPException(404, f"no study {study!r}")
    if store.meta(study).get("status") == "running":
        raise StateConflict(
            "study",
            f"study {study!r} is still running: verify it once it has finished or is cancelled (its later "
            "generations would run on seeds a verification cannot hold out)",
        )
    candidate = spec.candidate
    if candidate is None:
        done = int(store.meta(study).get("generations_done", 0))
        record = store.generation(study, done - 1) if done else None
        if record is None:
            raise StateConflict("candidate", f"study {study!r} has no finished generation to recommend from yet")
        if record.best is None:
            raise StateConflict(
                "candidate", f"no candidate of generation {record.generation} succeeded: nothing to verify"
            )
        candidate = record.best
    found = store.candidate(study, candidate)
    if found is None:  # a thing that does not exist, as a study id in the path would be
        raise HTTPException(404, f"study {study!r} has no candidate {candidate}")
    runner = spec.runner or store.spec(study).runner.name
    if runner not in (offered := offered_runners(connection)):
        raise StateConflict(
            "runner", f"no live worker offers runner {runner!r}; live workers offer: {', '.join(sorted(offered))}"
        )
    verifications = VerificationStore(connection)
    vid = verifications.create(study, spec, candidate, dict(found.params))
    public = verifications.public(study, vid)
    assert public is not None
    return public


@router.get("/verifications", response_model=list[VerificationPublic], responses=RESPONSES)
def list_verifications(study: str, store: StoreDep, connection: RedisDep) -> list[VerificationPublic]:
    """Every verification of the study, oldest first."""
    if not store.exists(study):
        raise HTTPException(404, f"no study {study!r}")
    verifications = VerificationStore(connection)
    return [v for vid in verifications.ids(study) if (v := verifications.public(study, vid))]


@router.get(
    "/verifications/{verification}",
    response_model=VerificationPublic,
    responses={
        200: {"content": {"application/json": {}, "text/markdown": {}}, "description": "The verification"},
        **RESPONSES,
    },
)
def get_verification(
    study: str, verification: str, connection: RedisDep, format: Literal["json", "md"] = "json"
) -> Response | VerificationPublic:
    """One verification: its verdicts and runs (JSON, or Markdown with `format=md`)."""
    public = VerificationStore(connection).public(study, verification) if verification.isdigit() else None
    if public is None:
        raise HTTPException(404, f"study {study!r} has no verification {verification!r}")
    if format == "md":
        return Response(public.markdown(), media_type="text/markdown; charset=utf-8")
    return public
