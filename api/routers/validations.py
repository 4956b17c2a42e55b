"""/studies/{id}/validate and /studies/{id}/validations: Table 23 — default, best and worst run again elsewhere."""

from __future__ import annotations

from typing import Literal

from fastapi import APIRouter, HTTPException, Response, status

from api.baseline import BASELINE_CANDIDATE
from api.deps import RedisDep, StoreDep
from api.problems import PROBLEM_RESPONSES, StateConflict
from api.routers.workers import offered_runners
from api.validation import ValidationCreate, ValidationPublic, ValidationStore

router = APIRouter(prefix="/studies/{study}", tags=["validations"])
RESPONSES = {404: PROBLEM_RESPONSES[404], 503: PROBLEM_RESPONSES[503]}


@router.post(
    "/validate",
    response_model=ValidationPublic,
    status_code=status.HTTP_202_ACCEPTED,
    responses={
        **RESPONSES,
        409: {"description": "The generation has not finished, or no live worker offers the runner"},
        422: PROBLEM_RESPONSES[422],
    },
)
def validate(study: str, spec: ValidationCreate, store: StoreDep, connection: RedisDep) -> ValidationPublic:
    """Run the default, the best and the worst candidate of a finished generation again, `repeats` times each, on
    another world or runner (the thesis's Table 23)."""
    if not store.exists(study):
        raise HTTPException(404, f"no study {study!r}")
    done = int(store.meta(study).get("generations_done", 0))
    if done == 0:
        raise HTTPException(409, f"study {study!r} has no finished generation to validate yet")
    generation = done - 1 if spec.generation is None else spec.generation
    if generation >= done:
        raise StateConflict("generation", f"study {study!r} has finished generations 0–{done - 1} only")
    if spec.runner.name not in (offered := offered_runners(connection)):
        raise StateConflict(
            "runner.name",
            f"no live worker offers runner {spec.runner.name!r}; live workers offer: {', '.join(sorted(offered))}",
        )
    record = store.generation(study, generation)
    assert record is not None
    candidates = {"default": BASELINE_CANDIDATE}
    candidates |= {role: cid for role, cid in (("best", record.best), ("worst", record.worst)) if cid is not None}
    validations = ValidationStore(connection)
    vid = validations.create(study, spec, generation, candidates)
    public = validations.public(study, vid)
    assert public is not None
    return public


@router.get("/validations", response_model=list[ValidationPublic], responses=RESPONSES)
def list_validations(study: str, store: StoreDep, connection: RedisDep) -> list[ValidationPublic]:
    """Every validation of the study, with its runs and per-candidate mean ± standard deviation."""
    if not store.exists(study):
        raise HTTPException(404, f"no study {study!r}")
    validations = ValidationStore(connection)
    return [v for vid in validations.ids(study) if (v := validations.public(study, vid))]


@router.get(
    "/validations/{validation}",
    response_model=ValidationPublic,
    responses={
        200: {"content": {"application/json": {}, "text/markdown": {}}, "description": "The validation"},
        **RESPONSES,
    },
)
def get_validation(
    study: str, validation: str, connection: RedisDep, format: Literal["json", "md"] = "json"
) -> Response | ValidationPublic:
    """One validation: its runs and table (JSON, or Markdown with `format=md`)."""
    public = ValidationStore(connection).public(study, validation)
    if public is None:
        raise HTTPException(404, f"study {study!r} has no validation {validation!r}")
    if format == "md":
        return Response(public.markdown(), media_type="text/markdown; charset=utf-8")
    return public
