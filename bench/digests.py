"""Digests of runs, to prove that a change of layout or a de-duplication changed no run's result.

    python bench/digests.py > before.txt        # on the old commit
    python bench/digests.py --compare before.txt # on the new one: exits 1 if any run's digest differs

64 mimic runs (two rooms × both odometries × four parameter sets × replay, deterministic and two noisy seeds) and,
with `--real`, three real RTAB-Map runs (deterministic, noisy, replay). A digest is the SHA-256 of a run's result
as JSON without what measures the machine instead of the run: its wall time and its timings. `--exclude NAME`
leaves out a field of RunResult the older commit did not have yet (its digests were taken without it).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from itertools import product
from pathlib import Path

from slam_runner import simulate
from slam_runner.runs.result import RunResult

PARAMETER_SETS = (
    {},
    {"Vis/MinInliers": 25, "Kp/MaxDepth": 3.0, "Mem/RehearsalSimilarity": 0.2},
    {"Vis/MinInliers": 8, "Kp/MaxDepth": 0.0, "Mem/RehearsalSimilarity": 0.9},
    {"Rtabmap/LoopThr": 0.05, "RGBD/OptimizeMaxError": 1.0, "Kp/MaxFeatures": 200},
)
RUNS = [("deterministic", 0), ("noisy", 1), ("noisy", 2), ("replay", 0)]


def digest(result, exclude: frozenset[str] = frozenset()) -> str:
    """The run's result without what measures the machine (RunResult.MACHINE_FIELDS) nor `exclude`, hashed."""
    data = json.loads(result.model_dump_json(exclude=RunResult.MACHINE_FIELDS | exclude))
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


def mimic_runs():
    for world, odometry, (index, params), (mode, seed) in product(
        ("roboticslab", "qbot2_room"), ("gazebo", "kobuki"), enumerate(PARAMETER_SETS), RUNS
    ):
        key = f"mimic {world} {odometry} set{index} {mode} s{seed}"
        yield (
            key,
            lambda p=params, w=world, m=mode, o=odometry, s=seed: simulate(
                p, world=w, mode=m, odometry=o, seed=s, time_cap_s=120
            ),
        )


def real_runs():
    for mode, odometry, params in (
        ("deterministic", "gazebo", {}),
        ("noisy", "kobuki", PARAMETER_SETS[1]),
        ("replay", "gazebo", PARAMETER_SETS[2]),
    ):
        key = f"rtabmap roboticslab {odometry} {mode} s1"
        yield (
            key,
            lambda p=params, m=mode, o=odometry: simulate(
                p, world="roboticslab", mode=m, odometry=o, seed=1, time_cap_s=60, backend="rtabmap"
            ),
        )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--real", action="store_true", help="also three real RTAB-Map runs")
    parser.add_argument("--compare", metavar="FILE", help="digests printed by an earlier run of this script")
    parser.add_argument("--exclude", nargs="*", default=[], metavar="NAME", help="fields the older commit lacked")
    args = parser.parse_args()
    before = dict(line.rsplit(" ", 1) for line in Path(args.compare).read_text().splitlines()) if args.compare else {}
    runs = [*mimic_runs(), *(real_runs() if args.real else [])]
    differ = 0
    for key, run in runs:
        now = digest(run(), frozenset(args.exclude))
        was = before.get(key)
        differ += was is not None and was != now
        note = "" if was is None else ("  same" if was == now else f"  DIFFERS (was {was})")
        print(f"{key} {now}", file=sys.stdout)
        if note:
            print(f"  {key}:{note}", file=sys.stderr)
    if args.compare:
        compared = sum(key in before for key, _ in runs)
        print(f"{compared} runs compared, {differ} differ", file=sys.stderr)
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
