"""An outcome is checked before the controller records it: a worker's word is data, not the truth.

Only a job's holder can post its outcome (api.custody), but a holder may be careless or dishonest, and a broken
runner can return nonsense. So a posted outcome is recorded only if it reads as the protocol
says, every number in it is finite, its objectives and truth measures lie within what a map can give (counts ≥ 0,
shares in [0, 1], an error of at most WORLD_SCALE_M), and its map inflates to at most MAX_PGM_BYTES — checked
before it is inflated further. Anything else becomes a failed evaluation whose reason says why: the study goes on
(the engine retries it) and no read ever meets the value.
"""

from __future__ import annotations

import math
from typing import Any

from pydantic import ValidationError

from slam_runner import TRUTH_MEASURES
from slam_runner.maps.codec import MapRefused, pgm_from_zlib
from worker.protocol import EvaluationOutcome

SHARES = ("eta", "eta_canvas", "eta_known")
COUNTS = ("n_c", "n_e")
MAX_COUNT = 10_000_000
WORLD_SCALE_M = 1_000.0
"""No path error or distance in a run exceeds this (a world spans at most 100 m)."""


def checked(raw: bytes | str, worker: str = "") -> EvaluationOutcome:
    """The posted outcome if it passes, else a failure saying why (and which worker the key claimed)."""
    try:
        outcome = EvaluationOutcome.model_validate_json(raw)
    except ValidationError as exc:
        return refused(f"unreadable ({exc.error_count()} problem(s))", worker)
    problem = _problem(outcome)
    return outcome if problem is None else refused(problem, outcome.worker or worker)


REFUSED = "refused outcome: "


def refused(reason: str, worker: str) -> EvaluationOutcome:
    """The failure recorded in place of an outcome that may not be recorded."""
    return EvaluationOutcome(error=f"{REFUSED}{reason}", worker=worker[:200])


def is_refusal(outcome: EvaluationOutcome) -> bool:
    return (outcome.error or "").startswith(REFUSED)


def _problem(outcome: EvaluationOutcome) -> str | None:
    """Why the outcome cannot be recorded, or None."""
    for name, value in _numbers(outcome.model_dump(exclude={"map_pgm_zlib"})):
        if not math.isfinite(value):
            return f"{name} is not finite ({value})"
    for name, value in (outcome.objectives or {}).items():
        if problem := _out_of_bounds(name, value):
            return f"objective {problem}"
    for name, value in outcome.measures.items():
        if problem := _out_of_bounds(name, value):
            return f"measure {problem}"
    if outcome.duration_s < 0:
        return f"duration_s is negative ({outcome.duration_s})"
    if outcome.map_pgm_zlib is not None:
        try:
            pgm_from_zlib(outcome.map_pgm_zlib)
        except MapRefused as exc:
            return str(exc)
    return None


def _out_of_bounds(name: str, value: float) -> str | None:
    unit = TRUTH_MEASURES[name].unit if name in TRUTH_MEASURES else None
    if name in SHARES or unit == "share":
        low, high = 0.0, 1.0
    elif name in COUNTS or unit == "count":
        low, high = 0.0, MAX_COUNT
    elif unit == "m":
        low, high = 0.0, WORLD_SCALE_M
    else:
        low, high = -MAX_COUNT, MAX_COUNT  # a measure the runner defines: finite and of a plausible size
    return None if low <= value <= high else f"{name} = {value:g} lies outside [{low:g}, {high:g}]"


def _numbers(value: Any, name: str = "") -> list[tuple[str, float]]:
    """Every float in a nested structure of dicts and lists, with its dotted place."""
    if isinstance(value, float):
        return [(name, value)]
    if isinstance(value, dict):
        return [pair for k, v in value.items() for pair in _numbers(v, f"{name}.{k}" if name else str(k))]
    if isinstance(value, list | tuple):
        return [pair for i, v in enumerate(value) for pair in _numbers(v, f"{name}.{i}")]
    return []
