"""When an accepted loop closure is wrong — the one rule every back-end's closures are judged by — and the record
of an accepted closure a reader traces a broken map with."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict

from slam_runner.se2 import between, compose, wrap

WRONG_CLOSURE_M = 0.2
WRONG_CLOSURE_RAD = math.radians(5)
"""Off the truth by more than this is a wrong match, not a registration's error: four cells of the 5 cm grid,
a visible kink in a wall."""


def closure_error(measured: np.ndarray, true: np.ndarray) -> tuple[float, float]:
    """(metres, radians) by which a closure's `measured` transform is off the `true` one (both x, y, yaw between
    the same two nodes, in the same direction)."""
    error = between(np.asarray(true, float), np.asarray(measured, float))
    return math.hypot(error[0], error[1]), abs(float(wrap(error[2])))


def is_wrong_closure(measured: np.ndarray, true: np.ndarray) -> bool:
    """Whether a closure's `measured` transform (x, y, yaw from one node to the other) is off the `true`
    transform between the two nodes' true poses by more than 0.2 m or 5°."""
    return _beyond(*closure_error(measured, true))


def _beyond(metres: float, radians: float) -> bool:
    return bool(metres > WRONG_CLOSURE_M or radians > WRONG_CLOSURE_RAD)


@dataclass(frozen=True)
class Judgement:
    """An accepted closure against the truth: wrong by the one rule, how far off, and where it puts one node."""

    wrong: bool
    error_m: float
    error_rad: float
    offset_xy: tuple[float, float]
    """The measured transform applied to the first node's true pose, minus the second node's true position (the
    run's start frame): the displacement a wrong match carries — two identical objects' spacing, a texture's
    tile."""


def judge_closure(measured: np.ndarray, first: np.ndarray, second: np.ndarray) -> Judgement:
    """A closure whose `measured` transform is the `second` node's pose in the `first`'s frame, against the two
    nodes' true poses."""
    first, second = np.asarray(first, float), np.asarray(second, float)
    true = between(first, second)
    metres, radians = closure_error(measured, true)
    implied = compose(first, np.asarray(measured, float))
    offset = (float(implied[0] - second[0]), float(implied[1] - second[1]))
    return Judgement(_beyond(metres, radians), metres, radians, offset)


class ClosureRecord(BaseModel):
    """One accepted loop closure, as someone tracing a broken map needs it: which two nodes (their positions on
    the run's path, so `true_path` gives where each view was taken), how far the closure is off the truth, how
    far apart the two places really were (metres apart: two look-alike places; centimetres: one place
    mis-registered), and the back-end's own figures for it — for real RTAB-Map the statistics of the frame that
    accepted it, under RTAB-Map's names (Statistics.h): `Loop/Highest_hypothesis_value/` (to set against
    `Rtabmap/LoopThr`), `Loop/Hypothesis_ratio/`, `Loop/Visual_matches/` (words matched between the two
    signatures), `Loop/Visual_inliers/` (after RANSAC), `Loop/Optimization_max_error_ratio/` (to set against
    `RGBD/OptimizeMaxError`); empty where the back-end logged none for it (rtabmap-reprocess; a second proximity
    link of one frame, whose figures RTAB-Map does not report apart)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    older: int
    newer: int
    kind: Literal["global", "proximity"]
    wrong: bool
    error_m: float
    error_deg: float
    offset_m: tuple[float, float]
    """Judgement.offset_xy: the displacement the closure carries, in the run's start frame."""
    apart_m: float
    evidence: dict[str, float] = {}
