"""Where GMapping's bridge is installed: `$MOGASLAM_GMAPPING_PREFIX`, else `~/.mogaslam/gmapping`, where
`mogaslam gmapping install` puts it (one build per machine, whatever `$MOGASLAM_HOME` a stack uses)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

GMAPPING_SOURCE = "openslam_gmapping-5105476edb12"
"""The vendored tree: ros-perception/openslam_gmapping at 5105476edb12 (package 0.2.1)."""
BRIDGE = "mogaslam-gmapping-bridge"
MACHINE_PREFIX = Path("~/.mogaslam/gmapping")


def default_prefix() -> Path:
    explicit = os.environ.get("MOGASLAM_GMAPPING_PREFIX")
    return Path(explicit).expanduser() if explicit else MACHINE_PREFIX.expanduser()


class GmappingMissing(RuntimeError):
    """GMapping's bridge is not installed where mogaslam looks; the message says how to install it."""


@dataclass(frozen=True)
class GmappingInstall:
    prefix: Path

    def binary(self) -> Path:
        return self.prefix / "bin" / BRIDGE

    def complete(self) -> bool:
        return self.binary().is_file()

    def env(self) -> dict[str, str]:
        return dict(os.environ)


def missing_message() -> str:
    return (
        f"GMapping's bridge is not installed in {default_prefix()}: run `mogaslam gmapping install --src "
        f"{GMAPPING_SOURCE}-src.tar.gz`, or set MOGASLAM_GMAPPING_PREFIX to the prefix of an existing install"
    )


def find_gmapping() -> GmappingInstall | None:
    found = GmappingInstall(default_prefix())
    return found if found.complete() else None


def require_gmapping() -> GmappingInstall:
    found = find_gmapping()
    if found is None:
        raise GmappingMissing(missing_message())
    return found
