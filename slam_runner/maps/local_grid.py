"""A node's local occupancy grid from its 2D scan, made as RTAB-Map 0.23.8 makes it, and its place in the global
grid, updated as RTAB-Map's OccupancyGrid updates it.

The local grid (LocalGridMaker::createLocalMap → util3d::occupancy2DFromLaserScan → util3d::create2DMap): the
scan's points in the base frame, a grid around them and the sensor with a 10-cell margin, the points' cells
marked obstacles first, then a ray from the sensor's cell to each point's cell (util3d::rayTrace,
stopOnObstacle) clearing cells until it enters an obstacle cell — so a ray past a nearer return (a table leg,
a corner) clears nothing behind it. The local grid keeps the obstacle *points* and the empty cells as their
cells' lower corners (what RTAB-Map stores).

The global update (global_map/OccupancyGrid.cpp, update): each node's empty corners and points, moved by its
pose, fall into the global cells; a cell gets logodds(ProbMiss) once per node for its empty corners and
logodds(ProbHit) once per node for its points (a cell both gets both), clamped. Nodes are added oldest first,
so RTAB-Map's rule that an older node never rewrites a newer node's cell never applies and is left out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

MARGIN_CELLS = 10  # create2DMap: "added margin to make sure that all points are inside the map"
OBSTACLE, FREE, UNKNOWN = 100, 0, -1


@dataclass(frozen=True)
class LocalGrid:
    """One node's local grid in its base frame: RTAB-Map's obstacle points and empty-cell corners."""

    hits: np.ndarray  # (N, 2) the scan's points
    empty: np.ndarray  # (M, 2) lower corners of the empty cells


def local_grid(points: np.ndarray, viewpoint: tuple[float, float], cell_m: float) -> LocalGrid:
    """The local grid of scan `points` (N, 2, base frame) seen from the sensor at `viewpoint` (base frame)."""
    hits = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
    if len(hits) == 0:
        return LocalGrid(hits, np.zeros((0, 2)))
    empty = _empty_corners(hits, float(viewpoint[0]), float(viewpoint[1]), float(cell_m))
    return LocalGrid(hits, empty)


@numba.njit(cache=True)
def _empty_corners(points: np.ndarray, vx: float, vy: float, cell: float) -> np.ndarray:
    x_min, y_min = min(0.0, vx), min(0.0, vy)  # the node's own pose and its viewpoint are in the box too
    x_max, y_max = max(0.0, vx), max(0.0, vy)
    for i in range(points.shape[0]):
        x_min, x_max = min(x_min, points[i, 0]), max(x_max, points[i, 0])
        y_min, y_max = min(y_min, points[i, 1]), max(y_max, points[i, 1])
    margin = cell * MARGIN_CELLS
    x_min, y_min, x_max, y_max = x_min - margin, y_min - margin, x_max + margin, y_max + margin
    cols, rows = int((x_max - x_min) / cell), int((y_max - y_min) / cell)
    grid = np.full((rows, cols), UNKNOWN, dtype=np.int8)
    sx, sy = int((vx - x_min) / cell), int((vy - y_min) / cell)
    ends = np.empty((points.shape[0], 2), dtype=np.int64)
    for i in range(points.shape[0]):
        ends[i, 0], ends[i, 1] = int((points[i, 0] - x_min) / cell), int((points[i, 1] - y_min) / cell)
        if ends[i, 0] != sx or ends[i, 1] != sy:
            grid[ends[i, 1], ends[i, 0]] = OBSTACLE  # obstacles first
    for i in range(points.shape[0]):
        if ends[i, 0] != sx or ends[i, 1] != sy:
            _ray_trace(sx, sy, ends[i, 0], ends[i, 1], grid)
    count = 0
    for r in range(rows):
        for c in range(cols):
            count += grid[r, c] == FREE
    corners = np.empty((count, 2))
    k = 0
    for r in range(rows):  # row-major, as RTAB-Map lists them
        for c in range(cols):
            if grid[r, c] == FREE:
                corners[k, 0], corners[k, 1] = c * cell + x_min, r * cell + y_min
                k += 1
    return corners


@numba.njit(cache=True, inline="always")
def _trunc(value: float) -> int:
    return int(value)  # C++'s float → int conversion: toward zero


@numba.njit(cache=True)
def _ray_trace(ax: int, ay: int, bx: int, by: int, grid: np.ndarray) -> None:
    """util3d::rayTrace(start, end, grid, stopOnObstacle=true), line for line: the cells between the start's
    column and the end's (the end's own column excluded) along the major axis, each column's rows between the
    line's heights at its two sides, cleared until an obstacle cell is met."""
    slope = (by - ay) / (bx - ax) if bx != ax else (math.inf if by > ay else -math.inf)
    rows, cols = grid.shape
    bx, by = min(max(bx, 0), cols - 1), min(max(by, 0), rows - 1)
    swapped = slope < -1.0 or slope > 1.0
    if swapped:
        slope = 1.0 / slope
        ax, ay, bx, by = ay, ax, by, bx
    b = ay - slope * ax
    step = 1 if ax < bx else -1
    x = ax
    while (x < bx) if ax < bx else (x > bx):
        upper = _trunc(x * slope + b)
        lower = upper if x == ax else _trunc((x + step) * slope + b)
        if lower > upper:
            lower, upper = upper, lower
        for y in range(lower, upper + 1):
            r, c = (x, y) if swapped else (y, x)
            if grid[r, c] == OBSTACLE:
                return
            grid[r, c] = FREE
        x += step


@numba.njit(cache=True)
def add_local_grid(
    logodds: np.ndarray,
    touched: np.ndarray,
    writers: np.ndarray,
    node: int,
    grid_empty: np.ndarray,
    grid_hits: np.ndarray,
    pose: np.ndarray,
    origin: np.ndarray,
    cell: float,
    odds: np.ndarray,
) -> None:
    """One node's local grid (its empty corners and points, base frame) at base `pose` (x, y, yaw) into the
    global log-odds whose cell (0, 0) starts at `origin`: a miss once per cell for its empty corners, then a hit
    once per cell for its points; off-canvas cells skipped. `writers` (2, rows, cols) holds the last node that
    cleared and that hit each cell (what RTAB-Map's mapInfo node id and cell value decide together); `odds` is
    (miss, hit, clamp low, clamp high)."""
    x, y, c, s = pose[0], pose[1], math.cos(pose[2]), math.sin(pose[2])
    rows, cols = logodds.shape
    for kind in range(2):
        points, change = (grid_empty, odds[0]) if kind == 0 else (grid_hits, odds[1])
        for i in range(points.shape[0]):
            px, py = x + c * points[i, 0] - s * points[i, 1], y + s * points[i, 0] + c * points[i, 1]
            col, row = math.floor((px - origin[0]) / cell), math.floor((py - origin[1]) / cell)
            if 0 <= row < rows and 0 <= col < cols and writers[kind, row, col] != node:
                writers[kind, row, col] = node
                touched[row, col] = True
                logodds[row, col] = min(max(logodds[row, col] + change, odds[2]), odds[3])
