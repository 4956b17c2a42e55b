"""Where a real RTAB-Map closed-loop run's wall time went, as `RunResult.timings` (seconds unless named `_ms`).

- `render_s`, `scan_s`, `plan_s`: the Kinect renderer, the scan made of its depth image, the explorer (its
  live map fetched and planned on);
- `bridge_encode_s`, `bridge_exchange_s`, `bridge_decode_s`: a frame's bytes made, sent and answered (the
  exchange holds the bridge's work), and the reply read;
- `rtabmap_s` (RTAB-Map's own `Timing/Total/ms`, summed) and its largest parts (`rtabmap_<part>_s`), the global
  grid's update in the bridge (`grid_update_s`), and the exchange beyond what the bridge measured itself
  (`bridge_overhead_s`: pipes, copies, the bridge's own parsing);
- `python_s`: the rest of the exploration loop (control, physics, odometry); what follows it (the final maps,
  ground truth) is the run's `duration_s` less all of these;
- `per_node_{first,middle,last}_tenth_s`: the wall time per RTAB-Map node in the run's first, middle and last
  tenth of keyframes, so that a cost growing faster than the run's length shows; `rtabmap_per_node_..._tenth_s`
  the same of RTAB-Map's own time, to tell its growth from the rest's.
"""

from __future__ import annotations

import numpy as np

from slam_runner.backends.rtabmap.backend import RtabmapBackend
from slam_runner.runs.closed_loop import Trace

RTABMAP_PARTS = {
    "features": ("TimingMem/Keypoints_detection/ms", "TimingMem/Descriptors_extraction/ms",
                 "TimingMem/Keypoints_3D/ms"),
    "dictionary": ("TimingMem/Add_new_words/ms",),
    "compression": ("TimingMem/Compressing_data/ms",),
    "local_grid": ("TimingMem/Occupancy_grid/ms",),
    "loop_closure": ("Timing/Likelihood_computation/ms", "Timing/Posterior_computation/ms",
                     "Timing/Hypotheses_creation/ms", "Timing/Hypotheses_validation/ms"),
    "proximity": ("Timing/Proximity_by_space_search/ms", "Timing/Proximity_by_space_visual/ms",
                  "Timing/Proximity_by_space/ms", "Timing/Proximity_by_time/ms"),
    "closure_links": ("Timing/Add_loop_closure_link/ms",),
    "optimisation": ("Timing/Map_optimization/ms",),
}  # fmt: skip
"""RTAB-Map's statistics (Statistics.cpp, Memory.cpp timers) summed into the parts a reader asks about."""


def closed_loop_timings(trace: Trace, backend: RtabmapBackend) -> dict[str, float]:
    frames = backend.frame_stats

    def total_s(*names: str) -> float:
        return sum(s.get(n, 0.0) for s in frames for n in names) / 1000.0

    exchange = backend.bridge.watch.seconds["exchange"]
    bridge_measured = total_s("Bridge/Process/ms", "Bridge/LocalGrid/ms", "Bridge/GridUpdate/ms", "Bridge/Reply/ms")
    timings = {
        "render_s": trace.watch.seconds["render"],
        "scan_s": backend.watch.seconds["scan"],
        "plan_s": trace.watch.seconds["plan"],
        "bridge_encode_s": backend.bridge.watch.seconds["encode"],
        "bridge_exchange_s": exchange,
        "bridge_decode_s": backend.bridge.watch.seconds["decode"],
        "rtabmap_s": total_s("Timing/Total/ms"),
        **{f"rtabmap_{part}_s": total_s(*names) for part, names in RTABMAP_PARTS.items()},
        "grid_update_s": total_s("Bridge/GridUpdate/ms"),
        "bridge_overhead_s": max(0.0, exchange - bridge_measured),
    }
    looped = sum(trace.watch.seconds.values())
    timings["python_s"] = max(0.0, sum(trace.keyframe_wall_s) - looped)
    per_frame = [f.get("Timing/Total/ms", 0.0) / 1000.0 for f in frames]
    return {**timings, **per_node_along_the_run(trace.keyframe_wall_s, backend.last_ids, per_frame)}


def per_node_along_the_run(
    keyframe_wall_s: list[float], last_ids: list[int], rtabmap_s: list[float]
) -> dict[str, float]:
    """Wall seconds, and RTAB-Map's own, per new node in the first, middle and last tenth of the keyframes."""
    count = len(keyframe_wall_s)
    if count < 10 or len(last_ids) != count or len(rtabmap_s) != count:
        return {}
    newest = np.maximum.accumulate(np.asarray(last_ids))
    new_nodes = np.diff(np.concatenate([[0], newest]))
    tenths = np.array_split(np.arange(count), 10)
    out = {}
    for name, tenth in (("first", tenths[0]), ("middle", tenths[4]), ("last", tenths[-1])):
        nodes = max(int(new_nodes[tenth].sum()), 1)
        out[f"per_node_{name}_tenth_s"] = float(np.sum(np.asarray(keyframe_wall_s)[tenth])) / nodes
        out[f"rtabmap_per_node_{name}_tenth_s"] = float(np.sum(np.asarray(rtabmap_s)[tenth])) / nodes
    return out
