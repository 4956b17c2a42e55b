"""Real GMapping as the closed loop's back-end (backends.base.Backend), fed as ROS's slam_gmapping feeds it: every
scan with the laser's odometry pose; the robot plans on the best particle's map, remade every
map_update_interval as slam_gmapping republishes /map, and navigates on map → odom from the last processed scan.

Ground truth needs no help from GMapping: its best particle's trajectory is one pose per processed scan, each
matched by its stamp to the frame that made it. η, which the thesis took from RTAB-Map's local maps, is here the
same mean over the processed scans of each scan's own local grid (obstacle / (obstacle + empty) cells, drawn as
RTAB-Map draws a local grid from a scan), since GMapping keeps no local maps; its global map is the objective map.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from slam_runner.backends.base import BackendResult
from slam_runner.backends.gmapping.bridge import GmappingBridge
from slam_runner.backends.gmapping.locate import GMAPPING_SOURCE
from slam_runner.maps.files import read_map_yaml
from slam_runner.maps.grid import assemble, canvas_half_size, local_grid_counts
from slam_runner.maps.occupancy import PLANNING_CELL_M, OccupancyMap, on_canvas, planning_window
from slam_runner.se2 import compose, inverse
from slam_runner.sensors.frame import Frame
from slam_runner.sensors.platform import Lidar

STAMP_EPOCH_S = 1_000_000.0  # stamps are epoch + simulated time, as the RTAB-Map bridge's


class GmappingBackend:
    """Drives one GMapping bridge (already initialised) through a mapping run."""

    wants_images = False
    wants_mimic_inputs = False

    def __init__(self, bridge: GmappingBridge, lidar: Lidar, map_update_interval_s: float) -> None:
        self.bridge = bridge
        self.lidar = lidar
        self.map_update_interval_s = map_update_interval_s
        self.laser_in_base = np.array([lidar.x_m, 0.0, 0.0])
        self._map_to_odom = np.zeros(3)
        self._grid: OccupancyMap | None = None
        self._last_map_s = -np.inf
        self._scans: dict[float, tuple[np.ndarray, np.ndarray]] = {}  # stamp → (true base pose, ranges)
        self._frames = 0
        self._processed = 0
        self._map_updates = 0

    def process(self, frame: Frame) -> None:
        self._frames += 1
        stamp = round(STAMP_EPOCH_S + frame.t_s, 6)
        laser_odom = compose(frame.odom, self.laser_in_base)
        ranges = np.where(np.isfinite(frame.ranges), frame.ranges, self.lidar.range_max_m)  # as slam_gmapping
        want_map = frame.t_s - self._last_map_s >= self.map_update_interval_s
        reply = self.bridge.scan(stamp, laser_odom, ranges, want_map)
        if reply.processed:  # slam_gmapping moves map → odom only on a processed scan
            self._processed += 1
            self._scans[stamp] = (np.asarray(frame.truth, float), frame.ranges)
            self._map_to_odom = compose(reply.best_pose, inverse(laser_odom))
        if reply.grid is not None:
            self._grid, self._last_map_s = reply.grid, frame.t_s
            self._map_updates += 1

    def estimate(self, odom: np.ndarray) -> np.ndarray:
        return compose(self._map_to_odom, np.asarray(odom, float))

    def live_window(self) -> OccupancyMap | None:
        return None if self._grid is None else planning_window(self._grid, PLANNING_CELL_M)

    def finish(self) -> BackendResult:
        with tempfile.TemporaryDirectory(prefix="mogaslam-gmapping-") as tmp:
            trajectory = self.bridge.finish(Path(tmp))
            gmapping_map = read_map_yaml(Path(tmp) / "map.yaml")
            pgm = (Path(tmp) / "map.pgm").read_bytes()
        seen = [(r, self._scans.get(round(float(r["stamp"]), 6))) for r in trajectory]
        rows = [(r, scan) for r, scan in seen if scan is not None]  # the best particle's poses of known scans
        laser = np.array([[r["x"], r["y"], r["yaw"]] for r, _ in rows]).reshape(-1, 3)
        estimated = compose(laser, inverse(self.laser_in_base)) if rows else laser
        truth = np.array([true for _, (true, _) in rows]).reshape(-1, 3)
        scans = [ranges for _, (_, ranges) in rows]
        bearings, cell = self.lidar.bearings(), gmapping_map.resolution_m
        half = canvas_half_size(estimated, truth)
        reference = assemble(truth, scans, bearings, cell, half, sensor_x_m=self.lidar.x_m)
        return BackendResult(
            node_ids=list(range(len(rows))),
            estimated=estimated,
            truth=truth,
            estimated_map=gmapping_map,
            reference_map=on_canvas(reference, gmapping_map),
            local_grids=[local_grid_counts(bearings, r, cell, self.lidar.x_m) for r in scans],
            closures=[],
            closures_rejected=0,
            stats={
                "backend": f"gmapping ({GMAPPING_SOURCE})",
                "nodes": len(rows),
                "scans": self._frames,
                "scans_processed": self._processed,
                "map_updates": self._map_updates,
            },
            map_file=pgm,
        )
