"""/studies/{id}/report and /studies/{id}/plots/{name}.png: the thesis's tables and figures for a study."""

from __future__ import annotations

import threading
from collections import OrderedDict
from typing import Literal

import numpy as np
from fastapi import APIRouter, HTTPException, Query, Response

from api import plots
from api.deps import StoreDep
from api.problems import PROBLEM_RESPONSES
from api.report import Report, build_report
from api.store import StudyStore
from api.verification import VerificationPublic, VerificationStore
from api.views import map_key
from ga import EvaluationPolicy, hypervolume
from ga.keys import evaluation_key

router = APIRouter(prefix="/studies/{study}", tags=["reports"])
RESPONSES = {404: PROBLEM_RESPONSES[404], 503: PROBLEM_RESPONSES[503]}
PNG = {200: {"content": {"image/png": {}}, "description": "A PNG figure"}, **RESPONSES}


class FigureCache:
    """Figures drawn once: what a figure shows changes only when a generation finishes, a default run is recorded
    or the status changes, so those are its key (a dashboard and its pollers ask for the same figures again)."""

    def __init__(self, size: int = 128) -> None:
        self.size = size
        self.lock = threading.Lock()
        self.figures: OrderedDict[tuple, bytes] = OrderedDict()

    def get(self, key: tuple, draw) -> bytes:
        with self.lock:
            if key in self.figures:
                self.figures.move_to_end(key)
                return self.figures[key]
        png = draw()
        with self.lock:
            self.figures[key] = png
            while len(self.figures) > self.size:
                self.figures.popitem(last=False)
        return png


FIGURES = FigureCache()


def _require(store: StudyStore, study: str) -> None:
    if not store.exists(study):
        raise HTTPException(404, f"no study {study!r}")


@router.get(
    "/report",
    response_model=Report,
    responses={
        200: {"content": {"application/json": {}, "text/markdown": {}}, "description": "The report"},
        **RESPONSES,
    },
)
def get_report(study: str, store: StoreDep, format: Literal["json", "md"] = "json") -> Response | Report:
    """The study's thesis-style report: default, best and worst candidates with their objectives and ground truth,
    convergence, and whether the map proxies track the truth (JSON, or Markdown with `format=md`)."""
    _require(store, study)
    report = build_report(store, study)
    if format == "md":
        return Response(report.markdown(), media_type="text/markdown; charset=utf-8")
    return report


def _generations(store: StudyStore, study: str):
    return store.generations(study, int(store.meta(study).get("generations_done", 0)))


def study_maps(store: StudyStore, study: str, generation: int | None = None) -> list[tuple[str, str | None]]:
    """(caption, map) of the default, best and worst candidates of a generation (default: the last)."""
    records = _generations(store, study)
    record = (
        records[generation]
        if generation is not None and 0 <= generation < len(records)
        else (records[-1] if records else None)
    )
    baseline = store.baseline(study)
    default_key = evaluation_key(0, baseline.evaluation.candidate, baseline.evaluation.attempt) if baseline else None
    maps: list[tuple[str, str | None]] = [("default", store.map_zlib(study, default_key) if default_key else None)]
    if record is not None:
        every = store.spec(study).moga_config().policy is EvaluationPolicy.EVERY_GENERATION
        for role, cid in (("best", record.best), ("worst", record.worst)):
            key = map_key(store, study, cid, record.generation if every else None) if cid is not None else None
            maps.append(
                (f"{role} (#{cid}, generation {record.generation})", store.map_zlib(study, key) if key else None)
            )
    return maps


@router.get("/plots/{name}.png", response_class=Response, responses=PNG)
def get_plot(
    study: str,
    name: Literal["fittest", "pareto", "hypervolume", "parameters", "maps"],
    store: StoreDep,
    generation: int | None = Query(default=None, ge=0, description="pareto and maps: which generation"),
) -> Response:
    """A report figure as PNG: fittest (per generation), pareto (the last front), hypervolume, parameters (over
    generations) or maps (default / best / worst)."""
    _require(store, study)
    meta = store.meta(study)
    verified = VerificationStore(store.redis).latest_id(study) if name == "fittest" else None
    key = (
        study,
        name,
        generation,
        meta.get("generations_done"),
        meta.get("status"),
        store.baseline_count(study),
        verified,
    )
    return Response(FIGURES.get(key, lambda: _draw(store, study, name, generation, verified)), media_type="image/png")


def _draw(store: StudyStore, study: str, name: str, generation: int | None, verification: str | None) -> bytes:
    spec = store.spec(study)
    records = _generations(store, study)
    baseline = store.baseline(study)
    default = baseline.evaluation.objectives if baseline is not None and baseline.evaluation.ok else None
    if name == "fittest":
        verified = _held_out(VerificationStore(store.redis).public(study, verification) if verification else None)
        png = plots.png(
            plots.fittest_figure(records, list(spec.objectives), spec.name, default, spec.setup == 3, verified)
        )
    elif name == "pareto":
        record = store.generation(study, generation) if generation is not None else (records[-1] if records else None)
        png = plots.pareto_plot(record, list(spec.objectives))
    elif name == "hypervolume":
        reference = store.state(study).hv_reference
        fittest = [r.member(r.fittest).objectives if r.fittest is not None else None for r in records]
        alone = [_volume_of(objectives, spec.objectives, reference) for objectives in fittest]
        default_volume = _volume_of(default, spec.objectives, reference)
        png = plots.png(plots.hypervolume_figure(records, reference, alone, default_volume, noisy=spec.setup == 3))
    elif name == "parameters":
        png = plots.parameters_plot(store, study, records)
    else:
        png = plots.maps_plot(study_maps(store, study, generation))
    return png


def _volume_of(objectives: dict[str, float] | None, names: list[str], reference: list[float] | None) -> float | None:
    """One point's hypervolume (the box it dominates below the reference), or None without point or reference."""
    if objectives is None or reference is None:
        return None
    return hypervolume(np.array([[objectives[o] for o in names]]), reference)


def _held_out(verification: VerificationPublic | None) -> plots.HeldOut | None:
    """The latest verification's runs on its first world (the study's own unless it named others)."""
    if verification is None or not verification.runs:
        return None
    world = verification.runs[0].world
    runs = [(r.role, r.values) for r in verification.runs if r.world == world and r.values is not None]
    return plots.held_out(runs, verification.candidate)
