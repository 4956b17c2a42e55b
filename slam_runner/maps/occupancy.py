"""The occupancy grid as ROS holds it (nav_msgs/OccupancyGrid values) and its map_saver rendering."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

UNKNOWN = -1
FREE = 0
OCCUPIED = 100

# map_saver's classification of grid values (ROS map_server, noetic): free if ≤ 25, occupied if ≥ 65
FREE_MAX = 25
OCCUPIED_MIN = 65

# map_saver's grey levels
PGM_OCCUPIED = 0
PGM_FREE = 254
PGM_UNKNOWN = 205

PLANNING_CELL_M = 0.10  # explore_lite's costmap: RTAB-Map's 5 cm /map pooled 2×2 (planning_window)


@dataclass(frozen=True)
class OccupancyMap:
    """A 2D grid, row 0 at the lowest y (ROS order), values −1 unknown or 0..100 occupancy.

    origin_m is the (x, y, yaw) of cell (0, 0)'s lower-left corner, as in a map_server YAML.
    """

    grid: np.ndarray  # (rows = y, cols = x), int8
    resolution_m: float
    origin_m: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if self.grid.ndim != 2 or self.grid.size == 0:
            raise ValueError(f"an occupancy grid must be a non-empty 2D array, got shape {self.grid.shape}")
        if not self.resolution_m > 0:
            raise ValueError(f"resolution must be positive, got {self.resolution_m}")

    @property
    def occupied(self) -> np.ndarray:
        return self.grid >= OCCUPIED_MIN

    @property
    def free(self) -> np.ndarray:
        return (self.grid >= 0) & (self.grid <= FREE_MAX)

    @property
    def known(self) -> np.ndarray:
        return self.occupied | self.free

    def to_image(self) -> np.ndarray:
        """The map_saver PGM image (uint8, row 0 at the top): 0 occupied, 254 free, 205 unknown."""
        image = np.full(self.grid.shape, PGM_UNKNOWN, dtype=np.uint8)
        image[self.free] = PGM_FREE
        image[self.occupied] = PGM_OCCUPIED
        return np.flipud(image)


def on_canvas(source: OccupancyMap, like: OccupancyMap) -> OccupancyMap:
    """`source` placed on `like`'s canvas (same resolution, origins a whole number of cells apart, as two grids
    of one RTAB-Map run are); cells outside `source` are unknown. Needed to compare two maps cell by cell."""
    if abs(source.resolution_m - like.resolution_m) > 1e-9:
        raise ValueError(f"resolutions differ: {source.resolution_m} vs {like.resolution_m}")
    res = like.resolution_m
    col0 = round((source.origin_m[0] - like.origin_m[0]) / res)
    row0 = round((source.origin_m[1] - like.origin_m[1]) / res)
    out = np.full(like.grid.shape, UNKNOWN, dtype=np.int8)
    rows, cols = source.grid.shape
    r_lo, c_lo = max(row0, 0), max(col0, 0)
    r_hi, c_hi = min(row0 + rows, out.shape[0]), min(col0 + cols, out.shape[1])
    if r_hi > r_lo and c_hi > c_lo:
        out[r_lo:r_hi, c_lo:c_hi] = source.grid[r_lo - row0 : r_hi - row0, c_lo - col0 : c_hi - col0]
    return OccupancyMap(out, res, like.origin_m)


def planning_window(occupancy: OccupancyMap, resolution_m: float, margin_cells: int = 3) -> OccupancyMap:
    """`occupancy` pooled to `resolution_m` (a whole number of its cells: occupied wins, then free) and cropped to
    its known cells plus a margin: the map the explorer plans on. RTAB-Map's 5 cm /map reached explore_lite's
    10 cm costmap this way, and the mimic's live map takes the same way, so both explorers meet the same walls
    and frontiers. The explorer asks for it at every plan, so only the known part of the canvas is pooled (the
    rest would pool to unknown and be cropped), and the origin is computed from the whole canvas's, as if it
    had all been pooled."""
    pool = round(resolution_m / occupancy.resolution_m)
    rows, cols = occupancy.grid.shape[0] // pool, occupancy.grid.shape[1] // pool
    cells = occupancy.grid[: rows * pool, : cols * pool]
    resolution = occupancy.resolution_m * pool
    x0, y0, _ = occupancy.origin_m
    known = occupancy.known[: rows * pool, : cols * pool]
    known_rows = np.flatnonzero(known.any(axis=1)) // pool  # pooled rows holding a known cell
    if known_rows.size == 0:
        return OccupancyMap(np.full((rows, cols), UNKNOWN, dtype=np.int8), resolution, (x0, y0, 0.0))
    known_cols = np.flatnonzero(known.any(axis=0)) // pool
    r0, r1 = max(known_rows[0] - margin_cells, 0), min(known_rows[-1] + margin_cells + 1, rows)
    c0, c1 = max(known_cols[0] - margin_cells, 0), min(known_cols[-1] + margin_cells + 1, cols)
    window = cells[r0 * pool : r1 * pool, c0 * pool : c1 * pool]
    free = np.zeros((r1 - r0, c1 - c0), dtype=bool)
    occupied = np.zeros_like(free)
    for dr in range(pool):  # each block's cells, one offset at a time: several times faster than a 4D any()
        for dc in range(pool):
            part = window[dr::pool, dc::pool]
            free |= (part >= 0) & (part <= FREE_MAX)
            occupied |= part >= OCCUPIED_MIN
    pooled = np.full(free.shape, UNKNOWN, dtype=np.int8)
    pooled[free] = FREE
    pooled[occupied] = OCCUPIED
    return OccupancyMap(pooled, resolution, (x0 + c0 * resolution, y0 + r0 * resolution, 0.0))
