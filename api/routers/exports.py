"""/studies/{id}/export: a candidate's parameters (the last generation's fittest by default) as a file RTAB-Map or
rtabmap_ros reads as it is (api.export)."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, HTTPException, Query, Response

from api.deps import StoreDep
from api.export import FILE_NAMES, MEDIA_TYPES, ExportFormat, render
from api.problems import PROBLEM_RESPONSES, StateConflict
from api.store import StudyStore
from slam_runner import GMAPPING_PARAMETERS, RTABMAP_NAME_PATTERN

router = APIRouter(prefix="/studies/{study}", tags=["exports"])


def _chosen(store: StudyStore, study: str, candidate: int | None) -> tuple[int, dict]:
    """(candidate id, its parameters): the one asked for, else the last finished generation's fittest."""
    if not store.exists(study):
        raise HTTPException(404, f"no study {study!r}")
    if candidate is None:
        done = int(store.meta(study).get("generations_done", 0))
        last = store.generation(study, done - 1) if done else None
        if last is None or last.fittest is None:
            raise HTTPException(409, f"study {study!r} has no ranked generation yet: name a candidate")
        candidate = last.fittest
    found = store.candidate(study, candidate)
    if found is None:
        raise HTTPException(404, f"study {study!r} has no candidate {candidate}")
    return candidate, dict(found.params)


def _check_package(params: dict, format: str) -> None:
    """A file for the package whose parameters these are: a 409 naming `format` otherwise (the request is valid;
    the study's parameters are another package's)."""
    gmapping = format == "gmapping-params"
    fits = all(n in GMAPPING_PARAMETERS for n in params) if gmapping else all(map(RTABMAP_NAME_PATTERN.match, params))
    if not fits:
        wanted = "RTAB-Map's (rtabmap-ini, ros-params, launch-args)" if gmapping else "GMapping's (gmapping-params)"
        raise StateConflict("format", f"these parameters need {wanted} format")


@router.get(
    "/export",
    response_class=Response,
    responses={
        200: {"content": {t: {} for t in set(MEDIA_TYPES.values())}, "description": "The parameters file"},
        404: PROBLEM_RESPONSES[404],
        409: PROBLEM_RESPONSES[409],
        422: PROBLEM_RESPONSES[422],
    },
)
def export_parameters(
    study: str,
    store: StoreDep,
    format: Annotated[
        ExportFormat, Query(description="rtabmap-ini | ros-params | launch-args (RTAB-Map), gmapping-params (GMapping)")
    ] = "rtabmap-ini",
    candidate: Annotated[int | None, Query(ge=0, description="a candidate id; default: the fittest")] = None,
) -> Response:
    """The fittest (or chosen) candidate's parameters as a file its package reads as it is: for RTAB-Map
    `rtabmap-ini`, `ros-params` (ROS 2) or `launch-args` (ROS 1); for GMapping `gmapping-params`."""
    cid, params = _chosen(store, study, candidate)
    _check_package(params, format)
    spec = store.spec(study)
    package = "GMapping" if format == "gmapping-params" else "RTAB-Map"
    title = f"mogaslam study {study} ({spec.name}): candidate {cid}\n{package} parameters tuned for {spec.runner.name}"
    return Response(
        render(params, format, title),
        media_type=MEDIA_TYPES[format],
        headers={"Content-Disposition": f'attachment; filename="{FILE_NAMES[format]}"'},
    )
