"""Occupancy grid assembly from scans at poses, with RTAB-Map's log-odds rule.

Each node's local grid comes from its laser scan (occupancy2DFromLaserScan): the cells of returns are hits; the
cells each return's ray crosses on its way from the sensor are free (RTAB-Map's rayTrace, 4-connected, though
rayTrace also stops at another return's cell); no-return beams clear nothing. Only cells a ray crosses: a polygon
through the returns also cleared the slivers between rays that end at different depths and cells behind a wall's
surface, which opened gaps in walls and left the explorer frontiers that RTAB-Map's own map did not have. The global
map adds logodds(ProbMiss 0.4) to free cells and logodds(ProbHit 0.7) to hits, clamped to [logodds(0.1192),
logodds(0.971)]; a touched cell is occupied when its value ≥ 0 (OccupancyThr 0.5). The canvas covers at least
[−10, 10] m around the origin (GridGlobal/MinSize 20), as RTAB-Map's does, which fixes the denominator of η.
"""

from __future__ import annotations

import functools
import math

import cv2
import numpy as np

from slam_runner.maps.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyMap

LOGODDS_HIT = math.log(0.7 / 0.3)
LOGODDS_MISS = math.log(0.4 / 0.6)
LOGODDS_MIN = math.log(0.1192 / (1 - 0.1192))
LOGODDS_MAX = math.log(0.971 / (1 - 0.971))
MIN_HALF_SIZE_M = 10.0


def ray_cells(shape: tuple[int, int], sensor: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """(rows, cols) bool mask of the cells crossed by the rays from `sensor` (2,) to each of `ends` (K, 2), both
    in float cell coordinates (col, row), cell k spanning [k, k + 1): RTAB-Map's rayTrace, 4-connected."""
    drawn = np.zeros(shape, dtype=np.uint8)
    if len(ends):
        rays = np.empty((len(ends), 2, 2), dtype=np.int32)  # axes: (ray, [from, to], [col, row])
        rays[:, 0] = np.round((sensor - 0.5) * 8)  # cv2 puts pixel k's centre at k, with 3 fractional bits
        rays[:, 1] = np.round((ends - 0.5) * 8)
        cv2.polylines(drawn, rays, False, 1, lineType=cv2.LINE_4, shift=3)
    return drawn.astype(bool)


class _Key:
    """An array as a cache key: hashed and compared by its bytes, dtype and shape."""

    def __init__(self, array: np.ndarray, dtype: type | None = None) -> None:
        self.array = np.asarray(array, dtype)
        self._id = (self.array.tobytes(), self.array.dtype.str, self.array.shape)

    def __hash__(self) -> int:
        return hash(self._id)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _Key) and self._id == other._id


Placed = tuple[tuple[int, int, int, int], np.ndarray, np.ndarray]


def _placed(
    shape: tuple[int, int],
    origin_m: tuple[float, float],
    resolution_m: float,
    pose: np.ndarray,
    bearings: np.ndarray,
    ranges: np.ndarray,
    sensor_x_m: float,
) -> Placed | None:
    """Where a scan taken at base `pose` by a sensor `sensor_x_m` ahead of the base lands on a canvas of `shape`
    cells whose cell (0, 0) starts at `origin_m`: its window (row0, row1, col0, col1) and the window's (free, hit)
    masks; None if it misses the canvas."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    sensor = np.array([x + c * sensor_x_m, y + s * sensor_x_m])
    valid = np.isfinite(ranges)
    reach, angle = ranges[valid], bearings[valid] + yaw
    ends = sensor + np.column_stack([reach * np.cos(angle), reach * np.sin(angle)])
    cells = (np.vstack([sensor, ends]) - origin_m) / resolution_m  # axes: (sensor + returns, [col, row])
    rows, cols = shape
    lo = np.floor(cells.min(axis=0)).astype(int) - 1
    hi = np.ceil(cells.max(axis=0)).astype(int) + 2
    lo, hi = np.maximum(lo, 0), np.minimum(hi, [cols, rows])
    if (hi <= lo).any() or reach.size == 0:
        return None
    free = ray_cells((hi[1] - lo[1], hi[0] - lo[0]), cells[0] - lo, cells[1:] - lo)
    hit = np.zeros_like(free)
    hit_cells = np.floor(cells[1:] - lo).astype(int)
    inside = (hit_cells >= 0).all(axis=1) & (hit_cells[:, 0] < free.shape[1]) & (hit_cells[:, 1] < free.shape[0])
    hit[hit_cells[inside, 1], hit_cells[inside, 0]] = True
    free &= ~hit
    return (int(lo[1]), int(hi[1]), int(lo[0]), int(hi[0])), free, hit


class LogOddsGrid:
    """A fixed canvas of log-odds cells; row 0 is the lowest y (ROS order)."""

    def __init__(self, resolution_m: float, half_size_m: float = MIN_HALF_SIZE_M, *, sensor_x_m: float) -> None:
        self.resolution_m = resolution_m
        self.sensor_x_m = sensor_x_m  # where the scanner sits ahead of the base (the platform's)
        cells = round(2 * half_size_m / resolution_m)
        self.origin_m = (-cells * resolution_m / 2, -cells * resolution_m / 2)
        self.logodds = np.zeros((cells, cells), dtype=np.float32)
        self.touched = np.zeros((cells, cells), dtype=bool)

    def add_scan(self, pose: np.ndarray, bearings: np.ndarray, ranges: np.ndarray) -> None:
        """One node's local grid at base `pose` (x, y, yaw), from the scanner's scan."""
        placed = _placed(self.logodds.shape, self.origin_m, self.resolution_m, pose, bearings, ranges, self.sensor_x_m)
        if placed is None:
            return
        (r0, r1, c0, c1), free, hit = placed
        view = self.logodds[r0:r1, c0:c1]
        view[free] += LOGODDS_MISS
        view[hit] += LOGODDS_HIT
        np.clip(view, LOGODDS_MIN, LOGODDS_MAX, out=view)
        self.touched[r0:r1, c0:c1] |= free | hit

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
    bearings: np.ndarray, ranges: np.ndarray, resolution_m: float, points_per_beam: float = 1.0
) -> tuple[float, int]:
    """(obstacles, empty cells) of one node's local grid from its scan, as RTAB-Map's 2D local grid counts them
    (util3d::occupancy2DFromLaserScan): obstacles are the scan's hit *points* (not deduplicated into cells) and
    empty the free cells between the sensor and the hits. These are the counts the thesis's η averages.
    `points_per_beam` scales a thinned scan to the points the full depthimage_to_laserscan scan would have
    (640 / 160 for the mimic). Drawn on a window around the scan only, in the sensor's frame; a scan's
    counts are its own, so replay's candidates, which share the recording's scans, count each once."""
    return _local_grid_counts(_Key(bearings), _Key(ranges), resolution_m, points_per_beam)


@functools.lru_cache(maxsize=1024)
def _local_grid_counts(
    bearings_key: _Key, ranges_key: _Key, resolution_m: float, points_per_beam: float
) -> tuple[float, int]:
    bearings, ranges = bearings_key.array, ranges_key.array
    valid = np.isfinite(ranges)
    hits = int(valid.sum())
    if hits == 0:
        return 0.0, 0
    reach, angle = ranges[valid], bearings[valid]
    cells = np.vstack([[0.0, 0.0], np.column_stack([reach * np.cos(angle), reach * np.sin(angle)])])
    cells /= resolution_m  # axes: (sensor + returns, [col, row]) in cells, the sensor at the origin
    lo = np.floor(cells.min(axis=0)).astype(int) - 1
    shape = (np.ceil(cells.max(axis=0)).astype(int) + 2 - lo)[::-1]
    free = ray_cells(tuple(shape), cells[0] - lo, cells[1:] - lo)
    hit_cells = np.floor(cells[1:] - lo).astype(int)
    free[hit_cells[:, 1], hit_cells[:, 0]] = False
    return hits * points_per_beam, int(free.sum())


def local_map_eta(counts: list[tuple[float, float]]) -> float:
    """The thesis's η (§6.2.2): the mean over local maps of occupied / (occupied + empty) cells."""
    ratios = [o / (o + e) for o, e in counts if o + e > 0]
    return float(np.mean(ratios)) if ratios else 0.0
