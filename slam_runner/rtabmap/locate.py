"""Where RTAB-Map is installed, so that a worker, `mogaslam run --backend rtabmap` and the tests find it alone.

The prefix is `$MOGASLAM_RTABMAP_PREFIX`, else `$MOGASLAM_HOME/rtabmap` (default `~/.mogaslam/rtabmap`), the
place `mogaslam rtabmap install` puts it. Programs are run with the prefix's lib/ on LD_LIBRARY_PATH.
"""

from __future__ import annotations

import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

RTABMAP_VERSION = "0.23.8"
BRIDGE = "mogaslam-rtabmap-bridge"


def mogaslam_home() -> Path:
    return Path(os.environ.get("MOGASLAM_HOME", Path.home() / ".mogaslam")).expanduser()


def default_prefix() -> Path:
    explicit = os.environ.get("MOGASLAM_RTABMAP_PREFIX")
    return Path(explicit).expanduser() if explicit else mogaslam_home() / "rtabmap"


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
        """The environment RTAB-Map's programs run in: the prefix's libraries first."""
        libs = [str(p) for p in (self.prefix / "lib", self.prefix / "lib64") if p.is_dir()]
        current = os.environ.get("LD_LIBRARY_PATH")
        return {**os.environ, "LD_LIBRARY_PATH": os.pathsep.join([*libs, *([current] if current else [])])}

    def check(self) -> str:
        """'RTAB-Map 0.23.8 (PREFIX)' if the tools and the bridge run; RtabmapMissing otherwise."""
        if not (self.has_rtabmap() and self.has_bridge()):
            raise RtabmapMissing(
                f"RTAB-Map {RTABMAP_VERSION} is not installed in {self.prefix}: run "
                "`mogaslam rtabmap install --src rtabmap-0.23.8-src.tar.gz` (or without --src, to download it)"
            )
        probe = subprocess.run(
            [str(self.binary("rtabmap-reprocess")), "--version"], capture_output=True, text=True, env=self.env()
        )
        version = (probe.stdout + probe.stderr).strip().splitlines()
        if RTABMAP_VERSION not in " ".join(version):
            raise RtabmapMissing(f"{self.binary('rtabmap-reprocess')} is not RTAB-Map {RTABMAP_VERSION}: {version[:1]}")
        return f"RTAB-Map {RTABMAP_VERSION} ({self.prefix})"


def find_rtabmap() -> RtabmapInstall | None:
    """The installation mogaslam would use, or None if there is none."""
    found = RtabmapInstall(default_prefix())
    return found if found.has_rtabmap() and found.has_bridge() else None


def require_rtabmap() -> RtabmapInstall:
    found = RtabmapInstall(default_prefix())
    found.check()
    return found
