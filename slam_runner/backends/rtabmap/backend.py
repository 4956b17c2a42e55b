"""Real RTAB-Map as the closed loop's back-end: every keyframe goes through the bridge, and the robot plans on
the occupancy grid RTAB-Map answers with, as explore_lite planned on rtabmap_ros's /map.

It offers the closed loop what the mimic offers (`process`, `version`, `poses`, `nodes`, `estimate`) plus
`live_window()`, the map to plan on, and asks for rendered RGB-D images (`wants_images`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from slam_runner.backends.rtabmap.bridge import Bridge, FrameReply, GridMap, SensorFrame
from slam_runner.backends.rtabmap.params import ODOMETRY_VARIANCE
from slam_runner.maps.occupancy import PLANNING_CELL_M, OccupancyMap, planning_window
from slam_runner.runs.recording import Frame
from slam_runner.se2 import between, compose
from slam_runner.sensors.kinect import scan_from_depth
from slam_runner.sensors.platform import CAMERA_HEIGHT_M, CAMERA_OFFSET_X_M, SCAN_RANGE_MIN_M, CameraModel

POSE_MOVED_M = 0.01  # GridGlobal/UpdateError: a graph change above this rebuilds the live map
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


class RtabmapBackend:
    """Drives one bridge session (already started) through a mapping run."""

    wants_images = True

    def __init__(self, bridge: Bridge, camera: CameraModel) -> None:
        self.bridge = bridge
        self.camera = camera
        self.image_bearings = camera.beam_bearings(camera.width_px)
        self.version = 0
        self.frame_stats: list[dict[str, float]] = []  # RTAB-Map's statistics, one dict per keyframe
        self._frames: dict[int, NodeFrame] = {}
        self._poses: dict[int, np.ndarray] = {}
        self._grid: GridMap | None = None
        self._last_id = 0

    def process(self, frame: Frame) -> None:
        if frame.rgbd is None:
            raise ValueError("real RTAB-Map needs the frame's RGB-D images (render them: wants_images)")
        reply = self.bridge.frame(self._sensor_frame(frame))
        self.frame_stats.append(reply.stats)
        self._remember(frame, reply)

    def _sensor_frame(self, frame: Frame) -> SensorFrame:
        """The frame as rtabmap_ros received it: images, and the scan depthimage_to_laserscan made of the depth
        image (640 beams; the mimic's 160-beam scan is its own speed-up, not what RTAB-Map saw)."""
        assert frame.rgbd is not None
        ranges = scan_from_depth(frame.rgbd.depth_mm, self.camera, SCAN_RANGE_MIN_M)
        valid = np.isfinite(ranges)
        r, b = ranges[valid].astype(np.float64), self.image_bearings[valid]
        scan_xy = np.column_stack([r * np.cos(b), r * np.sin(b)]).astype(np.float32)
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
        moved = any(
            np.hypot(*(pose[:2] - self._poses[i][:2])) > POSE_MOVED_M
            for i, pose in reply.poses.items()
            if i in self._poses
        )
        self.version += moved
        self._poses = reply.poses
        self._last_id = node
        if reply.grid is not None:
            self._grid = reply.grid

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
        return None if self._grid is None else live_window_of(self._grid)

    def frames_by_id(self) -> dict[int, NodeFrame]:
        return dict(self._frames)
