"""A simulated world from a real occupancy map: the user's own building as a tuning environment.

The rule, applied to a map_server map (any mode; read as map_server reads it):
1. *Solid* is every occupied cell, and every unknown cell next to a free one: where the robot that made the
   map saw free space end without a wall (a door left open, glass, beyond its range) the derived world closes
   it, because a simulated robot must not drive off the edge of what anybody has seen.
2. Solid blobs (8-connected) smaller than `speckle_m2` are dropped: sensor speckle, a passing leg.
3. Blobs whose minimum-area rectangle is at most `furniture_max_m` on its long side become boxes
   `furniture_height_m` tall (chair and table legs, bins, pillars): furniture-like prisms.
4. Every other blob becomes walls: each boundary (outer and inner) of the blob is traced through its cells'
   centres, simplified with Douglas–Peucker within `tolerance_m`, and walled one cell thick, so the wall
   covers the source's occupied cells to within the tolerance.
5. Textures: walls built on occupied cells get `wall`, walls only on closed-off unknown get `unseen` (plain:
   nothing was seen there), furniture gets `furniture`; their feature densities are options and plain YAML.
6. The start pose is the most open point (farthest from any solid) of the largest free region, on a cell
   corner and facing along an axis (the most open of the four), so the run's map cells coincide with the source's.
Coordinates are the source map's own (its origin and resolution kept), so a run's map lines up with it.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import yaml
from pydantic import ValidationError
from scipy import ndimage

from slam_runner.maps.files import MapFileError, read_map_yaml
from slam_runner.maps.occupancy import OccupancyMap
from slam_runner.world.spec import WorldSpec

EIGHT = ndimage.generate_binary_structure(2, 2)
FOUR = ndimage.generate_binary_structure(2, 1)
FACE_INSET = 0.8
"""Walls and boxes are this fraction of a cell thicker than the cells' centres: their faces lie just inside
the source's occupied cells, not on a cell edge where a scan's hit could fall into the free cell beside it."""
EXPLORATION_S_PER_M2 = 8.0
"""Time cap per m² of free floor: exploring tb3_office_raw (143 m²) took 3.2–7.8 simulated s/m² over six
seeds (Kobuki odometry, default parameters)."""


@dataclass(frozen=True)
class FromMapOptions:
    tolerance_m: float = 0.05
    speckle_m2: float = 0.006
    furniture_max_m: float = 0.6
    furniture_height_m: float = 0.75
    wall_height_m: float = 2.5
    wall_features_per_m2: float = 20.0
    unseen_features_per_m2: float = 6.0
    furniture_features_per_m2: float = 45.0
    close_unknown: bool = True

    def __post_init__(self) -> None:
        """Out-of-range options are refused here, naming the option, before any map is read."""
        limits = {
            "tolerance_m": (0.0, 1.0),
            "speckle_m2": (0.0, 10.0),
            "furniture_max_m": (0.0, 5.0),
            "furniture_height_m": (0.0, 10.0),
            "wall_height_m": (0.0, 20.0),
            "wall_features_per_m2": (0.0, 2000.0),
            "unseen_features_per_m2": (0.0, 2000.0),
            "furniture_features_per_m2": (0.0, 2000.0),
        }
        positive = {"tolerance_m", "furniture_height_m", "wall_height_m"}
        for name, (low, high) in limits.items():
            value = getattr(self, name)
            if name in positive and not value > low:
                raise ValueError(f"{name} must be positive, got {value}")
            if not low <= value <= high:
                raise ValueError(f"{name} must be within {low:g}–{high:g}, got {value}")


@dataclass(frozen=True)
class _Raster:
    """The source map as masks, image-row order flipped to ROS order (row 0 = lowest y)."""

    occupied: np.ndarray  # (rows = y, cols = x) bool
    free: np.ndarray
    solid: np.ndarray
    resolution_m: float
    origin_m: tuple[float, float, float]

    def to_world(self, cols: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """(K, 2) metres of cell centres (col, row) in the map's frame, its origin's yaw applied."""
        ox, oy, yaw = self.origin_m
        x, y = (cols + 0.5) * self.resolution_m, (rows + 0.5) * self.resolution_m
        c, s = math.cos(yaw), math.sin(yaw)
        return np.column_stack([ox + c * x - s * y, oy + s * x + c * y])


def _raster(source: OccupancyMap, close_unknown: bool) -> _Raster:
    occupied, free = source.occupied, source.free
    if not free.any():
        raise ValueError("the map has no free cells: nothing a robot could drive on")
    if not occupied.any() and not close_unknown:
        raise ValueError("the map has no occupied cells: nothing to make walls of")
    solid = occupied.copy()
    if close_unknown:
        solid |= ~source.known & ndimage.binary_dilation(free, FOUR)
    return _Raster(occupied, free, solid, source.resolution_m, source.origin_m)


def _wall_lines(
    blob: np.ndarray, offset: tuple[int, int], raster: _Raster, tolerance_cells: float, on_occupied: bool, opts
) -> list[dict]:
    """Each boundary of one blob (a window of the raster starting at cell `offset`, (row, col)) as a closed wall
    line one cell thick."""
    contours, _ = cv2.findContours(blob.astype(np.uint8), cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    lines = []
    for contour in contours:
        simplified = cv2.approxPolyDP(contour, tolerance_cells, closed=True).reshape(-1, 2)
        points = raster.to_world(simplified[:, 0] + float(offset[1]), simplified[:, 1] + float(offset[0]))
        points = [(round(float(x), 3), round(float(y), 3)) for x, y in points]
        points = [p for i, p in enumerate(points) if i == 0 or p != points[i - 1]]
        if len(set(points)) < 2:  # a single-cell boundary: a short stub across the cell
            x, y = points[0]
            half = raster.resolution_m / 2
            points = [(round(x - half, 3), y), (round(x + half, 3), y)]
        lines.append(
            {
                "points": [list(p) for p in points],
                "closed": len(points) > 2,
                "thickness_m": round(max(FACE_INSET * raster.resolution_m, 0.01), 4),
                "height_m": opts.wall_height_m,
                "texture": "wall" if on_occupied else "unseen",
            }
        )
    return lines


def _furniture(rows: np.ndarray, cols: np.ndarray, raster: _Raster, opts: FromMapOptions, index: int) -> dict:
    """A box over the blob's cells (rows, cols of the raster): its minimum-area rectangle, a cell wider."""
    centres = raster.to_world(cols.astype(float), rows.astype(float)).astype(np.float32)
    (cx, cy), (w, d), angle = cv2.minAreaRect(centres)
    side = raster.resolution_m
    return {
        "kind": "box",
        "name": f"blob {index}",
        "at": [round(float(cx), 3), round(float(cy), 3)],
        "yaw_deg": round(float(angle), 1),
        "size_m": [round(float(w) + FACE_INSET * side, 3), round(float(d) + FACE_INSET * side, 3)],
        "height_m": opts.furniture_height_m,
        "texture": "furniture",
    }


def _structure(raster: _Raster, opts: FromMapOptions) -> tuple[list[dict], list[dict], dict[str, int]]:
    """(wall lines, furniture objects, counts) of the solid cells."""
    labels, count = ndimage.label(raster.solid, EIGHT)
    cell_m2 = raster.resolution_m**2
    tolerance_cells = opts.tolerance_m / raster.resolution_m
    lines: list[dict] = []
    furniture: list[dict] = []
    dropped = 0
    for index, window in enumerate(ndimage.find_objects(labels), start=1):
        blob = labels[window] == index
        if blob.sum() * cell_m2 < opts.speckle_m2:
            dropped += 1
            continue
        padded = np.pad(blob, 1)
        r0, c0 = window[0].start - 1, window[1].start - 1
        on_occupied = bool(raster.occupied[window][blob].any())
        rows, cols = np.nonzero(blob)
        extent = cv2.minAreaRect(np.column_stack([cols, rows]).astype(np.float32))[1]
        if on_occupied and (max(extent) + 1) * raster.resolution_m <= opts.furniture_max_m:
            rows, cols = rows + window[0].start, cols + window[1].start
            furniture.append(_furniture(rows, cols, raster, opts, len(furniture) + 1))
            continue
        lines += _wall_lines(padded, (r0, c0), raster, tolerance_cells, on_occupied, opts)
    return lines, furniture, {"blobs": count, "speckle_dropped": dropped}


def _start(raster: _Raster) -> tuple[float, float, float]:
    """The most open point of the largest free region (4-connected, away from solid; not touching the map's
    edge when another does not: with `mode: scale` unknown reads as nearly free, and outdoors is large), on a
    cell corner, facing the axis direction with the longest free run: the camera sees only 57–60°, and
    explore_lite's first frontier is the edge of that first view."""
    open_floor = raster.free & ~raster.solid
    labels, count = ndimage.label(open_floor, FOUR)
    if count == 0:
        raise ValueError("the map has no free region to start in")
    sizes = ndimage.sum_labels(np.ones_like(labels), labels, np.arange(1, count + 1))
    edge = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    inside = np.where(np.isin(np.arange(1, count + 1), edge), 0, sizes)  # a region at the map's edge is outdoors
    largest = labels == (int(np.argmax(inside if inside.any() else sizes)) + 1)
    clearance = ndimage.distance_transform_edt(largest)
    row, col = np.unravel_index(int(np.argmax(clearance)), clearance.shape)
    # the cell's lower-left corner: the run's map (its cells edged at the start) then shares the source's cells
    x, y = raster.to_world(np.array([col - 0.5]), np.array([row - 0.5]))[0]
    runs = {
        0.0: np.argmin(largest[row, col:]) if not largest[row, col:].all() else largest.shape[1] - col,
        90.0: np.argmin(largest[row:, col]) if not largest[row:, col].all() else largest.shape[0] - row,
        180.0: np.argmin(largest[row, col::-1]) if not largest[row, col::-1].all() else col + 1,
        270.0: np.argmin(largest[row::-1, col]) if not largest[row::-1, col].all() else row + 1,
    }
    yaw_deg = max(runs, key=lambda yaw: (runs[yaw], -yaw))
    yaw_deg = (yaw_deg + math.degrees(raster.origin_m[2])) % 360  # the map's own rotation, if any
    return (round(float(x), 4), round(float(y), 4), float(yaw_deg))


def _free_area_m2(raster: _Raster) -> float:
    return float(raster.free.sum()) * raster.resolution_m**2


def world_from_map(
    source: OccupancyMap, name: str, opts: FromMapOptions = FromMapOptions(), source_map: str | None = None
) -> tuple[dict[str, Any], dict[str, Any]]:
    """(the world as plain data, a summary) from an occupancy map. Raises ValueError on a map with nothing
    to build from."""
    raster = _raster(source, opts.close_unknown)
    lines, furniture, counts = _structure(raster, opts)
    if not lines:
        raise ValueError("the map's occupied cells form no walls (only speckle or furniture-sized blobs)")
    time_cap = min(3600.0, max(300.0, round(EXPLORATION_S_PER_M2 * _free_area_m2(raster), -1)))
    world = {
        "name": name,
        "description": f"Derived by mogaslam world from-map (tolerance {opts.tolerance_m:g} m)",
        "source_map": source_map,
        "time_cap_s": time_cap,
        "start": list(_start(raster)),
        "textures": {
            "wall": {"features_per_m2": opts.wall_features_per_m2},
            "unseen": {"features_per_m2": opts.unseen_features_per_m2},
            "furniture": {"features_per_m2": opts.furniture_features_per_m2},
        },
        "wall_lines": lines,
        "objects": furniture,
    }
    try:
        WorldSpec.model_validate(world)  # what we write must load
    except ValidationError as exc:
        problems = "; ".join(f"{'.'.join(map(str, e['loc'])) or 'world'}: {e['msg']}" for e in exc.errors())
        raise ValueError(f"the derived world would not load ({problems})") from None
    summary = {
        **counts,
        "wall_lines": len(lines),
        "wall_segments": sum(len(line["points"]) for line in lines),
        "furniture": len(furniture),
        "free_area_m2": round(_free_area_m2(raster), 1),
        "time_cap_s": time_cap,
    }
    return world, summary


def _flow(value: Any) -> str:
    """A value in YAML flow style on one line."""
    text = yaml.safe_dump(value, default_flow_style=True, sort_keys=False, width=10**9)
    return text.removesuffix("\n...\n").strip()  # a bare scalar is dumped as a document with an end mark


def _wall_line_yaml(line: dict[str, Any]) -> str:
    """One wall line as an editable block: its settings on the first line, eight points per line after."""
    settings = ", ".join(f"{key}: {_flow(value)}" for key, value in line.items() if key != "points")
    rows = [", ".join(_flow(p) for p in line["points"][i : i + 8]) for i in range(0, len(line["points"]), 8)]
    return f"  - {{{settings}, points: [\n      " + ",\n      ".join(rows) + "]}"


def world_yaml(world: dict[str, Any]) -> str:
    """Plain YAML a person can edit: a line per furniture box, a short block per wall line."""
    header = (
        "# A world derived from an occupancy map by `mogaslam world from-map` (slam_runner/world_from_map.py\n"
        "# gives the rule). Coordinates are the source map's. Edit freely: wall_lines are outlines (closed) or\n"
        "# polylines of [x, y] points, objects are boxes; textures say how many visual features a surface has.\n"
    )
    head = {k: v for k, v in world.items() if k not in ("textures", "wall_lines", "objects")}
    text = header + yaml.safe_dump(head, sort_keys=False, default_flow_style=None, width=110)
    text += "textures:\n" + "".join(f"  {name}: {_flow(t)}\n" for name, t in world["textures"].items())
    text += "wall_lines:\n" + "\n".join(_wall_line_yaml(line) for line in world["wall_lines"]) + "\n"
    text += (
        "objects:\n" + "".join(f"  - {_flow(o)}\n" for o in world["objects"]) if world["objects"] else "objects: []\n"
    )
    assert yaml.safe_load(text) == world, "the YAML must read back as the world"
    return text


def derive_world_file(
    map_yaml: Path, out: Path, opts: FromMapOptions = FromMapOptions(), name: str | None = None
) -> dict[str, Any]:
    """Read a map_server YAML, write the derived world beside `out`; returns the summary."""
    source = read_map_yaml(map_yaml)
    relative = os.path.relpath(Path(map_yaml).resolve(), Path(out).resolve().parent)
    try:
        world, summary = world_from_map(source, name or Path(map_yaml).stem, opts, relative)
    except ValueError as exc:
        raise MapFileError(map_yaml, str(exc)) from None
    out.write_text(world_yaml(world))
    return summary
