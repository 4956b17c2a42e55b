"""Does the mimic's optimisation check score real RTAB-Map's closures as RTAB-Map does? The same graph, both checks.

    python bench/optimiser_gap.py [--world twin_shelves] [--seeds 0 2 9 30] [--odometry kobuki]

`RGBD/OptimizeMaxError` refuses a closure when, after optimising the graph with it, some link's error exceeds that
many of its standard deviations (`graph::computeMaxGraphErrors`, Graph.cpp). Real RTAB-Map optimises with TORO
(`Optimizer/Strategy` 0, the only optimiser this build has) for `Optimizer/Iterations` 20, from poses recomputed
along the odometry links; so does the mimic's pose graph (backends/mimic/toro.py). This bench records real runs
with the launch's values (setup 3; the setup-1 recording, cached in ~/.mogaslam/recordings), reads every link
RTAB-Map kept from the database — its transform and information matrix — and, for each accepted loop or proximity
closure, rebuilds the graph as it stood when that closure was checked (the nodes up to the newer one, the links
kept before it) in the mimic's `PoseGraph` and checks the closure there. It prints, per closure, real RTAB-Map's
translation error ratio (`Loop/Optimization_max_error_ratio/` of the frame that accepted it) beside the mimic's
check of the same graph, and whether the closure was wrong (off the truth by > 0.2 m or 5°). Needs `mogaslam
rtabmap install`.
"""

from __future__ import annotations

import argparse
import sqlite3
from pathlib import Path

import numpy as np

from slam_runner import simulate
from slam_runner.backends.mimic.posegraph import Link, PoseGraph
from slam_runner.backends.rtabmap.locate import require_rtabmap
from slam_runner.runs.rtabmap import recording_database
from slam_runner.runs.world_cache import time_cap
from slam_runner.se2 import compose

NEIGHBOUR, GLOBAL_CLOSURE, PROXIMITY_CLOSURE = 0, 1, 2  # rtabmap::Link::Type
RATIO = "Loop/Optimization_max_error_ratio/"


def kept_links(database: Path) -> list[tuple[Link, int]]:
    """Every neighbour and closure link RTAB-Map kept, with its type: one direction per pair (older node first),
    ids as in the database, variances from its information matrix (x and yaw)."""
    with sqlite3.connect(database) as db:
        rows = db.execute("SELECT from_id, to_id, type, information_matrix, transform FROM Link").fetchall()
    links = []
    for source, to, kind, information, transform in rows:
        if source >= to or kind not in (NEIGHBOUR, GLOBAL_CLOSURE, PROXIMITY_CLOSURE):
            continue
        inf = np.frombuffer(information, dtype=np.float64).reshape(6, 6)
        m = np.frombuffer(transform, dtype=np.float32).reshape(3, 4)
        measured = (float(m[0, 3]), float(m[1, 3]), float(np.arctan2(m[1, 0], m[0, 0])))
        links.append((Link(source, to, measured, 1 / inf[0, 0], 1 / inf[5, 5]), kind))
    return links


def mimic_ratio(links: list[tuple[Link, int]], closure: Link) -> float:
    """The mimic's check of `closure` on the graph RTAB-Map had kept when it accepted it."""
    before = [(lk, kind) for lk, kind in links if lk.to <= closure.to and lk is not closure]
    ids = sorted({lk.source for lk, _ in before} | {lk.to for lk, _ in before} | {closure.source, closure.to})
    index = {node: i for i, node in enumerate(ids)}
    graph = PoseGraph(optimize_max_error=0.0)  # keep every link; only the ratio is wanted
    chain = {lk.to: lk for lk, kind in before if kind == NEIGHBOUR}
    pose = np.zeros(3)
    for node in ids:
        odometry = chain.get(node)
        link = None if odometry is None else _renumbered(odometry, index)
        if link is not None:
            pose = compose(graph.pose(link.source), np.array(link.measured))
        graph.add_node(index[node], link, pose)
    for lk, kind in sorted(before, key=lambda item: item[0].to):
        if kind != NEIGHBOUR:
            graph.try_closures([_renumbered(lk, index)])
    graph.try_closures([_renumbered(closure, index)])
    return graph.last_error_ratio


def _renumbered(link: Link, index: dict[int, int]) -> Link:
    return Link(index[link.source], index[link.to], link.measured, link.linear_variance, link.angular_variance)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="twin_shelves")
    parser.add_argument("--odometry", default="kobuki")
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 2, 9, 30])
    args = parser.parse_args(argv)
    install = require_rtabmap()
    print(f"{args.world}, {args.odometry} odometry, setup 3, the launch's values; per accepted closure:")
    print("| seed | closure (database ids) | kind | wrong | real RTAB-Map's ratio "
          "| the mimic's check of the same graph | real ÷ mimic |")  # fmt: skip
    print("|---" * 7 + "|")
    pairs = []
    for seed in args.seeds:
        database = recording_database(args.world, args.odometry, seed, time_cap(args.world, None), install)
        links = kept_links(database)
        closures = sorted((lk for lk, kind in links if kind != NEIGHBOUR), key=lambda lk: lk.to)
        run = simulate({}, world=args.world, mode="noisy", odometry=args.odometry, seed=seed, backend="rtabmap")
        records = sorted(run.closure_records, key=lambda r: r.newer)
        if len(records) != len(closures):
            print(f"| {seed} | {len(closures)} closures in the database, {len(records)} in the run: not paired |")
            continue
        for closure, record in zip(closures, records, strict=True):
            real = record.evidence.get(RATIO)
            mine = mimic_ratio(links, closure)
            shown = "–" if real is None else f"{real:.2f}"
            ratio = "–" if real is None or mine == 0 else f"{real / mine:.2f}"
            print(f"| {seed} | {closure.source} ~ {closure.to} | {record.kind} | {'yes' if record.wrong else 'no'} "
                  f"| {shown} | {mine:.2f} | {ratio} |")  # fmt: skip
            if real is not None and mine > 0:
                pairs.append((real, mine, record.wrong))
    for label, chosen in (("wrong", [p for p in pairs if p[2]]), ("correct", [p for p in pairs if not p[2]])):
        if chosen:
            quotient = np.array([real / mine for real, mine, _ in chosen])
            print(f"{label} closures: {len(chosen)}, real ÷ mimic median {np.median(quotient):.2f} "
                  f"(range {quotient.min():.2f}–{quotient.max():.2f})")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
