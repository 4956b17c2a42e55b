"""Real RTAB-Map beside the mimic: what it costs and what it sees. Prints, never asserts.

    python bench/rtabmap.py [--seeds 3] [--world roboticslab]

- install: the seconds `mogaslam rtabmap install` recorded for each step's last run (its stamp file);
- the Kinect renderer: milliseconds per 640×480 RGB-D frame along a real exploration, both platforms;
- per frame: GFTT keypoints OpenCV finds in the rendered image (RTAB-Map's detector, before its 500 cap), the
  words RTAB-Map's statistics report (Keypoint/Current_frame/words) and RTAB-Map's own time (Timing/Total/ms);
- per evaluation: wall seconds of the mimic and of real RTAB-Map in setups 1 (replay), 2 and 3, median over
  seeds, and the ratio.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import cv2
import numpy as np

from slam_runner import simulate
from slam_runner.backends.launch import DEMO_TURTLEBOT_MAPPING
from slam_runner.backends.rtabmap.locate import require_rtabmap
from slam_runner.runs.world_cache import world_and_bank
from slam_runner.se2 import compose
from slam_runner.sensors.kinect import render_rgbd
from slam_runner.sensors.platform import CAMERA_OFFSET_X_M, platform


def install_seconds() -> None:
    stamp = require_rtabmap().prefix / "mogaslam-install.json"
    seconds = json.loads(stamp.read_text()).get("seconds", {}) if stamp.is_file() else {}
    print("install (mogaslam rtabmap install: seconds of each step's last run; make is incremental, so a re-run")
    print("after a configure change shows a relink, not a full build):")
    for step in ("packages", "rtabmap", "bridge"):
        print(f"  {step:<10} {seconds[step]:>8.1f}" if step in seconds else f"  {step:<10} not recorded")


def render_and_keypoints(world: str, poses: np.ndarray) -> None:
    loaded, _ = world_and_bank(world)
    gftt_quality = float(DEMO_TURTLEBOT_MAPPING.get("GFTT/QualityLevel", 0.001))
    print(f"\nKinect renderer, {len(poses)} frames along a real route in {world} (640x480, one core):")
    print(f"  {'platform':<9} {'median ms':>10} {'min':>7} {'max':>7} {'GFTT keypoints/frame':>22}")
    for name in ("gazebo", "kobuki"):
        camera = platform(name).camera
        render_rgbd(loaded, camera, np.array([1.0, 1.0, 0.0]), np.random.default_rng(0))  # compiled already
        times, keypoints = [], []
        for k, pose in enumerate(poses):
            at = compose(pose, np.array([CAMERA_OFFSET_X_M, 0.0, 0.0]))
            started = time.perf_counter()
            frame = render_rgbd(loaded, camera, at, np.random.default_rng([1, k]))
            times.append((time.perf_counter() - started) * 1000)
            grey = cv2.cvtColor(frame.bgr, cv2.COLOR_BGR2GRAY)
            found = cv2.goodFeaturesToTrack(grey, 5000, gftt_quality, 7, mask=(frame.depth_mm > 0).astype(np.uint8))
            keypoints.append(0 if found is None else len(found))
        print(
            f"  {name:<9} {statistics.median(times):>10.1f} {min(times):>7.1f} {max(times):>7.1f} "
            f"{statistics.median(keypoints):>22.0f}"
        )


def evaluations(world: str, seeds: int) -> np.ndarray:
    print(f"\nseconds per evaluation, {world}, gazebo odometry, default parameters, median of {seeds} seeds:")
    print(f"  {'setup':<16} {'mimic s':>8} {'rtabmap s':>10} {'ratio':>7} {'words/frame':>12} {'rtabmap ms/frame':>17}")
    route = None
    for setup, mode in ((1, "replay"), (2, "deterministic"), (3, "noisy")):
        cost = {}
        for backend in ("mimic", "rtabmap"):
            runs = [simulate({}, backend=backend, world=world, mode=mode, seed=s) for s in range(seeds)]
            if backend == "rtabmap" and mode == "replay":
                simulate({}, backend=backend, world=world, mode=mode, seed=0)  # the recording exists now: time again
                runs = [simulate({}, backend=backend, world=world, mode=mode, seed=s) for s in range(seeds)]
            cost[backend] = statistics.median(r.duration_s for r in runs)
            if backend == "rtabmap":
                words = statistics.median(r.stats.get("words_per_frame", 0) for r in runs)
                per_frame = statistics.median(r.stats.get("rtabmap_ms_per_frame", 0) for r in runs)
                if mode == "noisy":
                    route = np.array(runs[0].true_path)
        words_text = f"{words:>12.0f}" if mode != "replay" else f"{'(reprocess)':>12}"
        frame_text = f"{per_frame:>17.1f}" if mode != "replay" else f"{'':>17}"
        print(
            f"  {setup} ({mode}){'':<{13 - len(mode)}} {cost['mimic']:>8.2f} {cost['rtabmap']:>10.2f} "
            f"{cost['rtabmap'] / cost['mimic']:>6.1f}x{words_text}{frame_text}"
        )
    assert route is not None
    start = np.array(world_and_bank(world)[0].start_pose)
    return np.array([compose(start, p) for p in route])  # node poses back in world coordinates


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--world", default="roboticslab")
    args = parser.parse_args()
    install_seconds()
    route = evaluations(args.world, args.seeds)
    render_and_keypoints(args.world, route)


if __name__ == "__main__":
    main()
