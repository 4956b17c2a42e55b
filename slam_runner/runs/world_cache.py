"""Worlds and their feature banks, loaded once per process, and how long a run in one may explore."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from slam_runner.sensors.features import FeatureBank, build_feature_bank
from slam_runner.world.model import World, load_world

DEFAULT_TIME_CAP_S = 300.0


@lru_cache(maxsize=8)
def _load(world: str, stamp: float) -> tuple[World, FeatureBank]:
    loaded = load_world(world)
    return loaded, build_feature_bank(loaded)


def world_and_bank(world: str) -> tuple[World, FeatureBank]:
    """A world and its feature bank, cached per process (a file's modification time is part of the key)."""
    path = Path(world)
    return _load(world, path.stat().st_mtime if path.is_file() else 0.0)


def time_cap(world: str, time_cap_s: float | None) -> float:
    """The simulated seconds a run may explore: as asked, else the world's `time_cap_s`, else the default."""
    if time_cap_s is not None:
        return float(time_cap_s)
    return world_and_bank(world)[0].spec.time_cap_s or DEFAULT_TIME_CAP_S
