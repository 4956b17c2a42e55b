"""The mimic's CPU seconds per run, an old tree's beside this one's, in alternating sittings on one core.

    python bench/sim_cpu.py --old /tmp/wt0 [--runs 12] [--sittings 3]

(`git worktree add /tmp/wt0 COMMIT` makes the old tree.) Each sitting runs the same measurement in a fresh process
per tree — this script with the tree's slam_runner first on PYTHONPATH — old, then new: the median CPU time
(`time.process_time`, which a shared host's steal does not inflate the way it does wall time) of `--runs` runs per
odometry model and mode in roboticslab, closed loop (setup 3) and replay (setup 1). Targets: closed loop ≤ 0.15 s,
replay ≤ 0.05 s.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve()


def measure(runs: int) -> dict[str, float]:
    """Median CPU seconds per run, keyed "odometry mode" (executed in the tree's own process)."""
    from slam_runner import make_recording, simulate
    from slam_runner.sensors.kernels import warm_up

    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core, as one worker has
    warm_up()
    medians = {}
    for odometry in ("gazebo", "kobuki"):
        recording = make_recording("roboticslab", odometry)
        simulate({}, world="roboticslab", odometry=odometry)  # the world cached, everything imported
        for mode, extra in (("closed loop", {"mode": "noisy"}), ("replay", {"mode": "replay", "recording": recording})):
            cpu = []
            for seed in range(runs):
                started = time.process_time()
                simulate({}, seed=seed, world="roboticslab", odometry=odometry, **extra)
                cpu.append(time.process_time() - started)
            medians[f"{odometry} {mode}"] = statistics.median(cpu)
    return medians


def sitting(tree: Path, runs: int) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    argv = [sys.executable, str(HERE), "--measure", "--runs", str(runs)]
    out = subprocess.run(argv, env=env, cwd=tree, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--old", type=Path, help="the old tree (a git worktree)")
    parser.add_argument("--runs", type=int, default=12)
    parser.add_argument("--sittings", type=int, default=3)
    parser.add_argument("--measure", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        print(json.dumps(measure(args.runs)))
        return
    new = HERE.parent.parent
    trees = {"old": args.old, "new": new} if args.old else {"new": new}
    rows: dict[str, dict[str, list[float]]] = {}
    for _ in range(args.sittings):
        for label, tree in trees.items():
            for key, value in sitting(tree, args.runs).items():
                rows.setdefault(key, {}).setdefault(label, []).append(value)
    print(f"median CPU s per run, roboticslab, {args.runs} runs a sitting, one core; each sitting's figure")
    for key, by in rows.items():
        cells = "   ".join(f"{label} " + " / ".join(f"{v:.3f}" for v in values) for label, values in by.items())
        ratio = statistics.median(by["new"]) / statistics.median(by["old"]) if "old" in by else float("nan")
        print(f"  {key:20} {cells}   new ÷ old {ratio:.2f}")


if __name__ == "__main__":
    main()
