"""Wall time of one simulated mapping run on one core: closed loop (setups 2/3) against replay (setup 1).

    python bench/sim.py [--runs 20] [--world roboticslab]

Numba kernels are compiled (or loaded from cache) and the world and recording built before timing, as a
worker pays those once per process. Targets: closed loop median ≤ 0.3 s, replay median ≤ 0.1 s.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from slam_runner import make_recording, simulate
from slam_runner.kernels import warm_up


def timed(runs: int, **kwargs) -> list[float]:
    seconds = []
    for seed in range(runs):
        start = time.perf_counter()
        simulate({}, seed=seed, **kwargs)
        seconds.append(time.perf_counter() - start)
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--world", default="roboticslab")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core, as one worker has
    warm_up()
    for odometry in ("gazebo", "kobuki"):
        recording = make_recording(args.world, odometry)
        simulate({}, world=args.world, odometry=odometry)  # caches the world, imports everything
        rows = {
            "closed loop (noisy)": timed(args.runs, world=args.world, mode="noisy", odometry=odometry),
            "replay": timed(args.runs, world=args.world, mode="replay", odometry=odometry, recording=recording),
        }
        print(f"\n{args.world}, {odometry} odometry, {args.runs} runs each, one core")
        print(f"{'mode':22}{'median':>10}{'min':>10}{'max':>10}")
        for name, s in rows.items():
            print(f"{name:22}{statistics.median(s):>9.3f}s{min(s):>9.3f}s{max(s):>9.3f}s")
        ratio = statistics.median(rows["closed loop (noisy)"]) / statistics.median(rows["replay"])
        print(f"closed loop / replay: {ratio:.1f}x")


if __name__ == "__main__":
    main()
