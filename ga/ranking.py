"""Ranking methods behind one interface, chosen by name: DC, DR, SF (thesis 5.4) and NSGA-II.

Every method orders a pool best-first from an (n, m) array of minimised objectives.

Constraint domination (all methods, ga.constraints): feasible rows first, ranked by the method among themselves
only; then infeasible rows, least violation first; rows with a failed evaluation (any objective +inf) last.
Tie rule: among rows the method scores equally, the lower candidate id wins — the older candidate, so a parent
keeps its place against a child that is only as good. NSGA-II breaks ties within a front by larger crowding
distance first, then by id.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import moocore
import numpy as np

from ga.dominance import dominance_counts


@dataclass(frozen=True)
class Ranking:
    """A pool's order (row indices, best first) and each row's score under the method."""

    order: np.ndarray
    score: np.ndarray
    score_name: str

    @property
    def positions(self) -> np.ndarray:
        """The 0-based place of every row in the order."""
        positions = np.empty_like(self.order)
        positions[self.order] = np.arange(self.order.size)
        return positions


class Ranker(ABC):
    """One ranking method; `rank` must be deterministic given (F, ids, generation)."""

    name: ClassVar[str]
    score_name: ClassVar[str]

    def rank(self, F: np.ndarray, ids: np.ndarray, generation: int, violation: np.ndarray | None = None) -> Ranking:
        """Rows of F (n, m: minimised objectives) best first; `violation` (n,) ≥ 0, 0 = feasible (default)."""
        F = np.asarray(F, dtype=float)
        ids = np.asarray(ids)
        if F.ndim != 2 or F.shape[0] != ids.shape[0]:
            raise ValueError(f"need F of shape (n, m) and n ids; got {F.shape} and {ids.shape}")
        violation = np.zeros(F.shape[0]) if violation is None else np.asarray(violation, dtype=float)
        if violation.shape != ids.shape or (violation < 0).any():
            raise ValueError(f"need n violations ≥ 0; got shape {violation.shape}")
        failed = ~np.isfinite(F).all(axis=1)
        infeasible = ~failed & (violation > 0)
        score = np.full(F.shape[0], np.nan)
        feasible = np.flatnonzero(~failed & ~infeasible)
        keys: list[np.ndarray] = [ids]
        if feasible.size:
            feasible_score, feasible_keys = self._score(F[feasible], generation)
            score[feasible] = feasible_score
            for key in feasible_keys:  # most significant last, as np.lexsort wants
                full = np.zeros(F.shape[0])
                full[feasible] = key
                keys.append(full)
        keys.append(np.where(infeasible, violation, 0.0))
        keys.append(infeasible)
        keys.append(failed)
        order = np.lexsort(keys)
        return Ranking(order=order, score=score, score_name=self.score_name)

    @abstractmethod
    def _score(self, F: np.ndarray, generation: int) -> tuple[np.ndarray, list[np.ndarray]]:
        """(score per row, sort keys least-significant first, each ascending = better) for finite F."""


class DominanceCount(Ranker):
    """DC: the number of pool members a candidate dominates; the higher, the better."""

    name = "dc"
    score_name = "dominance_count"

    def _score(self, F: np.ndarray, generation: int) -> tuple[np.ndarray, list[np.ndarray]]:
        count, _ = dominance_counts(F)
        return count.astype(float), [-count]


class DominanceRank(Ranker):
    """DR: the number of pool members dominating a candidate; 0 (non-dominated) is best."""

    name = "dr"
    score_name = "dominance_rank"

    def _score(self, F: np.ndarray, generation: int) -> tuple[np.ndarray, list[np.ndarray]]:
        _, rank = dominance_counts(F)
        return rank.astype(float), [rank]


class SwitchingFitness(Ranker):
    """SF: one objective at a time, cycling through the objectives every `switch_every` generations."""

    name = "sf"
    score_name = "current_objective"

    def __init__(self, switch_every: int = 5) -> None:
        if switch_every < 1:
            raise ValueError("switch_every must be at least 1")
        self.switch_every = switch_every

    def objective_index(self, generation: int, n_objectives: int) -> int:
        """Which objective generation `generation` (0-based) optimises."""
        return (generation // self.switch_every) % n_objectives

    def _score(self, F: np.ndarray, generation: int) -> tuple[np.ndarray, list[np.ndarray]]:
        current = F[:, self.objective_index(generation, F.shape[1])]
        return current, [current]


class NSGA2(Ranker):
    """NSGA-II: non-dominated front (0 best), then larger crowding distance."""

    name = "nsga2"
    score_name = "front"

    def _score(self, F: np.ndarray, generation: int) -> tuple[np.ndarray, list[np.ndarray]]:
        front = np.asarray(moocore.pareto_rank(F), dtype=np.int64)
        crowding = np.zeros(F.shape[0])
        for f in np.unique(front):
            members = np.flatnonzero(front == f)
            crowding[members] = crowding_distance(F[members])
        return front.astype(float), [-crowding, front]


def crowding_distance(F: np.ndarray) -> np.ndarray:
    """Deb et al. (2002): per objective, the normalised gap between a row's neighbours; extremes get +inf.

    An objective on which every row is equal adds nothing (no row is an extreme of it), so identical rows
    get identical distances and the id decides between them.
    """
    n, m = F.shape
    distance = np.zeros(n)
    if n <= 2:
        return np.full(n, np.inf)
    for k in range(m):
        order = np.argsort(F[:, k], kind="stable")
        values = F[order, k]
        span = values[-1] - values[0]
        if span > 0:
            distance[order[0]] = distance[order[-1]] = np.inf
            distance[order[1:-1]] += (values[2:] - values[:-2]) / span
    return distance


RANKERS: dict[str, type[Ranker]] = {r.name: r for r in (DominanceCount, DominanceRank, SwitchingFitness, NSGA2)}


def make_ranker(name: str, *, switch_every: int = 5) -> Ranker:
    """The ranker registered under `name` (dc, dr, sf, nsga2)."""
    if name not in RANKERS:
        raise ValueError(f"unknown ranking method {name!r}; known: {', '.join(RANKERS)}")
    if name == SwitchingFitness.name:
        return SwitchingFitness(switch_every)
    return RANKERS[name]()
