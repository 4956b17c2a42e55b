"""The parameters real RTAB-Map runs with: the robot's launch (backends.launch: the thesis's TurtleBot2 demo, or
RTAB-Map's LiDAR-only TurtleBot3 launch) with a candidate's on top, and the check that every name given is one
the installed RTAB-Map knows (the library silently ignores one it does not)."""

from __future__ import annotations

import subprocess
from functools import lru_cache

from slam_runner.backends.launch import LAUNCH_OF_ROBOT, NAME_PATTERN, rtabmap_text
from slam_runner.backends.rtabmap.locate import BRIDGE, RTABMAP_VERSION, RtabmapInstall


def bridge_parameters(candidate: dict[str, float | int | bool], robot: str = "turtlebot2") -> dict[str, str]:
    """The robot's launch parameters with the candidate's on top (any RTAB-Map name: the bridge checks it)."""
    return {**LAUNCH_OF_ROBOT[robot], **{name: rtabmap_text(value) for name, value in candidate.items()}}


@lru_cache(maxsize=4)
def known_parameters(install: RtabmapInstall) -> frozenset[str]:
    """Every parameter name the installed RTAB-Map knows (the bridge prints the library's table)."""
    listing = subprocess.run(
        [str(install.binary(BRIDGE)), "--parameters"], capture_output=True, text=True, env=install.env(), timeout=60
    )
    if listing.returncode != 0:
        how = f"signal {-listing.returncode}" if listing.returncode < 0 else f"exit code {listing.returncode}"
        raise RuntimeError(f"{BRIDGE} --parameters failed ({how}): {listing.stderr.strip()[-300:]}")
    return frozenset(line.split("\t", 1)[0] for line in listing.stdout.splitlines() if line)


def check_names(params: dict[str, float | int | bool], install: RtabmapInstall) -> None:
    """ValueError naming any parameter that is not a well-formed name RTAB-Map knows."""
    malformed = sorted(n for n in params if not NAME_PATTERN.match(n))
    if malformed:
        raise ValueError(f"not an RTAB-Map parameter name (Group/Name): {', '.join(malformed)}")
    unknown = sorted(set(params) - known_parameters(install))
    if unknown:
        raise ValueError(f"unknown RTAB-Map {RTABMAP_VERSION} parameter(s): {', '.join(unknown)}")
