"""What the ranking sees of a candidate's several runs: their mean, median, worst, or CVaR.

A real RTAB-Map map is often decided by the rare broken run (a wrong loop closure), which a mean over a few runs
hides or exaggerates: `worst` ranks a candidate by its worst run, `cvar` by the mean of its worst `cvar_level`
share of runs (conditional value at risk; every objective is minimised, so "worst" is the largest value), and
`median` ignores one outlier in three. A rate measure (`broken_runs`: 1 for a broken run, 0 otherwise) is always
averaged, whatever the choice: its mean over the runs is the broken-run rate the study bounds or minimises.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from statistics import fmean
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from ga.numbers import JsonFloat

AggregateName = Literal["mean", "median", "worst", "cvar"]

RATE_MEASURES = frozenset({"broken_runs"})
"""Per-run 0/1 measures whose mean over runs is a rate: averaged under every aggregate."""


class Aggregate(BaseModel):
    """How a candidate's runs combine into the one value per objective that it is ranked on."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    how: AggregateName = "mean"
    """mean, median, worst (the largest value: every objective is minimised), or cvar (the mean of the worst
    `cvar_level` share)."""
    cvar_level: JsonFloat = Field(default=0.25, gt=0.0, le=1.0)
    """`cvar` only: the share of the worst runs averaged (0.25 of 8 runs: the worst 2; at least one run)."""

    def of(self, values: Sequence[float], name: str = "") -> float:
        """The aggregate of one objective's (or measure's) values over a candidate's runs."""
        x = np.asarray(values, dtype=float)
        if x.size == 0:
            raise ValueError("no runs to aggregate")
        if x.size == 1:
            return float(x[0])
        if self.how == "mean" or name in RATE_MEASURES:
            return fmean(values)  # exactly what `repeats` averaged with before aggregates existed
        if self.how == "median":
            return float(np.median(x))
        if self.how == "worst":
            return float(x.max())
        worst_first = np.sort(x)[::-1]
        return float(worst_first[: max(1, math.ceil(self.cvar_level * x.size - 1e-9))].mean())

    def of_runs(self, runs: Sequence[dict[str, float]]) -> dict[str, float]:
        """Every name all the runs report, aggregated (a name some run lacks is left out)."""
        names = [n for n in runs[0] if all(n in r for r in runs)] if runs else []
        return {n: self.of([r[n] for r in runs], n) for n in names}

    def label(self) -> str:
        """How reports name it: `mean`, `median`, `worst`, `CVaR 25 %`."""
        return f"CVaR {self.cvar_level:.0%}".replace("%", " %") if self.how == "cvar" else self.how
