"""Racing (irace, SMAC's intensification) within one generation: runs go to the candidates still in contention.

Every pool member first gets `min_runs` runs on the generation's shared seeds (run r of every member meets the
same noise). Then, round by round, each contender that an incumbent *statistically dominates* is eliminated and
gets no more runs; the others get their next run, until `max_runs`. The incumbents of a round are the contenders
not dominated on their mean over the round's runs (feasible ones first, as constraint domination ranks them).

Statistical dominance of candidate c by incumbent i over their k common runs: on every rank-relevant objective
i's mean is no worse, and on at least one a one-sided paired t-test of the differences c − i (df k − 1) rejects
"c is no worse" at `alpha` — each objective tested at `alpha`, uncorrected, as irace's t-test does. A difference
with no spread at all (deterministic runs) is decided by its sign. An infeasible incumbent never eliminates a
feasible candidate. The race is a pure function of the runs recorded so far, so `ask` can replay it at any step
and after any restart.

Elitist (irace's elitist race, SMAC's incumbent that keeps its runs): every generation races on the same
`max_runs` seeds and a member keeps the runs it made, so a surviving parent needs no new run and each child is
raced, run for run, against what the parents already have. The saving then comes mostly from not re-running the
parents, which a non-racing study with policy `once` also gets; the search sees only those `max_runs` seeds, so
only a verification on held-out seeds says whether its choice holds on others.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Self

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator
from scipy.special import stdtr

from ga.dominance import nondominated
from ga.numbers import JsonFloat, JsonInt


class Racing(BaseModel):
    """How a generation races its candidates."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    min_runs: JsonInt = Field(default=2, ge=2, le=50)
    """Runs every pool member gets before any test (a paired test needs two)."""
    max_runs: JsonInt = Field(default=10, ge=2, le=50)
    """Runs a candidate gets at most: one never eliminated gets exactly this many."""
    alpha: JsonFloat = Field(default=0.05, gt=0.0, lt=1.0)
    """Significance level of each paired test."""
    elitist: bool = False
    """Members keep their runs across generations, all raced on the same `max_runs` seeds (policy `once`); False:
    every generation races its whole pool afresh on seeds of its own (policy `every_generation`, setup 3)."""

    @model_validator(mode="after")
    def _ordered(self) -> Self:
        if self.min_runs > self.max_runs:
            raise ValueError("racing needs min_runs ≤ max_runs")
        return self


PENDING = None
"""A run not yet resolved (not asked, or in flight, or failed with attempts left)."""


FAILED = "failed"
"""A run that failed every attempt: its candidate is out of the race."""


@dataclass(frozen=True)
class RunTable:
    """A generation's runs as the race reads them: per candidate, per run index, the objective row (rank-relevant
    objectives only), FAILED or PENDING; and how far a candidate's first k runs miss the constraints."""

    rows: dict[int, list[np.ndarray | str | None]]
    violation: Callable[[int, int], float] = lambda candidate, k: 0.0
    """(candidate, k) → the constraint violation of the candidate's aggregate over its first k runs."""


@dataclass(frozen=True)
class RaceStatus:
    """Where a generation's race stands: the runs it needs now, or (when none) its outcome."""

    needed: list[tuple[int, int]]
    """(candidate, run) still to evaluate before the race can go on; empty when it is over."""
    runs: dict[int, int]
    """Successful runs each candidate has taken part in so far."""
    eliminated: dict[int, int]
    """Eliminated candidate → the incumbent that eliminated it."""
    failed: set[int]
    """Candidates with a run that failed every attempt: out of the race, ranked last (an eliminated member's
    `runs` are the runs it had when it was eliminated: it gets none after)."""

    @property
    def over(self) -> bool:
        return not self.needed


def race(table: RunTable, racing: Racing) -> RaceStatus:
    """Replay the race over the runs recorded so far: the runs it needs next, or its outcome. A member whose run
    failed every attempt took part in the rounds before that run (an elimination it made stands) and none after."""
    pool = list(table.rows)
    failed_at = {c: next((r for r, v in enumerate(table.rows[c]) if isinstance(v, str)), None) for c in pool}
    eliminated: dict[int, int] = {}
    k = racing.min_runs
    contenders = [c for c in pool if failed_at[c] is None or failed_at[c] >= k]
    needed = [(c, r) for c in contenders for r in range(k) if _pending(table, c, r)]
    while not needed:
        for loser, winner in eliminations(table, contenders, k, racing.alpha).items():
            eliminated[loser] = winner
        contenders = [c for c in contenders if c not in eliminated and failed_at[c] != k]
        if k >= racing.max_runs or not contenders:
            break
        needed = [(c, k) for c in contenders if _pending(table, c, k)]
        k += 1
    failed = {c for c, at in failed_at.items() if at is not None}
    runs = {c: _successes(table, c) for c in pool}
    return RaceStatus(needed=needed, runs=runs, eliminated=eliminated, failed=failed)


def _pending(table: RunTable, c: int, r: int) -> bool:
    row = table.rows[c]
    return r >= len(row) or row[r] is PENDING


def _successes(table: RunTable, c: int) -> int:
    return sum(1 for v in table.rows[c] if isinstance(v, np.ndarray))


def eliminations(table: RunTable, contenders: list[int], k: int, alpha: float) -> dict[int, int]:
    """Contenders some incumbent statistically dominates over runs 0..k−1 → that incumbent (the first such one in
    contender order, so the choice is deterministic)."""
    if len(contenders) < 2:
        return {}
    X = np.stack([np.stack([table.rows[c][r] for r in range(k)]) for c in contenders])  # (n, k, m)
    violation = np.array([table.violation(c, k) for c in contenders])
    means = X.mean(axis=1)
    feasible = violation <= 0
    judged = feasible if feasible.any() else np.ones(len(contenders), dtype=bool)
    incumbent = np.zeros(len(contenders), dtype=bool)
    incumbent[np.flatnonzero(judged)] = nondominated(means[judged])
    leaders = np.flatnonzero(incumbent)
    dominated = _statistically_dominated(X, leaders, alpha)  # (n, len(leaders))
    dominated &= feasible[leaders][None, :] | ~feasible[:, None]  # an infeasible incumbent spares a feasible one
    dominated[leaders, np.arange(leaders.size)] = False
    losers = np.flatnonzero(dominated.any(axis=1))
    return {contenders[j]: contenders[int(leaders[np.argmax(dominated[j])])] for j in losers}


def _statistically_dominated(X: np.ndarray, incumbents: np.ndarray, alpha: float) -> np.ndarray:
    """(n, len(incumbents)): whether row incumbents[j] of X (n, k, m) statistically dominates row i over the k
    paired runs."""
    D = X[:, None, :, :] - X[incumbents][None, :, :, :]  # c − i per run: positive = c worse
    mean = D.mean(axis=2)
    p = paired_p_worse(D)
    no_worse = (mean >= 0).all(axis=2)
    return no_worse & (p < alpha).any(axis=2)


def paired_p_worse(D: np.ndarray) -> np.ndarray:
    """One-sided p-values of paired t-tests that the differences along axis −2 (runs) have a positive mean;
    zero-spread differences: 0 if positive, 1 otherwise."""
    k = D.shape[-2]
    mean = D.mean(axis=-2)
    sd = D.std(axis=-2, ddof=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = mean / (sd / np.sqrt(k))
    p = 1.0 - stdtr(k - 1, np.where(np.isfinite(t), t, 0.0))
    exact = ~(sd > 1e-12 * np.maximum(1.0, np.abs(mean)))
    return np.where(exact, np.where(mean > 0, 0.0, 1.0), p)
