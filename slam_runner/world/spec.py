"""A world's spec as its YAML file gives it: the room's walls (rectangular or free-form lines), its furniture and
their textures, every number bounded, so that a world from anyone (a file, a study's inline world) stays a room.
"""

from __future__ import annotations

import itertools
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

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
