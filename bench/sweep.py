"""One-parameter-at-a-time sensitivity of the simulated run, in both odometry models.

    python bench/sweep.py [--seeds 8] [--world roboticslab] [--backend mimic|rtabmap] [--odometry gazebo kobuki]

Each row: one parameter value (the others at the demo launch's defaults), averaged over `--seeds` noisy runs
(seeds 0..N-1, the same seeds for every row: common random numbers). Columns: the thesis objectives and the
ground truth — ATE, occupied precision, accepted and wrong loop closures. `--backend rtabmap` makes every map
with real RTAB-Map 0.23.8 (seconds per run instead of a tenth: use fewer seeds).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from slam_runner import simulate

SWEEPS = {
    "Vis/MinInliers": [10, 12, 15, 18, 20],
    "Kp/MaxDepth": [0.0, 0.4, 1.0, 2.0, 3.0, 4.0, 5.0, 8.0, 10.0],
    "Mem/RehearsalSimilarity": [0.0, 0.3, 0.6, 0.9, 1.0],
}
COLUMNS = ("n_c", "n_e", "eta", "ATE cm", "occ prec", "closures", "wrong")


def row(params: dict, odometry: str, world: str, seeds: int, backend: str) -> np.ndarray:
    values = []
    for seed in range(seeds):
        r = simulate(params, world=world, mode="noisy", odometry=odometry, seed=seed, backend=backend)
        gt = r.ground_truth
        values.append(
            [
                r.metrics.n_c,
                r.metrics.n_e,
                r.objectives["eta"] * 1e3,
                gt.ate_m * 100,
                gt.occupied_precision,
                gt.closures_accepted,
                gt.closures_wrong,
            ]
        )
    return np.mean(values, axis=0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--world", default="roboticslab")
    parser.add_argument("--backend", choices=("mimic", "rtabmap"), default="mimic")
    parser.add_argument("--odometry", nargs="+", choices=("gazebo", "kobuki"), default=["gazebo", "kobuki"])
    args = parser.parse_args()
    started = time.perf_counter()
    for odometry in args.odometry:
        for name, values in SWEEPS.items():
            print(
                f"\n{name}  ({args.backend}, {odometry} odometry, {args.world}, mean of {args.seeds} noisy runs; "
                "eta in 1e-3)"
            )
            print(f"{'value':>8} " + " ".join(f"{c:>9}" for c in COLUMNS))
            for value in values:
                cells = row({name: value}, odometry, args.world, args.seeds, args.backend)
                text = " ".join(f"{c:>9.3f}" if i in (2, 4) else f"{c:>9.2f}" for i, c in enumerate(cells))
                print(f"{value:>8g} {text}")
    print(f"\n{time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
