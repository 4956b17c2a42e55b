"""The mimic's live /map, the one the explorer plans on during a closed-loop run.

Real RTAB-Map serves its own map; the mimic draws one as rtabmap_ros's /map is drawn: its nodes' scans at its
optimised poses on RTAB-Map's 5 cm grid, added incrementally and rebuilt whenever the graph moves, pooled to the
explorer's 10 cm.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from slam_runner.maps.grid import MIN_HALF_SIZE_M, LogOddsGrid
from slam_runner.maps.occupancy import PLANNING_CELL_M, OccupancyMap, planning_window
from slam_runner.world.model import World

LIVE_GRID_CELL_M = 0.05  # Grid/CellSize: the live map is made as RTAB-Map makes /map, then pooled to plan on


def live_half_size(world: World) -> float:
    """Half the live map's canvas (m): the whole world around the start, whatever the drift, and never less
    than RTAB-Map's 20 m minimum."""
    x_min, y_min, x_max, y_max = world.bounds
    x, y, _ = world.start_pose
    reach = max(math.hypot(cx - x, cy - y) for cx in (x_min, x_max) for cy in (y_min, y_max))
    return max(MIN_HALF_SIZE_M, math.ceil(reach + 2.0))


class ScanLiveMap:
    """Scans added as nodes appear, all of them again at the new poses after the graph moved (`version`)."""

    def __init__(self, bearings: np.ndarray, half_size_m: float, sensor_x_m: float) -> None:
        self.bearings = bearings
        self.half_size_m = half_size_m
        self.sensor_x_m = sensor_x_m
        self.grid = self._empty()
        self.nodes = 0
        self.version = 0

    def _empty(self) -> LogOddsGrid:
        return LogOddsGrid(LIVE_GRID_CELL_M, self.half_size_m, sensor_x_m=self.sensor_x_m)

    def window(self, poses: np.ndarray, scans: Sequence[np.ndarray], version: int) -> OccupancyMap:
        """The planning window of the nodes' `scans` at their `poses`, the graph at `version`."""
        if version != self.version:  # the graph moved: rebuild the live map at the new poses
            self.grid = self._empty()
            self.nodes, self.version = 0, version
        for index in range(self.nodes, len(scans)):
            self.grid.add_scan(poses[index], self.bearings, scans[index])
        self.nodes = len(scans)
        return planning_window(self.grid.to_map(), PLANNING_CELL_M)
