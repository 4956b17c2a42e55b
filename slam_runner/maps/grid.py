"""Occupancy grid assembly from scans at poses, as RTAB-Map 0.23.8 assembles its global grid.

Each node's local grid is RTAB-Map's (maps.local_grid: the scan's points as obstacles, rays from the sensor that
clear cells until they enter an obstacle cell); the global map adds logodds(ProbMiss 0.4) once per node to the
cells its empty corners fall in and logodds(ProbHit 0.7) once per node to its points' cells, clamped to
[logodds(0.1192), logodds(0.971)]; a touched cell is occupied when its value ≥ 0 (OccupancyThr 0.5). No-return
beams clear nothing. The canvas covers at least [−10, 10] m around the origin (GridGlobal/MinSize 20), as
RTAB-Map's does, which fixes the denominator of η.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from slam_runner.maps.local_grid import LocalGrid, add_local_grid, local_grid
from slam_runner.maps.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyMap

LOGODDS_HIT = math.log(0.7 / 0.3)
LOGODDS_MISS = math.log(0.4 / 0.6)
LOGODDS_MIN = math.log(0.1192 / (1 - 0.1192))
LOGODDS_MAX = math.log(0.971 / (1 - 0.971))
ODDS = np.array([LOGODDS_MISS, LOGODDS_HIT, LOGODDS_MIN, LOGODDS_MAX])
MIN_HALF_SIZE_M = 10.0


class _Key:
    """An array as a cache key: hashed and compared by its bytes, dtype and shape."""

    def __init__(self, array: np.ndarray, dtype: type | None = None) -> None:
        self.array = np.asarray(array, dtype)
        self._id = (self.array.tobytes(), self.array.dtype.str, self.array.shape)

    def __hash__(self) -> int:
        return hash(self._id)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _Key) and self._id == other._id


@functools.lru_cache(maxsize=1024)  # a building run's nodes; 40 kB a grid (95 kB at most): ≤ 100 MB a process
def _local_grid(bearings: _Key, ranges: _Key, resolution_m: float, sensor_x_m: float) -> LocalGrid:
    b, r = bearings.array, ranges.array
    valid = np.isfinite(r)
    reach, angle = r[valid].astype(np.float64), b[valid]
    points = np.column_stack([sensor_x_m + reach * np.cos(angle), reach * np.sin(angle)])
    return local_grid(points, (sensor_x_m, 0.0), resolution_m)


def scan_local_grid(bearings: np.ndarray, ranges: np.ndarray, resolution_m: float, sensor_x_m: float) -> LocalGrid:
    """A scan's local grid in its base frame (the scanner `sensor_x_m` ahead of the base), cached by the arrays'
    contents: the estimated and the reference map, the live map's rebuilds and η all draw the same node's."""
    return _local_grid(_Key(bearings), _Key(ranges), resolution_m, sensor_x_m)


class LogOddsGrid:
    """A fixed canvas of log-odds cells; row 0 is the lowest y (ROS order). Each `add_scan` is the next node."""

    def __init__(self, resolution_m: float, half_size_m: float = MIN_HALF_SIZE_M, *, sensor_x_m: float) -> None:
        self.resolution_m = resolution_m
        self.sensor_x_m = sensor_x_m  # where the scanner sits ahead of the base (the platform's)
        cells = round(2 * half_size_m / resolution_m)
        self.origin_m = (-cells * resolution_m / 2, -cells * resolution_m / 2)
        self._origin = np.array(self.origin_m)
        self.logodds = np.zeros((cells, cells), dtype=np.float32)
        self.touched = np.zeros((cells, cells), dtype=bool)
        self._writers = np.full((2, cells, cells), -1, dtype=np.int32)  # the last node that cleared / hit a cell
        self._nodes = 0

    def add_scan(self, pose: np.ndarray, bearings: np.ndarray, ranges: np.ndarray) -> None:
        """One node's local grid at base `pose` (x, y, yaw), from the scanner's scan."""
        grid = scan_local_grid(bearings, ranges, self.resolution_m, self.sensor_x_m)
        pose = np.asarray(pose, dtype=np.float64)
        add_local_grid(
            self.logodds, self.touched, self._writers, self._nodes, grid.empty, grid.hits, pose, self._origin,
            self.resolution_m, ODDS,
        )  # fmt: skip
        self._nodes += 1

    def to_map(self) -> OccupancyMap:
        grid = np.full(self.logodds.shape, UNKNOWN, dtype=np.int8)
        grid[self.touched] = FREE
        grid[self.touched & (self.logodds >= 0)] = OCCUPIED
        return OccupancyMap(grid=grid, resolution_m=self.resolution_m, origin_m=(*self.origin_m, 0.0))


def canvas_half_size(*pose_sets: np.ndarray, reach_m: float = 6.0) -> float:
    """The half-size (m) of a square canvas around the origin holding every pose's scan: at least 10 m."""
    extent = max((float(np.abs(p[:, :2]).max()) for p in pose_sets if len(p)), default=0.0)
    return max(MIN_HALF_SIZE_M, math.ceil(extent + reach_m))


def assemble(
    poses: np.ndarray,
    scans: list[np.ndarray],
    bearings: np.ndarray,
    resolution_m: float,
    half_size_m: float,
    *,
    sensor_x_m: float,
    reuse: bool = False,
) -> OccupancyMap:
    """The global map of `scans` placed at base `poses` (n, 3), on a canvas of ±half_size_m. `reuse`: the map
    comes from (and stays in) a small cache keyed by the arrays' contents, for the same scans at the same poses
    assembled again and again (replay's reference maps: every candidate keeps nearly the same frames as nodes);
    such a map is read-only."""
    if reuse:
        key = (_Key(poses, float), tuple(_Key(s) for s in scans), _Key(bearings), resolution_m, half_size_m)
        return _assembled_cached(*key, sensor_x_m)
    grid = LogOddsGrid(resolution_m, half_size_m, sensor_x_m=sensor_x_m)
    for pose, ranges in zip(poses, scans, strict=True):
        grid.add_scan(pose, bearings, ranges)
    return grid.to_map()


@functools.lru_cache(maxsize=32)
def _assembled_cached(
    poses: _Key, scans: tuple[_Key, ...], bearings: _Key, resolution_m: float, half_size_m: float, sensor_x_m: float
) -> OccupancyMap:
    grid = LogOddsGrid(resolution_m, half_size_m, sensor_x_m=sensor_x_m)
    for pose, ranges in zip(poses.array.reshape(-1, 3), scans, strict=True):
        grid.add_scan(pose, bearings.array, ranges.array)
    assembled = grid.to_map()
    assembled.grid.flags.writeable = False
    return assembled


def local_grid_counts(
    bearings: np.ndarray, ranges: np.ndarray, resolution_m: float, sensor_x_m: float
) -> tuple[int, int]:
    """(obstacles, empty cells) of one node's local grid from its scan, as RTAB-Map's 2D local grid counts them:
    obstacles are the scan's hit *points* (not deduplicated into cells) and empty the cells its rays cleared.
    These are the counts the thesis's η averages."""
    grid = scan_local_grid(bearings, ranges, resolution_m, sensor_x_m)
    return len(grid.hits), len(grid.empty)


def local_map_eta(counts: list[tuple[float, float]]) -> float:
    """The thesis's η (§6.2.2): the mean over local maps of occupied / (occupied + empty) cells."""
    ratios = [o / (o + e) for o, e in counts if o + e > 0]
    return float(np.mean(ratios)) if ratios else 0.0
