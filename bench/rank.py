"""How long each ranking method takes on pools of 100, 1,000 and 10,000 candidates (3 objectives).

    python bench/rank.py

Objectives are integer-valued like n_c and n_e (many ties) mixed with a continuous eta. Each figure is the
best of 5 runs. Target: ≤ 1 s for 10,000.
"""

from __future__ import annotations

import time

import numpy as np

from ga import RANKERS, make_ranker

SIZES = (100, 1_000, 10_000)
REPEATS = 5


def pool(n: int, rng: np.random.Generator) -> np.ndarray:
    return np.column_stack([rng.integers(20, 200, n), rng.integers(5, 60, n), rng.uniform(0.001, 0.02, n)])


def best_time(name: str, F: np.ndarray) -> float:
    ranker, ids = make_ranker(name), np.arange(F.shape[0])
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        ranker.rank(F, ids, generation=0)
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    rng = np.random.default_rng(0)
    pools = {n: pool(n, rng) for n in SIZES}
    print(f"{'method':8}" + "".join(f"{n:>14,}" for n in SIZES) + "   10k / 1k")
    for name in RANKERS:
        seconds = [best_time(name, pools[n]) for n in SIZES]
        cells = "".join(f"{s * 1e3:>12.2f}ms" for s in seconds)
        print(f"{name:8}{cells}   {seconds[2] / seconds[1]:8.1f}x")


if __name__ == "__main__":
    main()
