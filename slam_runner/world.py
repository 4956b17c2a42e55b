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
from typing import Annotated, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

Vec2 = tuple[float, float]


class Texture(BaseModel):
    """How many visual features a surface offers; `tile_m` > 0 repeats one tile's words (brick, tiles)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    features_per_m2: float = Field(ge=0, le=2000)
    tile_m: float = Field(default=0.0, ge=0, le=10)
    tile_repeat: float = Field(default=0.7, ge=0, le=1)
    """With tiles: the fraction of a tile's features whose word recurs on every tile."""
    strength: float = Field(default=1.0, gt=0, le=10)


class _Object(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = ""
    at: Vec2
    yaw_deg: float = 0.0
    texture: str


class Box(_Object):
    """A solid block standing on the floor (shelf, case, box, chest of drawers)."""

    kind: Literal["box"]
    size_m: Vec2
    height_m: float = Field(gt=0, le=10)


class Cylinder(_Object):
    """A solid upright cylinder (jar, pedestal, a parked TurtleBot)."""

    kind: Literal["cylinder"]
    radius_m: float = Field(gt=0, le=5)
    height_m: float = Field(gt=0, le=10)


class Table(_Object):
    """A rectangular top on four square legs."""

    kind: Literal["table"]
    size_m: Vec2
    height_m: float = Field(default=0.75, gt=0.05, le=3)
    top_thickness_m: float = Field(default=0.03, gt=0, le=0.3)
    leg_m: float = Field(default=0.05, gt=0, le=0.5)


class RoundTable(_Object):
    """A round top on one central pedestal (a café table)."""

    kind: Literal["round_table"]
    radius_m: float = Field(gt=0, le=3)
    pedestal_radius_m: float = Field(default=0.06, gt=0, le=1)
    height_m: float = Field(default=0.72, gt=0.05, le=3)
    top_thickness_m: float = Field(default=0.03, gt=0, le=0.3)


class Chair(_Object):
    """Four legs, a seat and a backrest along the object's −y edge."""

    kind: Literal["chair"]
    size_m: Vec2 = (0.45, 0.45)
    seat_height_m: float = Field(default=0.45, gt=0.05, le=2)
    back_height_m: float = Field(default=0.9, gt=0.1, le=3)
    leg_m: float = Field(default=0.04, gt=0, le=0.3)


WorldObject = Annotated[Box | Cylinder | Table | RoundTable | Chair, Field(discriminator="kind")]


class Walls(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    thickness_m: float = Field(default=0.15, gt=0, le=2)
    height_m: float = Field(default=2.5, gt=0, le=20)
    texture: str = "brick"


class WorldSpec(BaseModel):
    """The file format: a rectangular room interior [0, x] × [0, y] with walls outside it, and objects."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str
    description: str = ""
    interior_m: Vec2
    walls: Walls = Walls()
    start: tuple[float, float, float]
    """Robot start pose (x, y, yaw in degrees): the map frame's origin, as RTAB-Map's map starts at odom 0."""
    textures: dict[str, Texture]
    objects: list[WorldObject] = Field(default_factory=list, max_length=500)

    @model_validator(mode="after")
    def _check(self) -> WorldSpec:
        width, depth = self.interior_m
        if not (0.5 <= width <= 100 and 0.5 <= depth <= 100):
            raise ValueError(f"interior_m must be within 0.5–100 m per side, got {self.interior_m}")
        used = {self.walls.texture} | {o.texture for o in self.objects}
        unknown = sorted(used - set(self.textures))
        if unknown:
            raise ValueError(f"texture(s) {', '.join(unknown)} used but not defined under 'textures'")
        x, y, _ = self.start
        if not (0 < x < width and 0 < y < depth):
            raise ValueError(f"start {self.start[:2]} lies outside the interior {self.interior_m}")
        return self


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

    def __init__(self, spec: WorldSpec) -> None:
        self.spec = spec
        self.parts = self._expand()

    @property
    def name(self) -> str:
        return self.spec.name

    def _expand(self) -> list[Part]:
        width, depth = self.spec.interior_m
        t, h, tex = self.spec.walls.thickness_m, self.spec.walls.height_m, self.spec.walls.texture
        walls = [
            _rect(width / 2, -t / 2, width + 2 * t, t),
            _rect(width / 2, depth + t / 2, width + 2 * t, t),
            _rect(-t / 2, depth / 2, t, depth),
            _rect(width + t / 2, depth / 2, t, depth),
        ]
        parts = [Part(polygon=p, z_min=0.0, z_max=h, texture=tex, layout="wall", frame=(0, 0, 0)) for p in walls]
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


BUILTIN_WORLDS = ("roboticslab", "qbot2_room", "office_partition")


def load_world(name_or_path: str | Path) -> World:
    """A built-in world by name, or a world YAML file by path."""
    if str(name_or_path) in BUILTIN_WORLDS:
        text = resources.files("slam_runner.worlds").joinpath(f"{name_or_path}.yaml").read_text()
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
        return World(WorldSpec.model_validate(data))
    except ValidationError as exc:
        problems = "; ".join(f"{'.'.join(map(str, e['loc'])) or 'world'}: {e['msg']}" for e in exc.errors())
        raise WorldError(f"{source}: {problems}") from None
