"""A world carried inline in a study spec: the world file's schema as data, bounded for strangers.

A user tunes for their own floor plan without file access to the workers: the spec carries the world itself
(what `mogaslam world from-map` writes, as JSON). An HTTP client is not the worker's owner, so an inline world
is the world format with limits a world file does not need: no `source_map` (that is a path), at most
`MAX_INLINE_POINTS` wall points, `MAX_INLINE_OBJECTS` objects and `MAX_INLINE_TEXTURES` textures, and a bound on
the visual features its surfaces would carry (`MAX_INLINE_FEATURES`), so no spec can make a worker build a
feature bank that fills its memory. Numbers are JSON numbers (never `true` or "3"), as everywhere in the API.

The worker turns it into a file named by its content's hash (`materialise`), so everything downstream — the
simulator's per-world caches, setup 1's recordings — sees an ordinary world path, and two studies with the same
world share them.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Annotated, Any

import yaml
from pydantic import BeforeValidator, ConfigDict, Field, StringConstraints, ValidationError, model_validator

from slam_runner.world.model import World
from slam_runner.world.spec import Texture, WallLine, WorldObject, WorldSpec

MAX_INLINE_POINTS = 5_000
"""Wall points in all (the derived 150 m² office has ~1,000)."""
MAX_INLINE_OBJECTS = 1_000
MAX_INLINE_TEXTURES = 32
MAX_INLINE_FEATURES = 200_000
"""Expected visual features on every surface (faces' area × features_per_m2, tiles counted once per tile);
the derived office has ~40,000."""
MAX_INLINE_TILES = 50_000
"""Tiles over every tiled face: the feature bank places each one."""

EXAMPLE = {
    "name": "my-lab",
    "interior_m": [4.0, 3.0],
    "start": [1.0, 1.5, 0.0],
    "textures": {"brick": {"features_per_m2": 30.0}, "wood": {"features_per_m2": 60.0}},
    "objects": [{"kind": "box", "at": [3.0, 1.0], "size_m": [0.6, 0.4], "height_m": 1.0, "texture": "wood"}],
}
"""A 4 × 3 m room with one cupboard, as /docs shows it."""

TextureName = Annotated[str, StringConstraints(pattern=r"^[A-Za-z0-9_\-]{1,64}$")]


class InlineWorld(WorldSpec):
    """A simulator world given in the spec itself (the world YAML's schema as JSON: walls as `interior_m` or
    `wall_lines`, `objects`, `textures`, `start`), bounded; `source_map` is not allowed (a path)."""

    model_config = ConfigDict(**WorldSpec.model_config, json_schema_extra={"examples": [EXAMPLE]})

    description: str = Field(default="", max_length=2_000)
    """Words for people."""
    wall_lines: list[WallLine] = Field(default_factory=list, max_length=MAX_INLINE_POINTS)
    """Free-form walls: polylines and outlines of a floor plan (at most 5,000 points in all)."""
    textures: dict[TextureName, Texture] = Field(min_length=1, max_length=MAX_INLINE_TEXTURES)
    """The surfaces' textures by name (walls and objects name them)."""
    objects: list[WorldObject] = Field(default_factory=list, max_length=MAX_INLINE_OBJECTS)
    """Furniture: boxes, cylinders, tables, round tables, chairs."""
    source_map: None = None
    """Not inline: a source map is a file on a worker's machine."""

    @model_validator(mode="after")
    def _bounded(self) -> InlineWorld:
        points = sum(len(line.points) for line in self.wall_lines)
        if points > MAX_INLINE_POINTS:
            raise ValueError(f"wall_lines have {points} points in all, at most {MAX_INLINE_POINTS} inline")
        features, tiles = surface_load(World(self))
        if tiles > MAX_INLINE_TILES:
            raise ValueError(f"tiled textures make {tiles:,} tiles, at most {MAX_INLINE_TILES:,} inline")
        if features > MAX_INLINE_FEATURES:
            raise ValueError(
                f"the surfaces would carry ~{features:,.0f} visual features, at most {MAX_INLINE_FEATURES:,} inline"
                " (fewer features_per_m2, or lower walls)"
            )
        return self


def surface_load(world: World) -> tuple[float, int]:
    """(expected features, tiles) over every part's faces: what building its feature bank costs."""
    features, tiles = 0.0, 0
    for part in world.parts:
        texture = world.spec.textures[part.texture]
        height_m = part.z_max - part.z_min
        polygon = part.polygon
        for a, b in zip(polygon, [*polygon[1:], polygon[0]], strict=True):
            length_m = math.dist(a, b)
            if texture.tile_m > 0:
                count = math.ceil(length_m / texture.tile_m)
                tiles += count
                features += count * texture.tile_m * height_m * texture.features_per_m2
            else:
                features += length_m * height_m * texture.features_per_m2
    return features, tiles


def _strict_json(value: Any) -> Any:
    """Validate an inline world as JSON in strict mode: numbers must be numbers (pydantic's lax mode would take
    "3" and true), arrays stand for the format's pairs and triples."""
    if not isinstance(value, dict):
        return value
    try:
        return InlineWorld.model_validate_json(json.dumps(value, allow_nan=False), strict=True)
    except ValueError as exc:  # ValidationError, or NaN/Infinity json.dumps refuses
        raise ValueError(_problems(exc)) from None


def _problems(exc: ValueError) -> str:
    if not isinstance(exc, ValidationError):
        return "numbers must be finite"
    return "; ".join(f"{'.'.join(map(str, e['loc'])) or 'world'}: {e['msg']}" for e in exc.errors()[:5])


StrictInlineWorld = Annotated[InlineWorld, BeforeValidator(_strict_json)]


def world_key(world: InlineWorld) -> str:
    """A short content hash: the same world, the same file (and the same caches) on every worker."""
    canonical = json.dumps(world.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canonical.encode()).hexdigest()[:20]


def materialise(world: InlineWorld, folder: Path) -> Path:
    """The world as a YAML file in `folder`, written once (atomically: a concurrent worker process writing the
    same file leaves one whole copy)."""
    path = folder / f"inline-{world_key(world)}.yaml"
    if path.is_file():
        return path
    folder.mkdir(parents=True, exist_ok=True)
    text = yaml.safe_dump(world.model_dump(mode="json", exclude={"source_map"}), sort_keys=False)
    with tempfile.NamedTemporaryFile("w", dir=folder, suffix=".tmp", delete=False) as tmp:
        tmp.write(text)
    os.replace(tmp.name, path)
    return path
