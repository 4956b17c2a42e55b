"""Where RTAB-Map is installed, so that a worker, `mogaslam run --backend rtabmap` and the tests find it alone.

The prefix is `$MOGASLAM_RTABMAP_PREFIX`, else `~/.mogaslam/rtabmap`, the place `mogaslam rtabmap install` puts
it: one build per machine, whatever `$MOGASLAM_HOME` a stack uses (a stack's home holds its data, not builds; an
install an older version made in `$MOGASLAM_HOME/rtabmap` is still found). Programs are run with the prefix's
lib/ on LD_LIBRARY_PATH.
"""

from __future__ import annotations

import os
import subprocess
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from slam_runner.backends.rtabmap.patches import CLOSE_PAUSE_FROM_INIT

RTABMAP_VERSION = "0.23.8"
BRIDGE = "mogaslam-rtabmap-bridge"


def mogaslam_home() -> Path:
    return Path(os.environ.get("MOGASLAM_HOME", Path.home() / ".mogaslam")).expanduser()


MACHINE_PREFIX = Path("~/.mogaslam/rtabmap")
"""Where the machine's one build goes by default, independent of any stack's home."""


def default_prefix() -> Path:
    """Where `mogaslam rtabmap install` puts RTAB-Map: `$MOGASLAM_RTABMAP_PREFIX`, else the machine's place."""
    explicit = os.environ.get("MOGASLAM_RTABMAP_PREFIX")
    return Path(explicit).expanduser() if explicit else MACHINE_PREFIX.expanduser()


def searched_prefixes() -> list[Path]:
    """Where an install is looked for, in order: the explicit prefix alone, else the machine's place and then
    `$MOGASLAM_HOME/rtabmap` (where older versions installed it)."""
    if os.environ.get("MOGASLAM_RTABMAP_PREFIX"):
        return [default_prefix()]
    legacy = mogaslam_home() / "rtabmap"
    return [default_prefix(), *([legacy] if legacy != default_prefix() else [])]


class RtabmapMissing(RuntimeError):
    """RTAB-Map (or the bridge) is not installed where mogaslam looks; the message says how to install it."""


@dataclass(frozen=True)
class RtabmapInstall:
    prefix: Path

    def binary(self, name: str) -> Path:
        return self.prefix / "bin" / name

    def has_rtabmap(self) -> bool:
        return self.binary("rtabmap-reprocess").is_file() and self.binary("rtabmap-export").is_file()

    def has_bridge(self) -> bool:
        return self.binary(BRIDGE).is_file()

    def env(self) -> dict[str, str]:
        """The environment RTAB-Map's programs run in: the prefix's libraries first, and a database's close pause
        counted from its session's start (backends.rtabmap.patches)."""
        libs = [str(p) for p in (self.prefix / "lib", self.prefix / "lib64") if p.is_dir()]
        current = os.environ.get("LD_LIBRARY_PATH")
        return {
            **os.environ,
            "LD_LIBRARY_PATH": os.pathsep.join([*libs, *([current] if current else [])]),
            CLOSE_PAUSE_FROM_INIT: "1",
        }

    def complete(self) -> bool:
        return self.has_rtabmap() and self.has_bridge()

    def check(self) -> str:
        """'RTAB-Map 0.23.8 (PREFIX)' if the tools and the bridge run; RtabmapMissing otherwise."""
        if not self.complete():
            raise RtabmapMissing(missing_message())
        tool = self.binary("rtabmap-reprocess")
        version = _version_lines(self, tool.stat().st_mtime_ns)
        if RTABMAP_VERSION not in " ".join(version):
            raise RtabmapMissing(f"{tool} is not RTAB-Map {RTABMAP_VERSION}: {list(version[:1])}")
        return f"RTAB-Map {RTABMAP_VERSION} ({self.prefix})"


@lru_cache(maxsize=8)
def _version_lines(install: RtabmapInstall, _mtime_ns: int) -> tuple[str, ...]:
    """What `rtabmap-reprocess --version` prints, asked once per process and build (a new build has a new mtime):
    starting RTAB-Map's tools costs a few hundred milliseconds, too much to pay before every run."""
    tool = install.binary("rtabmap-reprocess")
    probe = subprocess.run([str(tool), "--version"], capture_output=True, text=True, env=install.env())
    return tuple((probe.stdout + probe.stderr).strip().splitlines())


def missing_message() -> str:
    """Where mogaslam looked, how to install it there, and how to point it at an install elsewhere."""
    looked = " nor in ".join(str(p) for p in searched_prefixes())
    return (
        f"RTAB-Map {RTABMAP_VERSION} and mogaslam's bridge are not installed in {looked}: run "
        "`mogaslam rtabmap install --src rtabmap-0.23.8-src.tar.gz` (or without --src, to download it), or set "
        "MOGASLAM_RTABMAP_PREFIX to the prefix of an existing install"
    )


def find_rtabmap() -> RtabmapInstall | None:
    """The installation mogaslam would use, or None if there is none."""
    return next((i for i in map(RtabmapInstall, searched_prefixes()) if i.complete()), None)


def require_rtabmap() -> RtabmapInstall:
    found = find_rtabmap() or RtabmapInstall(default_prefix())
    found.check()
    return found
