"""Wall time of one simulated mapping run on one core: closed loop (setups 2/3) against replay (setup 1).

    python bench/sim.py [--runs 20] [--world roboticslab] [--building tb3_office] [--building-runs 5]

Numba kernels are compiled (or loaded from cache) and the world and recording built before timing, as a
worker pays those once per process. Targets (RoboticsLab, Gazebo odometry): replay median ≤ 0.03 s, closed
loop no slower than before (0.16 s on the commit before the replay work, measured the same way). Then a
building (a world derived from a real map, explored until no frontier is left, Kobuki odometry): its median
wall time beside the room's, with the simulated time, nodes, coverage, ATE and agreement with its source map
(as saved and aligned on the run's path).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from slam_runner import make_recording, simulate
from slam_runner.sensors.kernels import warm_up


def building(world: str, runs: int, room_median_s: float) -> None:
    """Closed-loop runs of a building, one seed each, and how they compare with the room's."""
    simulate({}, world=world, mode="noisy", odometry="kobuki", seed=0, time_cap_s=20)  # world and bank cached
    results = [simulate({}, world=world, mode="noisy", odometry="kobuki", seed=seed) for seed in range(runs)]
    print(f"\n{world} (building), kobuki odometry, noisy, {runs} runs, one core")
    print(
        f"{'seed':>4}{'wall':>9}{'simulated':>11}{'nodes':>7}{'coverage':>10}{'ATE':>8}"
        f"{'saved P/R':>13}{'aligned P/R':>14}{'stop':>18}"
    )
    for seed, r in enumerate(results):
        gt, source = r.ground_truth, r.ground_truth.source_map
        print(
            f"{seed:>4}{r.duration_s:>8.1f}s{gt.exploration_time_s:>10.0f}s{r.stats['nodes']:>7}{gt.coverage:>10.3f}"
            f"{gt.ate_m * 100:>6.1f}cm{_pair(source):>13}{_pair(source.aligned if source else None):>14}"
            f"{r.stats['stop_reason']:>18}"
        )
    good = [s for s in (r.ground_truth.source_map for r in results) if s and s.aligned]
    if good:
        both = sum(min(s.aligned.occupied_precision, s.aligned.occupied_recall) >= 0.8 for s in good)
        precision = statistics.median(s.aligned.occupied_precision for s in good)
        recall = statistics.median(s.aligned.occupied_recall for s in good)
        print(f"aligned: median precision {precision:.2f}, recall {recall:.2f}; both >= 0.8 in {both} of {len(good)}")
    median = statistics.median(r.duration_s for r in results)
    per_node = statistics.median(r.duration_s / max(r.stats["nodes"], 1) for r in results)
    ratio = median / room_median_s
    print(f"median {median:.1f} s wall ({per_node * 1000:.0f} ms per node); building / room: {ratio:.0f}x")


def _pair(agreement) -> str:
    """'precision/recall' of a source-map agreement, '-' for a world without a source map."""
    return f"{agreement.occupied_precision:.2f}/{agreement.occupied_recall:.2f}" if agreement else "-"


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
    parser.add_argument("--building", default="tb3_office", help="a large world ('' to skip)")
    parser.add_argument("--building-runs", type=int, default=5)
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
        room_median_s = statistics.median(rows["closed loop (noisy)"])
    if args.building:
        building(args.building, args.building_runs, room_median_s)


if __name__ == "__main__":
    main()
