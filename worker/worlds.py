"""The worlds a worker machine offers by name: the built-in ones and `NAME.yaml` in its worlds directory.

A study names a world; only the worker turns the name into a file (`mogaslam worker --worlds DIR`, or
$MOGASLAM_WORLDS), so an HTTP client never chooses a path. The name's pattern (worker.protocol) has no dot
and no slash: it cannot leave the directory.
"""

from __future__ import annotations

from pathlib import Path

from slam_runner.world import BUILTIN_WORLDS


class UnknownWorld(RuntimeError):
    """A study names a world this worker does not have (the evaluation fails with this reason)."""


class WorldDirectory:
    def __init__(self, directory: Path | None = None) -> None:
        self.directory = directory

    def resolve(self, name: str) -> str:
        """What slam_runner loads for the name: a built-in world's name, or the path of this machine's file."""
        if name in BUILTIN_WORLDS:
            return name
        if self.directory is not None:
            path = self.directory / f"{name}.yaml"
            if path.is_file():
                return str(path)
        where = f"in {self.directory}" if self.directory is not None else "(this worker has no --worlds directory)"
        raise UnknownWorld(f"world {name!r} is neither built in ({', '.join(BUILTIN_WORLDS)}) nor {where}")

    def names(self) -> list[str]:
        """Every world name this worker can run."""
        found = sorted(p.stem for p in self.directory.glob("*.yaml")) if self.directory is not None else []
        return [*BUILTIN_WORLDS, *found]
