"""Run measures a study may minimise or bound besides the thesis's proxies: the truth a simulated run knows.

The thesis ranked maps on proxies (corners, contours, occupied share) because a real robot's run has no ground
truth; the simulator has it. Every measure here is a *loss* — lower is better, 0 is perfect — so that objectives,
constraints and verification all read one way. `run_measures` derives them from a run's ground truth; what a
measure needs says which runs can give it (a command runner on a real robot gives none of them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

from slam_runner.truth.groundtruth import GroundTruth
from slam_runner.world.model import BUILTIN_WORLDS, load_world

Needs = Literal["truth", "source_map"]


@dataclass(frozen=True)
class Measure:
    """A measure's name in specs, its unit, what it says, and what a run must know to give it."""

    name: str
    unit: str
    description: str
    needs: Needs = "truth"


BROKEN_ATE_M = 0.10
"""A run whose ATE exceeds this broke its map (issue 32's rule, with a wrong closure the other way to break one)."""

TRUTH_MEASURES: dict[str, Measure] = {
    m.name: m
    for m in (
        Measure(
            "broken_runs",
            "share",
            f"1 when the run broke its map (ATE above {BROKEN_ATE_M:.2f} m, or a wrong loop closure accepted), "
            "else 0: over several runs of a member (racing, repeats) the share of its runs that broke",
        ),
        Measure("ate", "m", "absolute trajectory error: RMSE of the node positions against the true path"),
        Measure("ate_aligned", "m", "ATE after the least-squares SE(2) alignment of the estimated path"),
        Measure("occupied_error", "share", "1 − occupied precision: map walls farther than a cell from a true wall"),
        Measure("missed_occupied", "share", "1 − occupied recall: true walls the map does not draw"),
        Measure("free_iou_loss", "share", "1 − IoU of the map's free space with the true free space"),
        Measure("wrong_closures", "count", "accepted loop closures off the truth by more than 0.2 m or 5°"),
        Measure("coverage_loss", "share", "1 − the share of the reachable floor the map shows free"),
        Measure(
            "source_error",
            "share",
            "1 − aligned occupied precision against the real map a derived world was made from",
            "source_map",
        ),
        Measure(
            "source_missed",
            "share",
            "1 − aligned occupied recall against the real map a derived world was made from",
            "source_map",
        ),
    )
}
TRUTH_RUNNERS = ("simulator", "rtabmap_sim", "gmapping_sim")
"""Runners whose runs know the truth (the simulated robot); any other runner reports proxies only."""


def run_measures(truth: GroundTruth) -> dict[str, float]:
    """Every truth measure the run can give (the source-map pair only on a world derived from a map at hand)."""
    measures = {
        "ate": truth.ate_m,
        "ate_aligned": truth.ate_aligned_m,
        "occupied_error": 1.0 - truth.occupied_precision,
        "missed_occupied": 1.0 - truth.occupied_recall,
        "free_iou_loss": 1.0 - truth.free_iou,
        "wrong_closures": float(truth.closures_wrong),
        "coverage_loss": 1.0 - truth.coverage,
        "broken_runs": float(truth.ate_m > BROKEN_ATE_M or truth.closures_wrong > 0)
        if math.isfinite(truth.ate_m)
        else math.nan,
    }
    aligned = truth.source_map.aligned if truth.source_map is not None else None
    if aligned is not None:
        measures |= {"source_error": 1.0 - aligned.occupied_precision, "source_missed": 1.0 - aligned.occupied_recall}
    return {name: float(value) for name, value in measures.items() if math.isfinite(value)}


def missing_need(name: str, runner: str, world: str | None) -> str | None:
    """Why a study on `runner` in `world` (a world's name; None: an inline world) cannot measure `name`, or None
    when it can or may: a worker-side world file is not at hand here, so whether it has a source map is its
    worker's to say (a run that lacks the measure fails with the reason)."""
    measure = TRUTH_MEASURES.get(name)
    if measure is None:
        return None
    if runner not in TRUTH_RUNNERS:
        return (
            f"{name} needs a run that knows the truth (runner {' or '.join(TRUTH_RUNNERS)}); "
            f"runner {runner!r} reports the map's proxies only"
        )
    if measure.needs == "source_map" and not _may_have_source_map(world):
        where = "an inline world" if world is None else f"world {world!r}"
        return f"{name} needs a world derived from a real map with its source_map at hand; {where} has none"
    return None


@lru_cache(maxsize=16)
def _may_have_source_map(world: str | None) -> bool:
    if world is None:
        return False  # an inline world carries no source_map (worker.inline_world)
    if world not in BUILTIN_WORLDS:
        return True
    return load_world(world).spec.source_map is not None
