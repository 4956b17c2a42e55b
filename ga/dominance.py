"""Pareto dominance on an (n, m) array of minimised objectives (rows: candidates, columns: objectives).

a dominates b  ⇔  a ≤ b in every objective and a < b in at least one, i.e. all(a ≤ b) and not all(a ≥ b).
The n × n comparison runs in row blocks so memory stays bounded (10,000 candidates: ~10 MB a block).
"""

from __future__ import annotations

import numpy as np

_BLOCK_ROWS = 1024


def _as_objectives(F: np.ndarray) -> np.ndarray:
    F = np.asarray(F, dtype=float)
    if F.ndim != 2:
        raise ValueError(f"objectives must be an (n, m) array, got shape {F.shape}")
    if np.isnan(F).any():
        raise ValueError("objectives contain NaN; record failures as +inf")
    return F


def dominance_counts(F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(count, rank): how many rows each row dominates, and how many rows dominate it. One pass for both."""
    F = _as_objectives(F)
    n = F.shape[0]
    count = np.zeros(n, dtype=np.int64)
    rank = np.zeros(n, dtype=np.int64)
    for start in range(0, n, _BLOCK_ROWS):
        block = F[start : start + _BLOCK_ROWS]  # (b, m)
        # axes: (block row i, any row j); True where block row i is ≤ (≥) row j in every objective
        all_le = np.ones((block.shape[0], n), dtype=bool)
        all_ge = np.ones((block.shape[0], n), dtype=bool)
        for k in range(F.shape[1]):
            col = block[:, k, None]
            all_le &= col <= F[None, :, k]
            all_ge &= col >= F[None, :, k]
        dominates = all_le & ~all_ge  # (b, n): block row i dominates row j
        count[start : start + block.shape[0]] = dominates.sum(axis=1)
        rank += dominates.sum(axis=0)
    return count, rank


def dominance_count(F: np.ndarray) -> np.ndarray:
    """DC: the number of pool members each candidate dominates (higher is better)."""
    return dominance_counts(F)[0]


def dominance_rank(F: np.ndarray) -> np.ndarray:
    """DR: the number of pool members that dominate each candidate (0 = non-dominated; lower is better)."""
    return dominance_counts(F)[1]


def nondominated(F: np.ndarray) -> np.ndarray:
    """Boolean mask of the rows no other row dominates (the Pareto front of the pool)."""
    return dominance_rank(F) == 0
