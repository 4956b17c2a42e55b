"""The worlds a worker machine offers by name: the built-in ones and `NAME.yaml` in its worlds directory.

A study names a world; only the worker turns the name into a file (`mogaslam worker --worlds DIR`, or
$MOGASLAM_WORLDS), so an HTTP client never chooses a path. The name's pattern (worker.protocol) has no dot
and no slash: it cannot leave the directory. A study may instead carry its world inline
(worker.inline_world): the worker writes it to a file named by its content's hash, in its own folder.
"""

from __future__ import annotations

from pathlib import Path

from slam_runner.backends.rtabmap.locate import mogaslam_home
from slam_runner.world.model import BUILTIN_WORLDS
from worker.inline_world import InlineWorld, materialise


class UnknownWorld(RuntimeError):
    """A study names a world this worker does not have (the evaluation fails with this reason)."""


class WorldDirectory:
    def __init__(self, directory: Path | None = None, inline_folder: Path | None = None) -> None:
        self.directory = directory
        self.inline_folder = inline_folder or mogaslam_home() / "inline-worlds"

    def resolve(self, name: str | InlineWorld) -> str:
        """What slam_runner loads for the name: a built-in world's name, the path of this machine's file, or
        the file an inline world was written to."""
        if isinstance(name, InlineWorld):
            return str(materialise(name, self.inline_folder))
        if name in BUILTIN_WORLDS:
            return name
        if self.directory is not None:
            path = self.directory / f"{name}.yaml"
            if path.is_file():
                return str(path)
        where = (
            f"in {self.directory}" if self.directory is not None else "in a --worlds directory (this worker has none)"
        )
        raise UnknownWorld(f"world {name!r} is neither built in ({', '.join(BUILTIN_WORLDS)}) nor {where}")

    def names(self) -> list[str]:
        """Every world name this worker can run."""
        found = sorted(p.stem for p in self.directory.glob("*.yaml")) if self.directory is not None else []
        return [*BUILTIN_WORLDS, *found]
