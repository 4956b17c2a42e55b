"""Worlds as data: a YAML file of a room and its furniture, expanded into vertical prisms ("parts").

Every part is a footprint polygon extruded over a height interval [z_min, z_max] with one texture, so a
table is a slab at 0.72–0.75 m plus four legs from the floor: at the 0.30 m scan plane only the legs exist,
as Gazebo's depth camera turned into a laser scan sees it. Parts of identical objects (same kind, size and
texture) share one `layout` key, so their visual words are identical: real perceptual aliasing.
"""

from __future__ import annotations

import math
from functools import cached_property
from importlib import resources
from pathlib import Path

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, ValidationError

from slam_runner.maps.files import MapFileError, read_map_yaml
from slam_runner.maps.occupancy import OccupancyMap
from slam_runner.world.spec import Box, Chair, Cylinder, RoundTable, Table, Vec2, WorldObject, WorldSpec


class Part(BaseModel):
    """A vertical prism: footprint polygon (world metres, counter-clockwise) over [z_min, z_max]."""

    model_config = ConfigDict(frozen=True)

    polygon: list[Vec2]
    z_min: float
    z_max: float
    texture: str
    layout: str
    """Parts sharing a layout key carry the same features in their own frame."""
    frame: tuple[float, float, float]
    """(x, y, yaw) of the part's own frame, in which its layout is defined."""


class WorldError(ValueError):
    """A world file that cannot be used; the message names the file and the problem."""


def _rect(cx: float, cy: float, w: float, d: float) -> list[Vec2]:
    return [(cx - w / 2, cy - d / 2), (cx + w / 2, cy - d / 2), (cx + w / 2, cy + d / 2), (cx - w / 2, cy + d / 2)]


def _circle(r: float, sides: int = 12) -> list[Vec2]:
    return [(r * math.cos(2 * math.pi * k / sides), r * math.sin(2 * math.pi * k / sides)) for k in range(sides)]


def _local_parts(obj: WorldObject) -> list[tuple[list[Vec2], float, float, str]]:
    """(polygon in the object's frame, z_min, z_max, part name) for each piece of the object."""
    match obj:
        case Box(size_m=(w, d), height_m=h):
            return [(_rect(0, 0, w, d), 0.0, h, "body")]
        case Cylinder(radius_m=r, height_m=h):
            return [(_circle(r), 0.0, h, "body")]
        case Table(size_m=(w, d), height_m=h, top_thickness_m=t, leg_m=leg):
            legs = [
                (_rect(sx * (w / 2 - leg), sy * (d / 2 - leg), leg, leg), 0.0, h - t, f"leg{i}")
                for i, (sx, sy) in enumerate(((-1, -1), (1, -1), (1, 1), (-1, 1)))
            ]
            return [(_rect(0, 0, w, d), h - t, h, "top"), *legs]
        case RoundTable(radius_m=r, pedestal_radius_m=pr, height_m=h, top_thickness_m=t):
            return [(_circle(r, 16), h - t, h, "top"), (_circle(pr, 8), 0.0, h - t, "pedestal")]
        case Chair(size_m=(w, d), seat_height_m=sh, back_height_m=bh, leg_m=leg):
            legs = [
                (_rect(sx * (w / 2 - leg), sy * (d / 2 - leg), leg, leg), 0.0, sh, f"leg{i}")
                for i, (sx, sy) in enumerate(((-1, -1), (1, -1), (1, 1), (-1, 1)))
            ]
            back = (_rect(0, -d / 2 + 0.02, w, 0.04), sh, bh, "back")
            return [(_rect(0, 0, w, d), sh - 0.03, sh, "seat"), back, *legs]
    raise AssertionError(obj)


def layout_key(obj: WorldObject) -> str:
    """Identical objects share a key: everything but name, position and heading."""
    return obj.model_dump_json(exclude={"name", "at", "yaw_deg"})


def _placed(polygon: list[Vec2], frame: tuple[float, float, float]) -> list[Vec2]:
    x, y, yaw = frame
    c, s = math.cos(yaw), math.sin(yaw)
    return [(x + c * px - s * py, y + s * px + c * py) for px, py in polygon]


class World:
    """A loaded world: its spec, the expanded parts, and the arrays the sensors use."""

    def __init__(self, spec: WorldSpec, source_map_path: Path | None = None) -> None:
        self.spec = spec
        self.source_map_path = source_map_path
        """The map a derived world was made from, resolved beside the world file (or in the package, for a
        built-in one); None for a hand-written world."""
        self.parts = self._expand()

    @property
    def name(self) -> str:
        return self.spec.name

    def _expand(self) -> list[Part]:
        parts = [*self._room_walls(), *self._line_walls()]
        for obj in self.spec.objects:
            frame = (obj.at[0], obj.at[1], math.radians(obj.yaw_deg))
            key = layout_key(obj)
            for polygon, z_min, z_max, piece in _local_parts(obj):
                parts.append(
                    Part(
                        polygon=_placed(polygon, frame),
                        z_min=z_min,
                        z_max=z_max,
                        texture=obj.texture,
                        layout=f"{key}/{piece}",
                        frame=frame,
                    )
                )
        return parts

    def _room_walls(self) -> list[Part]:
        if self.spec.interior_m is None:
            return []
        width, depth = self.spec.interior_m
        t, h, tex = self.spec.walls.thickness_m, self.spec.walls.height_m, self.spec.walls.texture
        walls = [
            _rect(width / 2, -t / 2, width + 2 * t, t),
            _rect(width / 2, depth + t / 2, width + 2 * t, t),
            _rect(-t / 2, depth / 2, t, depth),
            _rect(width + t / 2, depth / 2, t, depth),
        ]
        return [Part(polygon=p, z_min=0.0, z_max=h, texture=tex, layout="wall", frame=(0, 0, 0)) for p in walls]

    def _line_walls(self) -> list[Part]:
        """One thin box per segment, in the segment's own frame (x along it), overlapping its neighbours at
        the joints by half a thickness so no ray slips through a corner."""
        parts = []
        for i, line in enumerate(self.spec.wall_lines):
            half = line.thickness_m / 2
            for k, ((x0, y0), (x1, y1)) in enumerate(line.segments()):
                length = math.hypot(x1 - x0, y1 - y0)
                frame = (x0, y0, math.atan2(y1 - y0, x1 - x0))
                box = [(-half, -half), (length + half, -half), (length + half, half), (-half, half)]
                parts.append(
                    Part(
                        polygon=_placed(box, frame),
                        z_min=0.0,
                        z_max=line.height_m,
                        texture=line.texture,
                        layout=f"wall-line{i}/segment{k}",
                        frame=frame,
                    )
                )
        return parts

    @cached_property
    def bounds(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) of every part's footprint, metres."""
        points = np.array([p for part in self.parts for p in part.polygon])
        (x_min, y_min), (x_max, y_max) = points.min(axis=0), points.max(axis=0)
        return float(x_min), float(y_min), float(x_max), float(y_max)

    @cached_property
    def source_map(self) -> OccupancyMap | None:
        """The map a derived world was made from, read once per loaded world (every run of it is compared with
        it); None for a hand-written world or when the file is missing or unreadable."""
        if self.source_map_path is None:
            return None
        try:
            return read_map_yaml(self.source_map_path)
        except MapFileError:
            return None

    @property
    def floor_extent(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) of the floor: the room's interior, else everything the walls span."""
        if self.spec.interior_m is not None:
            return (0.0, 0.0, *self.spec.interior_m)
        return self.bounds

    @property
    def ceiling_m(self) -> float:
        """The ceiling the camera sees above the walls: the room's wall height, else the tallest wall line."""
        if self.spec.interior_m is not None:
            return self.spec.walls.height_m
        return max(line.height_m for line in self.spec.wall_lines)

    @cached_property
    def segments(self) -> np.ndarray:
        """(S, 6) float64: x0, y0, x1, y1, z_min, z_max for every polygon edge, counter-clockwise."""
        rows = []
        for part in self.parts:
            poly = part.polygon
            for (x0, y0), (x1, y1) in zip(poly, [*poly[1:], poly[0]], strict=True):
                rows.append((x0, y0, x1, y1, part.z_min, part.z_max))
        return np.array(rows, dtype=np.float64)

    def segments_at_height(self, z_m: float) -> np.ndarray:
        """Edges of the parts that cut the horizontal plane at z_m: what a scan at that height hits."""
        seg = self.segments
        return np.ascontiguousarray(seg[(seg[:, 4] <= z_m) & (seg[:, 5] >= z_m), :4])

    def obstacles_below(self, z_m: float) -> list[list[Vec2]]:
        """Footprints of parts reaching below z_m: what a robot of that height collides with."""
        return [p.polygon for p in self.parts if p.z_min < z_m]

    @property
    def start_pose(self) -> tuple[float, float, float]:
        x, y, yaw_deg = self.spec.start
        return (x, y, math.radians(yaw_deg))


BUILTIN_WORLDS = ("roboticslab", "qbot2_room", "office_partition", "tb3_office", "twin_shelves")


def load_world(name_or_path: str | Path) -> World:
    """A built-in world by name, or a world YAML file by path."""
    if str(name_or_path) in BUILTIN_WORLDS:
        text = resources.files("slam_runner.world.builtin").joinpath(f"{name_or_path}.yaml").read_text()
        source = f"built-in world {name_or_path}"
    else:
        path = Path(name_or_path)
        if not path.is_file():
            raise WorldError(f"{path}: no such world file (built-in worlds: {', '.join(BUILTIN_WORLDS)})")
        text, source = path.read_text(), str(path)
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise WorldError(f"{source}: not valid YAML ({str(exc).splitlines()[0]})") from None
    try:
        spec = WorldSpec.model_validate(data)
    except ValidationError as exc:
        problems = "; ".join(f"{'.'.join(map(str, e['loc'])) or 'world'}: {e['msg']}" for e in exc.errors())
        raise WorldError(f"{source}: {problems}") from None
    return World(spec, _source_map_path(spec, name_or_path))


def _source_map_path(spec: WorldSpec, name_or_path: str | Path) -> Path | None:
    if spec.source_map is None:
        return None
    if str(name_or_path) in BUILTIN_WORLDS:
        return Path(str(resources.files("slam_runner.world.builtin").joinpath(spec.source_map)))
    return Path(name_or_path).parent / spec.source_map
