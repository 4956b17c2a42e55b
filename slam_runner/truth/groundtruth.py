"""Ground truth no real run has: how far the SLAM estimate and its map are from the truth.

- ATE: RMSE of node positions against their true positions (same origin: the start pose), and after the best
  SE(2) alignment; the final node's position error.
- A perfect-pose reference map: the same scans at the true poses. Against it, occupied precision (map
  occupied cells within one cell of a reference occupied cell), occupied recall (the converse) and free-space
  IoU isolate SLAM error from coverage.
- Ghost walls: occupied cells more than 10 cm from any real obstacle at the scan plane.
- Coverage: the fraction of the room's truly free floor (at the scan plane) that the map shows free.
- For a world derived from a real map (`source_map`): agreement with that map, the map a real robot made of
  the building: occupied precision and recall within 10 cm, and free-space IoU, on the source map's cells;
  once as saved (the map frame is the first node: its pose error turns the whole map about the start) and once
  aligned by the transform that best fits the run's path onto the true path (ATE's alignment, so the map's
  shape is judged, not where its first node's error put it; the map itself is never fitted).
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np
from pydantic import BaseModel, ConfigDict
from scipy import ndimage

from slam_runner.maps.occupancy import UNKNOWN, OccupancyMap
from slam_runner.se2 import between, compose
from slam_runner.world.model import World

SCAN_PLANE_M = 0.30
GHOST_DISTANCE_M = 0.10
SOURCE_TOLERANCE_M = 0.10


class MapAgreement(BaseModel):
    """How well a run's map, placed on the source map's cells, matches that map."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    occupied_precision: float
    """Run-map occupied cells within `tolerance_m` of a source occupied cell."""
    occupied_recall: float
    """Source occupied cells within `tolerance_m` of a run-map occupied cell."""
    free_iou: float


class SourceAgreement(MapAgreement):
    """How well the run rebuilt the real map its world was derived from (on the source map's cells): the map as
    saved (start-anchored) in the inherited fields, and `aligned` after ATE's path alignment."""

    tolerance_m: float = SOURCE_TOLERANCE_M
    aligned: MapAgreement | None = None
    """The same figures with the run's map moved by `alignment`."""
    alignment: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """(x m, y m, yaw rad): the least-squares SE(2) transform of the run's path onto the true path (map frame)."""


class GroundTruth(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    ate_m: float
    ate_aligned_m: float
    final_error_m: float
    occupied_precision: float
    occupied_recall: float
    free_iou: float
    ghost_wall_cells: int
    coverage: float
    closures_accepted: int
    closures_rejected: int
    closures_wrong: int
    """Accepted closures whose relative pose is off the truth by > 0.2 m or > 5°."""
    exploration_time_s: float
    source_map: SourceAgreement | None = None
    """Set for a world derived from a real map whose file is at hand."""


def path_alignment(estimated: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """(x, y, yaw): the least-squares rotation + translation taking the estimated positions onto the true ones."""
    if len(estimated) == 0:
        return np.zeros(3)
    mean_est, mean_true = estimated[:, :2].mean(axis=0), truth[:, :2].mean(axis=0)
    a, b = estimated[:, :2] - mean_est, truth[:, :2] - mean_true
    yaw = float(np.arctan2((a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]).sum(), (a * b).sum()))
    c, s = np.cos(yaw), np.sin(yaw)
    shift = mean_true - np.array([c * mean_est[0] - s * mean_est[1], s * mean_est[0] + c * mean_est[1]])
    return np.array([shift[0], shift[1], yaw])


def absolute_trajectory_error(estimated: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """(RMSE as is, RMSE after the least-squares rotation + translation of the estimate onto the truth)."""
    if len(estimated) == 0:
        return 0.0, 0.0
    raw = float(np.sqrt(((estimated[:, :2] - truth[:, :2]) ** 2).sum(axis=1).mean()))
    aligned = compose(path_alignment(estimated, truth), np.column_stack([estimated[:, :2], np.zeros(len(estimated))]))
    return raw, float(np.sqrt(((aligned[:, :2] - truth[:, :2]) ** 2).sum(axis=1).mean()))


def _world_raster(world: World, like: OccupancyMap) -> tuple[np.ndarray, np.ndarray]:
    """(obstacles at the scan plane, interior) rasterised on `like`'s canvas, in the map frame (start = 0);
    the same for every run of the world on the same canvas, so drawn once (read-only)."""
    return _raster_on(world, like.grid.shape, tuple(like.origin_m), like.resolution_m)


@lru_cache(maxsize=32)
def _raster_on(
    world: World, shape: tuple[int, int], origin_m: tuple[float, float, float], resolution_m: float
) -> tuple[np.ndarray, np.ndarray]:
    obstacles, interior = _draw_world(world, OccupancyMap(np.empty(shape, np.int8), resolution_m, origin_m))
    obstacles.flags.writeable = interior.flags.writeable = False
    return obstacles, interior


def _draw_world(world: World, like: OccupancyMap) -> tuple[np.ndarray, np.ndarray]:
    start = np.array(world.start_pose)
    ox, oy, _ = like.origin_m

    def cells(polygon: list[tuple[float, float]]) -> np.ndarray:
        corners = np.column_stack([np.asarray(polygon, float), np.zeros(len(polygon))])  # (corner, x/y/yaw)
        points = between(start, corners)[:, :2]
        return np.round((points - (ox, oy)) / like.resolution_m * 8).astype(np.int32)

    obstacles = np.zeros(like.grid.shape, dtype=np.uint8)
    for part in world.parts:
        if part.z_min <= SCAN_PLANE_M <= part.z_max:
            cv2.fillPoly(obstacles, [cells(part.polygon)], 1, shift=3)
    if world.spec.interior_m is None:
        return obstacles.astype(bool), _reachable_floor(obstacles.astype(bool), like)
    width, depth = world.spec.interior_m
    interior = np.zeros_like(obstacles)
    cv2.fillPoly(interior, [cells([(0, 0), (width, 0), (width, depth), (0, depth)])], 1, shift=3)
    return obstacles.astype(bool), interior.astype(bool)


def _reachable_floor(obstacles: np.ndarray, like: OccupancyMap) -> np.ndarray:
    """A free-form world's interior: the floor connected to the start (the map frame's origin)."""
    ox, oy, _ = like.origin_m
    row, col = int(-oy / like.resolution_m), int(-ox / like.resolution_m)
    labels, _ = ndimage.label(~obstacles)
    if not (0 <= row < labels.shape[0] and 0 <= col < labels.shape[1]) or labels[row, col] == 0:
        return np.zeros_like(obstacles)
    return labels == labels[row, col]


def _within(mask: np.ndarray, target: np.ndarray, cells: float) -> np.ndarray:
    """Cells of `mask` within `cells` (Euclidean, centre to centre) of a `target` cell: a dilation by the disk of
    that radius, which is exactly the distance transform's `<= cells` and a tenth of its cost."""
    if not target.any():
        return np.zeros_like(mask)
    return mask & cv2.dilate(target.view(np.uint8), _disk(cells)).view(bool)


@lru_cache(maxsize=16)
def _disk(radius_cells: float) -> np.ndarray:
    """The cell offsets within `radius_cells` of the centre, as a dilation kernel."""
    reach = int(np.floor(radius_cells))
    dy, dx = np.mgrid[-reach : reach + 1, -reach : reach + 1]
    return (dx**2 + dy**2 <= radius_cells**2).astype(np.uint8)


def map_errors(estimated: OccupancyMap, reference: OccupancyMap, world: World) -> dict[str, float | int]:
    occ, ref_occ = estimated.occupied, reference.occupied
    precision = _within(occ, ref_occ, 1.0).sum() / max(int(occ.sum()), 1)
    recall = _within(ref_occ, occ, 1.0).sum() / max(int(ref_occ.sum()), 1)
    free, ref_free = estimated.free, reference.free
    iou = (free & ref_free).sum() / max(int((free | ref_free).sum()), 1)
    obstacles, interior = _world_raster(world, estimated)
    ghost_cells = GHOST_DISTANCE_M / estimated.resolution_m
    ghosts = int((occ & ~_within(occ, obstacles, ghost_cells)).sum())
    floor = interior & ~obstacles
    coverage = (free & floor).sum() / max(int(floor.sum()), 1)
    return {
        "occupied_precision": float(precision),
        "occupied_recall": float(recall),
        "free_iou": float(iou),
        "ghost_wall_cells": ghosts,
        "coverage": float(coverage),
    }


def final_error(estimated: np.ndarray, truth: np.ndarray) -> float:
    if len(estimated) == 0:
        return 0.0
    return float(np.hypot(*(estimated[-1, :2] - truth[-1, :2])))


def on_source_cells(
    estimated: OccupancyMap, source: OccupancyMap, start: np.ndarray, alignment: np.ndarray | None = None
) -> np.ndarray:
    """The run's map (map frame: the start is the origin) resampled onto the source map's cells (world frame),
    nearest cell; unknown where it has none. `alignment` (x, y, yaw) moves the run's map first (see
    `path_alignment`)."""
    rows, cols = source.grid.shape
    col, row = np.meshgrid(np.arange(cols), np.arange(rows))
    ox, oy, yaw = source.origin_m
    local = np.column_stack([(col.ravel() + 0.5) * source.resolution_m, (row.ravel() + 0.5) * source.resolution_m])
    world = compose(np.array([ox, oy, yaw]), np.column_stack([local, np.zeros(len(local))]))
    in_map = between(start, world)
    if alignment is not None:
        in_map = between(np.asarray(alignment, float), in_map)
    ex, ey, _ = estimated.origin_m
    ec = np.floor((in_map[:, 0] - ex) / estimated.resolution_m).astype(np.int64)
    er = np.floor((in_map[:, 1] - ey) / estimated.resolution_m).astype(np.int64)
    inside = (er >= 0) & (er < estimated.grid.shape[0]) & (ec >= 0) & (ec < estimated.grid.shape[1])
    values = np.full(len(local), UNKNOWN, dtype=np.int8)
    values[inside] = estimated.grid[er[inside], ec[inside]]
    return values.reshape(rows, cols)


def _map_agreement(
    estimated: OccupancyMap, source: OccupancyMap, start: np.ndarray, alignment: np.ndarray | None = None
) -> MapAgreement:
    """Occupied precision/recall (within SOURCE_TOLERANCE_M) and free IoU of the run's map against the source."""
    grid = on_source_cells(estimated, source, start, alignment)
    resampled = OccupancyMap(grid, source.resolution_m, source.origin_m)
    cells = SOURCE_TOLERANCE_M / source.resolution_m
    occ, src_occ = resampled.occupied, source.occupied
    free, src_free = resampled.free, source.free
    return MapAgreement(
        occupied_precision=float(_within(occ, src_occ, cells).sum() / max(int(occ.sum()), 1)),
        occupied_recall=float(_within(src_occ, occ, cells).sum() / max(int(src_occ.sum()), 1)),
        free_iou=float((free & src_free).sum() / max(int((free | src_free).sum()), 1)),
    )


def agreement(
    estimated: OccupancyMap, source: OccupancyMap, start: np.ndarray, alignment: np.ndarray | None = None
) -> SourceAgreement:
    """The run's map against the source, as saved and (when the path alignment is given) aligned."""
    anchored = _map_agreement(estimated, source, start)
    if alignment is None:
        return SourceAgreement(**anchored.model_dump())
    aligned = _map_agreement(estimated, source, start, alignment)
    return SourceAgreement(**anchored.model_dump(), aligned=aligned, alignment=tuple(float(v) for v in alignment))


def source_agreement(
    estimated: OccupancyMap, world: World, estimated_path: np.ndarray, true_path: np.ndarray
) -> SourceAgreement | None:
    """The agreement with the world's source map, or None for a hand-written world or a missing map file."""
    if world.source_map is None:
        return None
    alignment = path_alignment(estimated_path, true_path)
    return agreement(estimated, world.source_map, np.array(world.start_pose), alignment)
