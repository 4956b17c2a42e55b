"""Constraints: bounds on what a run measures besides its objectives, so that degenerate maps never win.

The thesis's maps are ranked on proxies alone, and a map that barely sees has few corners and contours: its SF
"best" had Kp/MaxDepth 0.58. A constraint such as "the map knows at least 20 m²" makes such a candidate
infeasible. Every ranking method then ranks the feasible members first, by its own rule and among themselves
only, the infeasible ones after them by how far they miss, and failed evaluations last — constraint domination
(Deb 2000; NSGA-II's and pymoo's rule).
"""

from __future__ import annotations

import math
from typing import Self

from pydantic import BaseModel, ConfigDict, Field, model_validator


class Constraint(BaseModel):
    """`min ≤ measure ≤ max` on a value every evaluation reports (e.g. `coverage_m2`)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    measure: str = Field(min_length=1, max_length=64, pattern=r"^[a-z][a-z0-9_]*$")
    min: float | None = Field(default=None, allow_inf_nan=False)
    max: float | None = Field(default=None, allow_inf_nan=False)

    @model_validator(mode="after")
    def _bounded(self) -> Self:
        if problem := bounds_problem(self.measure, self.min, self.max):
            raise ValueError(problem)
        return self

    def violation(self, value: float) -> float:
        """How far `value` lies outside the bounds, relative to the bound it misses (0 inside), so that
        constraints in different units add up."""
        if self.min is not None and value < self.min:
            return (self.min - value) / _scale(self.min)
        if self.max is not None and value > self.max:
            return (value - self.max) / _scale(self.max)
        return 0.0


def bounds_problem(measure: str, low: float | None, high: float | None) -> str | None:
    """What is wrong with the bounds of a constraint on `measure`, or None: it needs one, and min ≤ max."""
    if low is None and high is None:
        return f"a constraint on {measure} needs a min or a max"
    if low is not None and high is not None and low > high:
        return f"a constraint on {measure}: min {low:g} exceeds max {high:g}"
    return None


def _scale(bound: float) -> float:
    return abs(bound) if bound != 0 else 1.0


def total_violation(constraints: list[Constraint], measures: dict[str, float]) -> float:
    """The summed violation of every constraint; a measure that is missing or not finite violates without
    bound (+inf): nothing is assumed feasible that was not measured."""
    total = 0.0
    for constraint in constraints:
        value = measures.get(constraint.measure)
        if value is None or not math.isfinite(value):
            return math.inf
        total += constraint.violation(value)
    return total
