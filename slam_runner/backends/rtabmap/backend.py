"""Real RTAB-Map as the closed loop's back-end (backends.base.Backend): every keyframe goes through the bridge,
and the robot plans on the occupancy grid RTAB-Map answers with, as explore_lite planned on rtabmap_ros's /map.

`rtabmap_result` turns RTAB-Map's graph, links and maps into the BackendResult every run's result is built from,
for the bridge's runs and for rtabmap-reprocess's alike.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from slam_runner.backends.base import BackendResult, Closure, ClosureKind
from slam_runner.backends.launch import ODOMETRY_VARIANCE
from slam_runner.backends.rtabmap.bridge import Bridge, FrameReply, GridMap, LoopLink, SensorFrame
from slam_runner.backends.rtabmap.locate import RTABMAP_VERSION
from slam_runner.maps.files import read_map_yaml
from slam_runner.maps.occupancy import PLANNING_CELL_M, OccupancyMap, on_canvas, planning_window
from slam_runner.se2 import between, compose
from slam_runner.sensors.frame import Frame
from slam_runner.sensors.platform import CAMERA_HEIGHT_M, CAMERA_OFFSET_X_M, SCAN_RANGE_MIN_M, CameraModel, Lidar
from slam_runner.sensors.scan import scan_from_depth
from slam_runner.stopwatch import Stopwatch
from slam_runner.truth.closures import judge_closure

CLOSURE_KINDS: dict[int, ClosureKind] = {1: "global", 2: "proximity", 3: "proximity"}
"""RTAB-Map's Link::Type of a loop closure: global, proximity by space, proximity by time."""
EVIDENCE_STATISTICS = (
    "Loop/Highest_hypothesis_value/",
    "Loop/Hypothesis_ratio/",
    "Loop/Visual_words/",
    "Loop/Visual_matches/",
    "Loop/Visual_inliers/",
    "Loop/Visual_inliers_ratio/",
    "Loop/Optimization_max_error/",
    "Loop/Optimization_max_error_ratio/",
    "Loop/Optimization_max_ang_error/",
    "Proximity/Space_paths/",
    "Proximity/Space_detections_added_visually/",
    "Proximity/Space_detections_added_icp_multi/",
)
"""What a closure's trace keeps of the statistics of the frame that accepted it (Statistics.h's names)."""
STAMP_EPOCH_S = 1_000_000.0
"""Frames are stamped epoch + simulated time: RTAB-Map replaces a zero stamp by the wall clock, which made the
first node's stamp, and through it reprocessing's results, differ from run to run."""


@dataclass
class NodeFrame:
    """The frame that created an RTAB-Map node: what ground truth and the maps need to know of it."""

    id: int
    t_s: float
    odom: np.ndarray
    truth: np.ndarray
    ranges: np.ndarray
    local_grid: tuple[int, int, int] | None = None  # (obstacle, empty, ground) cells


def live_window_of(grid: GridMap) -> OccupancyMap:
    """RTAB-Map's grid as the explorer plans on it (pooled to 10 cm, cropped: occupancy.planning_window)."""
    return planning_window(OccupancyMap(grid.cells, grid.cell_m, (grid.x_min_m, grid.y_min_m, 0.0)), PLANNING_CELL_M)


def scan_points(ranges: np.ndarray, bearings: np.ndarray) -> np.ndarray:
    """A scan's returns as (N, 2) float32 points in its own frame; beams without a return (NaN) left out, as
    LaserScan's conversion to points leaves them."""
    valid = np.isfinite(ranges)
    r, b = ranges[valid].astype(np.float64), bearings[valid]
    return np.column_stack([r * np.cos(b), r * np.sin(b)]).astype(np.float32)


class RtabmapBackend:
    """Drives one bridge session (already started) through a mapping run. `maps_dir`: where the bridge leaves its
    map files at the end (a temporary directory if None).

    The global grid is fetched when the explorer asks for it (every plan, 3 s), not with every 1 Hz frame: the
    bridge updates it with every frame either way, so the grid planned on is the same, sent a third as often."""

    wants_images = True
    wants_mimic_inputs = False

    def __init__(self, bridge: Bridge, camera: CameraModel | None, maps_dir: Path | None = None) -> None:
        self.bridge = bridge
        self.maps_dir = maps_dir
        self.camera = camera
        self.image_bearings = camera.beam_bearings(camera.width_px) if camera is not None else None
        self.frame_stats: list[dict[str, float]] = []  # RTAB-Map's statistics, one dict per keyframe
        self._frames: dict[int, NodeFrame] = {}
        self._poses: dict[int, np.ndarray] = {}
        self.last_ids: list[int] = []  # RTAB-Map's last node id after each keyframe
        self.watch = Stopwatch()
        self._grid: GridMap | None = None
        self._grid_stale = False
        self._last_id = 0

    def process(self, frame: Frame) -> None:
        with self.watch.timing("scan"):
            sensor = self._sensor_frame(frame)
        reply = self.bridge.frame(sensor)
        self.frame_stats.append(reply.stats)
        self.last_ids.append(reply.last_id)
        self._remember(frame, reply)

    def _sensor_frame(self, frame: Frame) -> SensorFrame:
        """The frame as rtabmap_ros received it: images, and the scan depthimage_to_laserscan made of the depth
        image (640 beams, one per column; the mimic's scan is cast in the world instead, with the same bearings)."""
        if frame.rgbd is None or self.camera is None:
            raise ValueError("real RTAB-Map on a camera needs the frame's RGB-D images (render them: wants_images)")
        scan_xy = scan_points(scan_from_depth(frame.rgbd.depth_mm, self.camera, SCAN_RANGE_MIN_M), self.image_bearings)
        sensor = (CAMERA_OFFSET_X_M, 0.0, CAMERA_HEIGHT_M)
        return SensorFrame(
            stamp_s=STAMP_EPOCH_S + frame.t_s,
            odom=frame.odom,
            odom_variance=ODOMETRY_VARIANCE,
            fx=self.camera.fx,
            fy=self.camera.fx,
            cx=self.camera.cx,
            cy=self.camera.cy,
            camera_xyz=sensor,
            laser_xyz=sensor,
            scan_range_max_m=0.0,
            scan_xy=scan_xy,
            rgbd=frame.rgbd,
        )

    def _remember(self, frame: Frame, reply: FrameReply) -> None:
        node = reply.last_id
        if node > 0 and node not in self._frames:
            self._frames[node] = NodeFrame(node, frame.t_s, frame.odom.copy(), frame.truth.copy(), frame.ranges)
        if reply.local_grid is not None and node in self._frames:
            self._frames[node].local_grid = reply.local_grid
        self._poses = reply.poses
        self._last_id = node
        self._grid_stale = True

    @property
    def nodes(self) -> list[NodeFrame]:
        """The frames of the nodes in RTAB-Map's current graph, oldest first."""
        return [self._frames[i] for i in sorted(self._poses) if i in self._frames]

    @property
    def poses(self) -> np.ndarray:
        """(n, 3) optimised poses of `nodes`, in the same order."""
        return np.array([self._poses[n.id] for n in self.nodes]).reshape(-1, 3)

    def estimate(self, odom: np.ndarray) -> np.ndarray:
        """The map-frame pose at odometry `odom`: the last node's optimised pose plus the odometry since."""
        last = self._frames.get(self._last_id)
        if last is None or self._last_id not in self._poses:
            return np.asarray(odom, dtype=float)
        return compose(self._poses[self._last_id], between(last.odom, odom))

    def live_window(self) -> OccupancyMap | None:
        if self._grid_stale:
            self._grid, self._grid_stale = self.bridge.global_grid(), False
        return None if self._grid is None else live_window_of(self._grid)

    def frames_by_id(self) -> dict[int, NodeFrame]:
        return dict(self._frames)

    def finish(self) -> BackendResult:
        """RTAB-Map's final graph and maps (RTAB-Map's own map.pgm kept as it wrote it), the bridge closed."""
        frames = self.frames_by_id()
        with tempfile.TemporaryDirectory(prefix="mogaslam-rtabmap-") as tmp:
            out = self.maps_dir or Path(tmp)
            final = self.bridge.finish({i: f.truth for i, f in frames.items()}, out)
            estimated_map = read_map_yaml(out / "map.yaml")
            reference_map = read_map_yaml(out / "reference.yaml")
            pgm = (out / "map.pgm").read_bytes()  # its header names the bridge's RTAB-Map
        statistics = frame_statistics(self.frame_stats)
        return rtabmap_result(
            final.poses, final.links, frames, estimated_map, reference_map, statistics, map_file=pgm,
            closures_rejected=int(statistics["rejected_hypotheses"]),
            evidence=closure_evidence(self.last_ids, self.frame_stats),
        )  # fmt: skip


class RtabmapLidarBackend(RtabmapBackend):
    """Real RTAB-Map on a LiDAR alone (a TurtleBot3's LDS-01, launch TURTLEBOT3_SCAN): each frame is the scan, no
    images and no camera, as rtabmap_slam's node receives it when subscribed to /scan only."""

    wants_images = False

    def __init__(self, bridge: Bridge, lidar: Lidar, maps_dir: Path | None = None) -> None:
        super().__init__(bridge, None, maps_dir)
        self.lidar = lidar
        self.bearings = lidar.bearings()

    def _sensor_frame(self, frame: Frame) -> SensorFrame:
        """The LiDAR's returns as points in its own frame (scan_points)."""
        return SensorFrame(
            stamp_s=STAMP_EPOCH_S + frame.t_s,
            odom=frame.odom,
            odom_variance=ODOMETRY_VARIANCE,
            fx=0.0,
            fy=0.0,
            cx=0.0,
            cy=0.0,
            camera_xyz=(0.0, 0.0, 0.0),
            laser_xyz=(self.lidar.x_m, 0.0, self.lidar.height_m),
            scan_range_max_m=self.lidar.range_max_m,
            scan_xy=scan_points(frame.ranges, self.bearings),
            rgbd=None,
        )


def rtabmap_result(
    poses: dict[int, np.ndarray],
    links: list[LoopLink],
    frames: dict[int, NodeFrame],
    estimated_map: OccupancyMap,
    reference_map: OccupancyMap,
    stats: dict[str, float | int | str],
    *,
    map_file: bytes | None = None,
    closures_rejected: int = 0,
    closure_total: int | None = None,
    evidence: dict[tuple[int, int], dict[str, float]] | None = None,
) -> BackendResult:
    """RTAB-Map's graph (`poses` by node id) over the nodes whose frames are known, its loop-closure `links`
    judged against those frames' true poses (with the `evidence` of each, by (newer, older) node), the reference
    map moved onto the estimated map's canvas."""
    ids = [i for i in sorted(poses) if i in frames]
    grids = [frames[i].local_grid for i in ids if frames[i].local_grid is not None]
    evidence = evidence or {}
    closures = [_closure(link, frames, evidence) for link in links if link.kind in CLOSURE_KINDS]
    return BackendResult(
        node_ids=ids,
        estimated=np.array([poses[i] for i in ids]).reshape(-1, 3),
        truth=np.array([frames[i].truth for i in ids]).reshape(-1, 3),
        estimated_map=estimated_map,
        reference_map=on_canvas(reference_map, estimated_map),
        local_grids=[(o, e + g) for o, e, g in grids],
        closures=closures,
        closures_rejected=closures_rejected,
        stats={**stats, "backend": f"rtabmap {RTABMAP_VERSION}", "nodes": len(ids)},
        map_file=map_file,
        closure_total=closure_total,
    )


def _closure(
    link: LoopLink, frames: dict[int, NodeFrame], evidence: dict[tuple[int, int], dict[str, float]]
) -> Closure:
    """A link as a closure between its older and newer node (RTAB-Map's ids grow with time; the final graph's
    links run from either end), wrong by the one rule, with the figures of the frame that accepted it."""
    older, newer = sorted((link.source, link.target))
    kind, figures = CLOSURE_KINDS[link.kind], evidence.get((newer, older), {})
    a, b = frames.get(link.source), frames.get(link.target)
    if a is None or b is None:
        return Closure(older=older, newer=newer, kind=kind, wrong=False, evidence=figures)
    judgement = judge_closure(link.transform, a.truth, b.truth)  # the link: its target's pose in its source's frame
    return Closure(older, newer, kind, judgement.wrong, judgement, figures)


def closure_evidence(last_ids: list[int], per_frame: list[dict[str, float]]) -> dict[tuple[int, int], dict[str, float]]:
    """RTAB-Map's figures for the closures it accepted, by (newer, older) node: the statistics of the frame whose
    node is the newer one and whose `Loop/Id/` — the accepted loop hypothesis, else the frame's last proximity
    link (Rtabmap.cpp: `loopId`) — is the older one."""
    found = {}
    for node, stats in zip(last_ids, per_frame, strict=True):
        older = int(stats.get("Loop/Id/", 0))
        if older > 0:
            found[(node, older)] = {name: float(stats[name]) for name in EVIDENCE_STATISTICS if name in stats}
    return found


def frame_statistics(per_frame: list[dict[str, float]]) -> dict[str, float | int | str]:
    """What RTAB-Map logged per frame, summarised: words per frame, inliers of accepted closures."""
    words = [s["Keypoint/Current_frame/words"] for s in per_frame if s.get("Keypoint/Current_frame/words", 0) > 0]
    accepted = [s for s in per_frame if s.get("Loop/Id/", 0) > 0]
    inliers = [s["Loop/Visual_inliers/"] for s in accepted if s.get("Loop/Visual_inliers/", 0) > 0]
    return {
        "words_per_frame": float(np.mean(words)) if words else 0.0,
        "dictionary_size": int(per_frame[-1].get("Keypoint/Dictionary_size/words", 0)) if per_frame else 0,
        "inliers_per_closure": float(np.median(inliers)) if inliers else 0.0,
        "rejected_hypotheses": int(sum(s.get("Loop/RejectedHypothesis/", 0) for s in per_frame)),
        "rehearsal_merged": int(sum(s.get("Memory/Rehearsal_merged/", 0) > 0 for s in per_frame)),
    }
