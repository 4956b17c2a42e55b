"""Does the mimic's registration succeed where real RTAB-Map's does? The same two keyframes through both back-ends.

    python bench/pairs.py [--world roboticslab] [--pairs 200] [--seed 1] [--out pairs]

bench/calibrate.py compares whole runs, where the route, the node count and the closures all differ at once.
This isolates one link of that chain: registration without a guess, as RTAB-Map's proximity detection runs it.
Pairs of poses are drawn in the world's free space, B within RTAB-Map's proximity gate of A (0.15–1 m,
±45°); both keyframes are rendered once, and each back-end is fed A, a spacer halfway, then B, with
Mem/STMSize 2 so that A is the only working-memory node when B arrives and is not linked to it (the proximity
search skips linked nodes, and the previous node always is). Vis/MinInliers is lowered to 6 so that the counts
below the thesis's gate of 10–20 are seen; global closure and rehearsal are off. Per bin of distance and yaw
change it prints how often each back-end would pass the default gate of 15 inliers and their median inliers;
then, over all pairs both back-ends tried, how often they agree on passing, the ratio of median inliers and
their Spearman ρ. Writes `pairs.json` (every pair). Needs `mogaslam rtabmap install`.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
from scipy import stats as scipy_stats
from tqdm import tqdm

from slam_runner.backends.mimic.backend import RtabmapMimic
from slam_runner.backends.mimic.params import RtabmapParams
from slam_runner.backends.rtabmap.backend import RtabmapBackend
from slam_runner.backends.rtabmap.bridge import Bridge
from slam_runner.backends.rtabmap.locate import RtabmapInstall, require_rtabmap
from slam_runner.backends.rtabmap.params import bridge_parameters
from slam_runner.runs.closed_loop import Clearance
from slam_runner.runs.world_cache import world_and_bank
from slam_runner.se2 import between
from slam_runner.sensors.frame import Frame
from slam_runner.sensors.platform import platform
from slam_runner.sensors.rig import Sensors
from slam_runner.world.model import World

GATE_INLIERS = 15  # the default Vis/MinInliers
DISTANCE_M = (0.15, 1.0)
YAW_DEG = 45.0
CLEARANCE_M = 0.3
MIN_FEATURES = 30  # a keyframe facing a bare wall from up close says nothing about registration
PAIR_PARAMETERS = {
    "Mem/STMSize": 2,
    "Vis/MinInliers": 6,
    "Rtabmap/LoopThr": 1.0,
    "Mem/RehearsalSimilarity": 1.0,
    "RGBD/ProximityPathFilteringRadius": 1.5,
    "RGBD/ProximityAngle": 60.0,
}
DISTANCE_BINS_M = ((0.15, 0.4), (0.4, 0.7), (0.7, 1.0))
YAW_BINS_DEG = ((0, 15), (15, 30), (30, 45))


class Keyframes(Sensors):
    """The keyframes of a robot on `world_name` with Gazebo's odometry, standing at given poses (odometry = truth)."""

    def __init__(self, world_name: str, seed: int) -> None:
        world, bank = world_and_bank(world_name)
        super().__init__(world, platform("gazebo"), bank)
        self.seed = seed

    def at(self, base_pose: np.ndarray, t_s: float, key: int) -> Frame:
        sensor_rng = np.random.default_rng([self.seed, key, 2])
        image_rng = np.random.default_rng([self.seed, key, 4])
        return self.frame(base_pose, t_s, between(self.start, base_pose), sensor_rng, image_rng)


def draw_pair(world: World, clearance: Clearance, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Two base poses in free space, B within the proximity gate of A."""
    x_min, y_min, x_max, y_max = world.floor_extent
    while True:
        a = np.array([rng.uniform(x_min, x_max), rng.uniform(y_min, y_max), rng.uniform(-math.pi, math.pi)])
        distance, bearing = rng.uniform(*DISTANCE_M), rng.uniform(-math.pi, math.pi)
        turn_rad = math.radians(rng.uniform(-YAW_DEG, YAW_DEG))
        b = a + np.array([distance * math.cos(bearing), distance * math.sin(bearing), turn_rad])
        if clearance.at(a[0], a[1]) > CLEARANCE_M and clearance.at(b[0], b[1]) > CLEARANCE_M:
            return a, b


def mimic_inliers(frames: list[Frame], keyframes: Keyframes, seed: int) -> int | None:
    """Inliers of the mimic's proximity registration of the last frame to the first (None: not attempted)."""
    params = RtabmapParams.from_names(PAIR_PARAMETERS)
    mimic = RtabmapMimic(params, keyframes.platform.camera, np.random.default_rng(seed))
    for frame in frames:
        mimic.process(frame)
    tried = [a for a in mimic.stats.attempts if a.kind == "proximity"]
    return tried[0].inliers if tried else None


def real_inliers(frames: list[Frame], keyframes: Keyframes, install: RtabmapInstall) -> int | None:
    """The same for real RTAB-Map: its statistics report inliers of accepted links only, so a failed
    registration (fewer than 6 inliers, or none found) counts 0."""
    with Bridge(install, timeout_s=120.0) as bridge:
        bridge.init(bridge_parameters(PAIR_PARAMETERS), None)
        backend = RtabmapBackend(bridge, keyframes.platform.camera)
        for frame in frames:
            backend.process(frame)
    last = backend.frame_stats[-1]
    if not last.get("Proximity/Space_visual_paths_checked/", 0):
        return None
    return int(last.get("Loop/Visual_inliers/", 0)) if last.get("Loop/Id/", 0) > 0 else 0


def measure(world_name: str, count: int, seed: int) -> list[dict]:
    keyframes = Keyframes(world_name, seed)
    clearance = Clearance(keyframes.world, keyframes.platform.body.height_m)
    install = require_rtabmap()
    rng = np.random.default_rng([seed, 2020])
    rows: list[dict] = []
    drawn = 0
    with tqdm(total=count, desc=f"pairs {world_name}", unit="pair") as progress:
        while len(rows) < count:
            a, b = draw_pair(keyframes.world, clearance, rng)
            middle = np.append((a[:2] + b[:2]) / 2, (a[2] + b[2]) / 2)
            key, drawn = 3 * drawn, drawn + 1  # each keyframe's own noise streams
            frames = [keyframes.at(pose, 1.0 + k, key + k) for k, pose in enumerate((a, middle, b))]
            if min(frames[0].observation.word.size, frames[2].observation.word.size) < MIN_FEATURES:
                continue
            rows.append(
                {
                    "a": a.tolist(),
                    "b": b.tolist(),
                    "distance_m": float(np.hypot(*(b[:2] - a[:2]))),
                    "yaw_deg": abs(math.degrees(b[2] - a[2])),
                    "mimic": mimic_inliers(frames, keyframes, seed=key),
                    "real": real_inliers(frames, keyframes, install),
                }
            )
            progress.update()
    return rows


def report(rows: list[dict]) -> dict:
    both = [r for r in rows if r["mimic"] is not None and r["real"] is not None]
    print(f"{len(rows)} pairs, {len(both)} registered by both back-ends")
    print(f"{'distance m':>10} {'yaw deg':>7} {'pairs':>5} | pass at 15: mimic  real | median inliers: mimic  real")
    for d_lo, d_hi in DISTANCE_BINS_M:
        for y_lo, y_hi in YAW_BINS_DEG:
            cell = [r for r in both if d_lo <= r["distance_m"] < d_hi and y_lo <= r["yaw_deg"] < y_hi]
            if not cell:
                continue
            mimic, real = (np.array([r[k] for r in cell]) for k in ("mimic", "real"))
            passed = f"{(mimic >= GATE_INLIERS).mean():5.2f} {(real >= GATE_INLIERS).mean():5.2f}"
            medians = f"{np.median(mimic):5.0f} {np.median(real):5.0f}"
            print(f"{d_lo:.2f}–{d_hi:.2f} {y_lo:3d}–{y_hi:<3d} {len(cell):5d} | {passed:>23} | {medians:>27}")
    mimic, real = (np.array([r[k] for r in both], dtype=float) for k in ("mimic", "real"))
    summary = {
        "pairs": len(rows),
        "both": len(both),
        "pass_mimic": float((mimic >= GATE_INLIERS).mean()),
        "pass_real": float((real >= GATE_INLIERS).mean()),
        "agree_on_pass": float(((mimic >= GATE_INLIERS) == (real >= GATE_INLIERS)).mean()),
        "median_inliers_mimic": float(np.median(mimic)),
        "median_inliers_real": float(np.median(real)),
        "spearman_inliers": float(scipy_stats.spearmanr(mimic, real)[0]),
    }
    print(
        f"all: pass at 15 mimic {summary['pass_mimic']:.2f} real {summary['pass_real']:.2f}, "
        f"agree on pass {summary['agree_on_pass']:.2f}; median inliers mimic {summary['median_inliers_mimic']:.0f} "
        f"real {summary['median_inliers_real']:.0f} "
        f"(×{summary['median_inliers_mimic'] / max(summary['median_inliers_real'], 1):.2f}); "
        f"Spearman ρ of inliers {summary['spearman_inliers']:.2f}"
    )
    return summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--world", default="roboticslab")
    parser.add_argument("--pairs", type=int, default=200)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, default=Path("pairs"))
    args = parser.parse_args()
    rows = measure(args.world, args.pairs, args.seed)
    summary = report(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "pairs.json"
    path.write_text(json.dumps({"world": args.world, "seed": args.seed, "summary": summary, "pairs": rows}, indent=1))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
