"""/studies: create, list, inspect, cancel; generations, candidates and their maps."""

from __future__ import annotations

from typing import Annotated

import numpy as np
from fastapi import APIRouter, Header, HTTPException, Query, Response, status

from api import views
from api.deps import GenerationCacheDep, RedisDep, StoreDep
from api.problems import PROBLEM_RESPONSES, StateConflict
from api.purge import purge_jobs
from api.routers.workers import offered_runners
from api.schemas import (
    CandidatePublic,
    FailurePublic,
    GenerationPublic,
    GenerationSummary,
    StudyCreate,
    StudyCreated,
    StudyPublic,
    StudySummary,
)

router = APIRouter(prefix="/studies", tags=["studies"])
NOT_FOUND = {404: PROBLEM_RESPONSES[404], 503: PROBLEM_RESPONSES[503]}
NOT_MODIFIED = {"description": "Not modified: If-None-Match named the current ETag (no body)"}
IfNoneMatch = Annotated[
    str | None, Header(description="An ETag this route gave before: 304 if it still holds", max_length=200)
]


def _require(store: StoreDep, study: str) -> None:
    if not store.exists(study):
        raise HTTPException(404, f"no study {study!r}")


@router.post(
    "",
    status_code=status.HTTP_201_CREATED,
    response_model=StudyCreated,
    responses={
        409: {"description": "No live worker offers the runner the spec names (the field is named)"},
        422: PROBLEM_RESPONSES[422],
        503: PROBLEM_RESPONSES[503],
    },
)
def create_study(spec: StudyCreate, store: StoreDep, connection: RedisDep, response: Response) -> StudyCreated:
    """Submit a study: the spec is checked (422 naming the field), its runner must be offered by a live worker (409),
    then the controller breeds and enqueues generation 0."""
    offered = offered_runners(connection)
    if spec.runner.name not in offered:
        raise StateConflict(
            "runner.name",
            f"no live worker offers runner {spec.runner.name!r}; live workers offer: {', '.join(sorted(offered))}",
        )
    study = store.create(spec)
    response.headers["Location"] = f"/studies/{study}"
    return StudyCreated(id=study, links=views.study_links(study))


@router.get("", response_model=list[StudySummary], responses={503: PROBLEM_RESPONSES[503]})
def list_studies(store: StoreDep) -> list[StudySummary]:
    """Every study, newest first: id, name, status and progress."""
    return [views.study_summary(store, s) for s in store.ids()]


@router.get("/{study}", response_model=StudyPublic, responses=NOT_FOUND)
def get_study(study: str, store: StoreDep) -> Response:
    """One study's status: its spec, generation, evaluations done/failed/running/expected, throughput and ETA."""
    public = views.study_public(store, study)
    if public is None:
        raise HTTPException(404, f"no study {study!r}")
    # already a StudyPublic: serialised once, not validated again on the way out (dashboards poll this)
    return Response(public.model_dump_json(), media_type="application/json")


@router.post(
    "/{study}/cancel",
    response_model=StudyPublic,
    status_code=status.HTTP_202_ACCEPTED,
    responses={**NOT_FOUND, 409: {"description": "The study already finished or was cancelled"}},
)
def cancel_study(study: str, store: StoreDep) -> StudyPublic:
    """Stop a running study: nothing new is enqueued; what it recorded stays readable (409 if it already ended)."""
    _require(store, study)
    if store.meta(study)["status"] != "running":
        raise HTTPException(409, f"study {study!r} is {store.meta(study)['status']}")
    store.request_cancel(study)
    public = views.study_public(store, study)
    if public is None:  # deleted meanwhile
        raise HTTPException(404, f"no study {study!r}")
    return public


@router.delete(
    "/{study}",
    status_code=status.HTTP_204_NO_CONTENT,
    responses={**NOT_FOUND, 401: PROBLEM_RESPONSES[401], 409: {"description": "The study is still running"}},
)
def delete_study(study: str, store: StoreDep) -> Response:
    """Delete a finished or cancelled study and everything recorded for it (a running one: cancel it first)."""
    _require(store, study)
    if store.meta(study)["status"] == "running":
        raise HTTPException(409, f"study {study!r} is running: cancel it first (POST /studies/{study}/cancel)")
    purge_jobs(store.redis, study)  # its validations' and verifications' queued jobs too: no work left behind
    store.delete(study)
    return Response(status_code=status.HTTP_204_NO_CONTENT)


def _finished(store: StoreDep, study: str) -> int:
    done = store.generations_done(study)
    if done is None:
        raise HTTPException(404, f"no study {study!r}")
    return done


def _matches(if_none_match: str | None, etag: str) -> bool:
    """RFC 9110 If-None-Match: `*`, or a list of tags (weak ones compare equal to their strong twin)."""
    if if_none_match is None:
        return False
    tags = [t.strip().removeprefix("W/") for t in if_none_match.split(",")]
    return "*" in tags or etag in tags


def _json(body: bytes, etag: str) -> Response:
    return Response(body, media_type="application/json", headers={"ETag": etag, "Cache-Control": "no-cache"})


@router.get(
    "/{study}/generations",
    response_model=list[GenerationSummary],
    responses={**NOT_FOUND, 304: NOT_MODIFIED},
)
def list_generations(
    study: str, store: StoreDep, cache: GenerationCacheDep, if_none_match: IfNoneMatch = None
) -> Response:
    """A summary per finished generation: fittest candidate, front size, hypervolume, failures. ETagged: it
    changes only when a generation finishes."""
    done = _finished(store, study)
    etag = cache.list_etag(study, done)
    if _matches(if_none_match, etag):
        return Response(status_code=status.HTTP_304_NOT_MODIFIED, headers={"ETag": etag})
    summaries = cache.summaries(study, done, lambda numbers: views.generation_summaries(store, study, numbers))
    body = b"[" + b",".join(s.model_dump_json().encode() for s in summaries) + b"]"  # type: ignore[attr-defined]
    return _json(body, etag)


@router.get(
    "/{study}/generations/{generation}",
    response_model=GenerationPublic,
    responses={**NOT_FOUND, 304: NOT_MODIFIED},
)
def get_generation(
    study: str, generation: int, store: StoreDep, cache: GenerationCacheDep, if_none_match: IfNoneMatch = None
) -> Response:
    """A finished generation's ranked pool: every member's parameters, objectives, score, place and whether it
    survived. A finished generation never changes: served from memory, with an ETag (If-None-Match → 304)."""
    if not 0 <= generation < _finished(store, study):
        raise HTTPException(404, f"study {study!r} has no finished generation {generation}")
    etag = cache.etag(study, generation)
    if _matches(if_none_match, etag):
        return Response(status_code=status.HTTP_304_NOT_MODIFIED, headers={"ETag": etag})

    def build() -> bytes:
        record = store.generation(study, generation)
        if record is None:  # counted done but not readable: never cache a miss
            raise HTTPException(404, f"study {study!r} has no finished generation {generation}")
        return views.generation_public(store, study, record).model_dump_json().encode()

    return _json(cache.body(study, generation, build), etag)


@router.get("/{study}/failures", response_model=list[FailurePublic], responses=NOT_FOUND)
def list_failures(
    study: str, store: StoreDep, limit: int = Query(default=50, ge=1, le=1000, description="newest first, at most")
) -> list[FailurePublic]:
    """The study's failed attempts, newest first: which evaluation, the reason, the worker (the dashboard's
    failures panel). Each was retried up to the study's `retries`."""
    _require(store, study)
    return [
        FailurePublic(
            key=key,
            generation=r.evaluation.generation,
            candidate=r.evaluation.candidate,
            attempt=r.evaluation.attempt,
            error=r.evaluation.error or "",
            worker=r.evaluation.info.get("worker") or None,
            recorded_at=r.recorded_at,
        )
        for key, r in store.failures(study, limit)
    ]


@router.get("/{study}/candidates/{candidate}", response_model=CandidatePublic, responses=NOT_FOUND)
def get_candidate(study: str, candidate: int, store: StoreDep) -> CandidatePublic:
    """One candidate: its parameters, parent, the generation it was born in, and every evaluation of it."""
    _require(store, study)
    public = views.candidate_public(store, study, candidate)
    if public is None:
        raise HTTPException(404, f"study {study!r} has no candidate {candidate}")
    return public


def _map_zlib(store: StoreDep, study: str, candidate: int, generation: int | None) -> str:
    _require(store, study)
    key = views.map_key(store, study, candidate, generation)
    encoded = store.map_zlib(study, key) if key else None
    if encoded is None:
        where = f" in generation {generation}" if generation is not None else ""
        raise HTTPException(404, f"candidate {candidate} of study {study!r} has no map{where}")
    return encoded


MAP_RESPONSES = {**NOT_FOUND}
GENERATION_QUERY = Query(
    default=None,
    ge=0,
    description="the map that placed it in this generation (setup 3: that generation's run); default: the latest",
)


@router.get(
    "/{study}/candidates/{candidate}/map.pgm",
    response_class=Response,
    responses={200: {"content": {"image/x-portable-graymap": {}}, "description": "The map_saver PGM"}, **MAP_RESPONSES},
)
def get_map_pgm(study: str, candidate: int, store: StoreDep, generation: int | None = GENERATION_QUERY) -> Response:
    """A candidate's saved occupancy map as map_saver writes it (PGM); `generation` picks the evaluation (default: its
    last)."""
    from slam_runner.maps.codec import pgm_from_zlib

    return Response(
        pgm_from_zlib(_map_zlib(store, study, candidate, generation)), media_type="image/x-portable-graymap"
    )


@router.get(
    "/{study}/candidates/{candidate}/map.png",
    response_class=Response,
    responses={200: {"content": {"image/png": {}}, "description": "The map as a PNG"}, **MAP_RESPONSES},
)
def get_map_png(study: str, candidate: int, store: StoreDep, generation: int | None = GENERATION_QUERY) -> Response:
    """A candidate's occupancy map as a PNG picture (grey: unknown, white: free, black: occupied)."""
    from slam_runner.maps.codec import occupancy_from_zlib
    from slam_runner.maps.render import map_picture

    occupancy = occupancy_from_zlib(_map_zlib(store, study, candidate, generation))
    return Response(map_picture(occupancy, np.zeros((0, 3)), np.zeros((0, 3)), []), media_type="image/png")
