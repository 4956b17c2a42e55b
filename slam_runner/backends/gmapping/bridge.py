"""The client side of mogaslam-gmapping-bridge (cpp/main.cpp): INIT with GMapping's parameters, one SCAN per
laser scan, FINISH for the saved map and the best particle's trajectory (backends.bridge_process frames them)."""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from slam_runner.backends.bridge_process import DEFAULT_REPLY_TIMEOUT_S, BridgeProcess
from slam_runner.backends.gmapping.locate import GmappingInstall
from slam_runner.backends.launch import rtabmap_text
from slam_runner.maps.occupancy import OccupancyMap
from slam_runner.process import RunFailed

INIT, SCAN, FINISH = 1, 2, 3
SCAN_HEAD = struct.Struct("<4diI")
REPLY_HEAD = struct.Struct("<i3di")
GRID_HEAD = struct.Struct("<2i3d")
TRAJECTORY = np.dtype([("stamp", "<f8"), ("x", "<f8"), ("y", "<f8"), ("yaw", "<f8")])


class GmappingFailed(RunFailed):
    """GMapping's bridge crashed, hung, or refused a request; the message says which and why."""


@dataclass(frozen=True)
class ScanReply:
    processed: bool
    """GMapping took the scan (it moved linearUpdate/angularUpdate, or temporalUpdate passed)."""
    best_pose: np.ndarray
    """The best particle's laser pose (x, y, yaw) in the map frame."""
    grid: OccupancyMap | None


class GmappingBridge(BridgeProcess):
    NAME = "GMapping bridge"
    failure = GmappingFailed

    def __init__(self, install: GmappingInstall, timeout_s: float = DEFAULT_REPLY_TIMEOUT_S) -> None:
        super().__init__(install.binary(), install.env(), timeout_s)

    def init(self, parameters: dict[str, float], *, seed: int, beams: int, angle_increment: float, range_max_m: float):
        options = {"bridge/seed": seed, "bridge/beams": beams, "bridge/angle_increment": angle_increment}
        lines = [f"{name}\t{rtabmap_text(value)}" for name, value in {**parameters, **options}.items()]
        lines.append(f"bridge/range_max\t{rtabmap_text(range_max_m)}")
        return self._request(INIT, "\n".join(lines).encode()).decode()

    def scan(self, stamp_s: float, laser_odom: np.ndarray, ranges: np.ndarray, want_map: bool) -> ScanReply:
        head = SCAN_HEAD.pack(stamp_s, *map(float, laser_odom), int(want_map), len(ranges))
        body = memoryview(self._request(SCAN, head + np.ascontiguousarray(ranges, dtype="<f8").tobytes()))
        processed, x, y, yaw, has_map = REPLY_HEAD.unpack_from(body, 0)
        grid = None
        if has_map:
            rows, cols, x_min, y_min, delta = GRID_HEAD.unpack_from(body, REPLY_HEAD.size)
            offset = REPLY_HEAD.size + GRID_HEAD.size
            cells = np.frombuffer(body, dtype=np.int8, count=rows * cols, offset=offset).reshape(rows, cols).copy()
            grid = OccupancyMap(cells, delta, (x_min, y_min, 0.0))
        return ScanReply(bool(processed), np.array([x, y, yaw]), grid)

    def finish(self, out_dir: Path) -> np.ndarray:
        """Writes map.pgm/map.yaml into `out_dir`; the best particle's trajectory (stamp, x, y, yaw) rows."""
        body = memoryview(self._request(FINISH, str(out_dir).encode()))
        (count,) = struct.unpack_from("<I", body, 0)
        rows = np.frombuffer(body, dtype=TRAJECTORY, count=count, offset=4).copy()
        self.wait_exit()
        return rows
