"""Worlds as data: a YAML file of a room and its furniture, expanded into vertical prisms ("parts").

Every part is a footprint polygon extruded over a height interval [z_min, z_max] with one texture, so a
table is a slab at 0.72–0.75 m plus four legs from the floor: at the 0.30 m scan plane only the legs exist,
as Gazebo's depth camera turned into a laser scan sees it. Parts of identical objects (same kind, size and
texture) share one `layout` key, so their visual words are identical: real perceptual aliasing.
"""

from __future__ import annotations

import itertools
import math
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from slam_runner.maps.files import MapFileError, read_map_yaml
from slam_runner.maps.occupancy import OccupancyMap

Vec2 = tuple[float, float]
MAX_OBJECT_M = 20.0
"""An object's largest footprint side: furniture, not a building (a wall is a wall line)."""
Size2 = tuple[Annotated[float, Field(gt=0, le=MAX_OBJECT_M)], Annotated[float, Field(gt=0, le=MAX_OBJECT_M)]]
"""A footprint (along the object's x, along its y), metres: both sides positive and bounded."""
OBJECT_MARGIN_M = 1.0
"""How far outside the walls' extent an object may stand (a plant in a doorway, a map's ragged edge)."""


class Texture(BaseModel):
    """How many visual features a surface offers; `tile_m` > 0 repeats one tile's words (brick, tiles)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, use_attribute_docstrings=True)

    features_per_m2: float = Field(ge=0, le=2000)
    """Visual features (corners ORB would find) per m² of the surface: plain paint ~10, brick ~30, a poster ~150."""
    tile_m: float = Field(default=0.0, ge=0, le=10)
    """Repeat one tile of this length (m) along every face, so its words recur (brick, tiles); 0: no tiles."""
    tile_repeat: float = Field(default=0.7, ge=0, le=1)
    """With tiles: the fraction of a tile's features whose word recurs on every tile."""
    strength: float = Field(default=1.0, gt=0, le=10)
    """How strongly the features respond (their detector score's scale): more survive a detector's threshold."""


class _Object(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, use_attribute_docstrings=True)

    name: str = ""
    """A label for people."""
    at: Vec2
    """Where the object stands: its centre (x, y), metres, in the world frame."""
    yaw_deg: float = Field(default=0.0, ge=-3600, le=3600)
    """Its heading, degrees counter-clockwise from +x."""
    texture: str
    """A name under the world's `textures`."""


class Box(_Object):
    """A solid block standing on the floor (shelf, case, box, chest of drawers)."""

    kind: Literal["box"]
    """The object kind."""
    size_m: Size2
    """Its footprint (along its x, along its y), metres."""
    height_m: float = Field(gt=0, le=10)
    """Its height above the floor, metres."""


class Cylinder(_Object):
    """A solid upright cylinder (jar, pedestal, a parked TurtleBot)."""

    kind: Literal["cylinder"]
    """The object kind."""
    radius_m: float = Field(gt=0, le=5)
    """Its radius, metres."""
    height_m: float = Field(gt=0, le=10)
    """Its height above the floor, metres."""


class Table(_Object):
    """A rectangular top on four square legs."""

    kind: Literal["table"]
    """The object kind."""
    size_m: Size2
    """The top (along its x, along its y), metres."""
    height_m: float = Field(default=0.75, gt=0.05, le=3)
    """The top surface above the floor, metres."""
    top_thickness_m: float = Field(default=0.03, gt=0, le=0.3)
    """The top slab, metres."""
    leg_m: float = Field(default=0.05, gt=0, le=0.5)
    """A square leg's side, metres."""


class RoundTable(_Object):
    """A round top on one central pedestal (a café table)."""

    kind: Literal["round_table"]
    """The object kind."""
    radius_m: float = Field(gt=0, le=3)
    """The top's radius, metres."""
    pedestal_radius_m: float = Field(default=0.06, gt=0, le=1)
    """The central pedestal's radius, metres."""
    height_m: float = Field(default=0.72, gt=0.05, le=3)
    """The top surface above the floor, metres."""
    top_thickness_m: float = Field(default=0.03, gt=0, le=0.3)
    """The top slab, metres."""


class Chair(_Object):
    """Four legs, a seat and a backrest along the object's −y edge."""

    kind: Literal["chair"]
    """The object kind."""
    size_m: Size2 = (0.45, 0.45)
    """The seat (along its x, along its y), metres."""
    seat_height_m: float = Field(default=0.45, gt=0.05, le=2)
    """The seat above the floor, metres."""
    back_height_m: float = Field(default=0.9, gt=0.1, le=3)
    """The backrest's top above the floor, metres."""
    leg_m: float = Field(default=0.04, gt=0, le=0.3)
    """A leg's side, metres."""


WorldObject = Annotated[Box | Cylinder | Table | RoundTable | Chair, Field(discriminator="kind")]


class Walls(BaseModel):
    """The rectangular room's four walls, outside its interior."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, use_attribute_docstrings=True)

    thickness_m: float = Field(default=0.15, gt=0, le=2)
    """The wall's thickness, metres."""
    height_m: float = Field(default=2.5, gt=0, le=20)
    """The wall's height, metres (what the camera sees; the scan plane is at 0.30 m)."""
    texture: str = "brick"
    """A name under the world's `textures`."""


MAX_WALL_POINTS = 20_000
WORLD_EXTENT_M = 200.0
"""Every wall point lies within ±WORLD_EXTENT_M of the origin (a map's origin may be far from its building)."""
MAX_SPAN_M = 100.0
"""Wall lines span at most this per axis: a building, not a city (the 2 cm clearance raster scales with it)."""


class WallLine(BaseModel):
    """A wall along a polyline, or round a polygon's outline with `closed`: a floor plan's walls, of any shape.

    The wall is centred on the line, `thickness_m` across, and covers its ends (a corner of two lines is
    closed). Only its faces exist: a closed outline is a hollow ring, never a filled block."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, use_attribute_docstrings=True)

    points: list[Vec2] = Field(min_length=2, max_length=MAX_WALL_POINTS)
    """The line's points (x, y), metres, in the world frame."""
    closed: bool = False
    """Also join the last point to the first (a room's outline)."""
    thickness_m: float = Field(default=0.15, gt=0, le=2)
    """The wall's thickness, metres."""
    height_m: float = Field(default=2.5, gt=0, le=20)
    """The wall's height, metres (what the camera sees; the scan plane is at 0.30 m)."""
    texture: str = "brick"
    """A name under the world's `textures`."""

    @model_validator(mode="after")
    def _check(self) -> WallLine:
        if all(p == self.points[0] for p in self.points):
            raise ValueError("a wall line needs at least two distinct points")
        far = [p for p in self.points if max(abs(p[0]), abs(p[1])) > WORLD_EXTENT_M]
        if far:
            raise ValueError(f"point {far[0]} lies beyond ±{WORLD_EXTENT_M:g} m")
        return self

    def segments(self) -> list[tuple[Vec2, Vec2]]:
        """The line's segments, zero-length ones (repeated points) dropped."""
        points = [*self.points, self.points[0]] if self.closed else self.points
        return [(a, b) for a, b in itertools.pairwise(points) if a != b]


class WorldSpec(BaseModel):
    """The file format: a rectangular room interior [0, x] × [0, y] with walls outside it, or free-form
    `wall_lines`, or both; and objects. `source_map` names the map_server YAML a derived world was made from
    (`mogaslam world from-map`), relative to the world file: its coordinates are that map's."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, use_attribute_docstrings=True)

    name: str = Field(min_length=1, max_length=100)
    """The world's name (it seeds the floor's features)."""
    description: str = ""
    """Words for people."""
    interior_m: Vec2 | None = None
    """A rectangular room's interior (x, y), metres, from the origin; its walls stand outside it."""
    walls: Walls = Walls()
    """The rectangular room's walls (with `interior_m`)."""
    wall_lines: list[WallLine] = Field(default_factory=list, max_length=MAX_WALL_POINTS)
    """Free-form walls: polylines and outlines of a floor plan."""
    start: tuple[float, float, float]
    """Robot start pose (x, y, yaw in degrees): the map frame's origin, as RTAB-Map's map starts at odom 0."""
    textures: dict[str, Texture]
    """The surfaces' textures by name (walls and objects name them)."""
    objects: list[WorldObject] = Field(default_factory=list, max_length=MAX_WALL_POINTS)
    """Furniture: boxes, cylinders, tables, round tables, chairs."""
    source_map: str | None = None
    """The map_server YAML the world was derived from, relative to the world file (ground truth compares with it)."""
    time_cap_s: float | None = Field(default=None, ge=10, le=3600)
    """How long exploring this world may take (simulated s) when a run does not say: a building takes longer
    than a room."""

    @model_validator(mode="after")
    def _check(self) -> WorldSpec:
        if self.interior_m is None and not self.wall_lines:
            raise ValueError("a world needs walls: interior_m (a rectangular room) or wall_lines")
        if self.interior_m is not None:
            width, depth = self.interior_m
            if not (0.5 <= width <= 100 and 0.5 <= depth <= 100):
                raise ValueError(f"interior_m must be within 0.5–100 m per side, got {self.interior_m}")
        points = sum(len(line.points) for line in self.wall_lines)
        if points > MAX_WALL_POINTS:
            raise ValueError(f"wall_lines have {points} points in all, at most {MAX_WALL_POINTS}")
        used = {line.texture for line in self.wall_lines} | {o.texture for o in self.objects}
        if self.interior_m is not None:
            used.add(self.walls.texture)
        unknown = sorted(used - set(self.textures))
        if unknown:
            raise ValueError(f"texture(s) {', '.join(unknown)} used but not defined under 'textures'")
        self._check_start()
        self._check_objects()
        return self

    def _extent(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) of the walls: the interior, or the wall lines' points."""
        if self.interior_m is not None:
            return 0.0, 0.0, *self.interior_m
        xs = [p[0] for line in self.wall_lines for p in line.points]
        ys = [p[1] for line in self.wall_lines for p in line.points]
        return min(xs), min(ys), max(xs), max(ys)

    def _check_objects(self) -> None:
        """Every object stands within the walls' extent (plus OBJECT_MARGIN_M): one far away would make every
        map canvas span the distance (a box at 1 km asks a worker for gigabytes)."""
        x0, y0, x1, y1 = self._extent()
        m = OBJECT_MARGIN_M
        for i, obj in enumerate(self.objects):
            x, y = obj.at
            if not (x0 - m <= x <= x1 + m and y0 - m <= y <= y1 + m):
                raise ValueError(
                    f"objects.{i}.at ({x:g}, {y:g}) lies more than {m:g} m outside the walls' extent "
                    f"(x {x0:g}…{x1:g}, y {y0:g}…{y1:g})"
                )

    def _check_start(self) -> None:
        x, y, _ = self.start
        if self.interior_m is not None:
            width, depth = self.interior_m
            if not (0 < x < width and 0 < y < depth):
                raise ValueError(f"start {self.start[:2]} lies outside the interior {self.interior_m}")
            return
        xs = [p[0] for line in self.wall_lines for p in line.points]
        ys = [p[1] for line in self.wall_lines for p in line.points]
        if max(xs) - min(xs) > MAX_SPAN_M or max(ys) - min(ys) > MAX_SPAN_M:
            span = f"{max(xs) - min(xs):.0f} m × {max(ys) - min(ys):.0f} m"
            raise ValueError(f"wall_lines span {span}, at most {MAX_SPAN_M:g} m per side")
        if not (min(xs) < x < max(xs) and min(ys) < y < max(ys)):
            raise ValueError(f"start {self.start[:2]} lies outside the wall lines' extent")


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


def _layout_key(obj: WorldObject) -> str:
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
            key = _layout_key(obj)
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


BUILTIN_WORLDS = ("roboticslab", "qbot2_room", "office_partition", "tb3_office")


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
