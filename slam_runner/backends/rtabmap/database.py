"""What `rtabmap-reprocess -g2 -db` leaves in its output database, read there rather than by another tool: the
2D map it assembled (saved in the `Admin` row instead of a PGM), the optimised graph `Rtabmap::close` saved
beside it, and each node's stamp.

`rtabmap-export --map --poses` answers the same from that database — its map is this one cell for cell, its
poses a fresh optimisation of the same graph (within 0.1 mm of the saved ones) — but as a second process that
loads every node again; setup 1 runs per candidate, so that process was a fifth of its cost.
"""

from __future__ import annotations

import sqlite3
import struct
import zlib
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from slam_runner.maps.occupancy import OccupancyMap
from slam_runner.process import RunFailed

CV_DEPTHS = {0: np.uint8, 1: np.int8, 4: np.int32, 5: np.float32}
"""OpenCV's depth codes (type & 7) for the matrices RTAB-Map saves here."""


@dataclass(frozen=True)
class SavedGraph:
    """The map and the optimised graph of one output database."""

    occupancy: OccupancyMap
    poses: dict[int, np.ndarray]  # node id -> (x, y, yaw), the graph RTAB-Map ended with
    stamps: dict[int, float]  # node id -> its sensor data's stamp (s)


def read_saved_graph(database: Path) -> SavedGraph:
    """The saved map, optimised poses and node stamps of `database`; a missing or unreadable part is a failed
    run naming it."""
    if not database.is_file():
        raise RunFailed(f"rtabmap-reprocess wrote no {database.name}")
    try:
        with closing(sqlite3.connect(f"file:{database}?mode=ro", uri=True)) as db:  # closed, not only committed
            admin = db.execute(
                "SELECT opt_map, opt_map_x_min, opt_map_y_min, opt_map_resolution, opt_ids, opt_poses FROM Admin"
            ).fetchone()
            stamps = {int(i): float(s) for i, s in db.execute("SELECT id, stamp FROM Node")}
    except sqlite3.Error as exc:
        raise RunFailed(f"{database.name} is not a readable RTAB-Map database: {exc}") from None
    if admin is None:
        raise RunFailed(f"{database.name} has no Admin row")
    blob, x_min, y_min, resolution, ids, poses = admin
    if not blob or not resolution:
        raise RunFailed(f"rtabmap-reprocess -g2 -db saved no 2D map in {database.name} (an empty map?)")
    if not ids or not poses:
        raise RunFailed(f"{database.name} holds no optimised poses")
    grid = _matrix(blob)
    occupancy = OccupancyMap(grid=grid.astype(np.int8), resolution_m=float(resolution), origin_m=(x_min, y_min, 0.0))
    return SavedGraph(occupancy, _poses(_matrix(ids).ravel(), _matrix(poses).reshape(-1, 12)), stamps)


def _matrix(blob: bytes) -> np.ndarray:
    """A matrix as RTAB-Map's `compressData2` stores it: zlib data, then rows, cols and OpenCV type (int32s)."""
    if len(blob) < 12:
        raise RunFailed("a saved matrix is shorter than its header")
    rows, cols, cv_type = struct.unpack("<3i", blob[-12:])
    depth, channels = cv_type & 7, (cv_type >> 3) + 1
    if depth not in CV_DEPTHS:
        raise RunFailed(f"a saved matrix has OpenCV type {cv_type}, not one RTAB-Map saves here")
    try:
        values = np.frombuffer(zlib.decompress(blob[:-12]), dtype=CV_DEPTHS[depth])
    except zlib.error as exc:
        raise RunFailed(f"a saved matrix does not decompress: {exc}") from None
    if values.size != rows * cols * channels:
        raise RunFailed(f"a saved matrix holds {values.size} values, its header says {rows}x{cols}x{channels}")
    return values.reshape(rows, cols * channels)


def _poses(ids: np.ndarray, transforms: np.ndarray) -> dict[int, np.ndarray]:
    """Each 3x4 row-major transform as (x, y, yaw)."""
    if len(ids) != len(transforms):
        raise RunFailed(f"{len(ids)} optimised ids but {len(transforms)} poses")
    return {
        int(node): np.array([t[3], t[7], np.arctan2(t[4], t[0])], dtype=float)
        for node, t in zip(ids, transforms.astype(float), strict=True)
    }
