"""The parameters real GMapping runs with: the TurtleBot3 launch's (ROBOTIS turtlebot3_slam
config/gmapping_params.yaml), every one slam_gmapping reads set explicitly, with a candidate's on top.

What the launch leaves out takes slam_gmapping's own default: maxRange (the scan's range_max − 0.01),
occ_thresh 0.25. `map_update_interval` is the wrapper's, not GMapping's: how often the live map is remade.
"""

from __future__ import annotations

import math

TURTLEBOT3_GMAPPING: dict[str, float] = {
    "maxUrange": 3.0,
    "sigma": 0.05,
    "kernelSize": 1,
    "lstep": 0.05,
    "astep": 0.05,
    "iterations": 5,
    "lsigma": 0.075,
    "ogain": 3.0,
    "lskip": 0,
    "minimumScore": 50,
    "srr": 0.1,
    "srt": 0.2,
    "str": 0.1,
    "stt": 0.2,
    "linearUpdate": 1.0,
    "angularUpdate": 0.2,
    "temporalUpdate": 0.5,
    "resampleThreshold": 0.5,
    "particles": 100,
    "xmin": -10.0,
    "ymin": -10.0,
    "xmax": 10.0,
    "ymax": 10.0,
    "delta": 0.05,
    "llsamplerange": 0.01,
    "llsamplestep": 0.01,
    "lasamplerange": 0.005,
    "lasamplestep": 0.005,
    "occ_thresh": 0.25,
}
MAP_UPDATE_INTERVAL_S = 2.0
WRAPPER_PARAMETERS = {"map_update_interval": MAP_UPDATE_INTERVAL_S}
GMAPPING_NAMES = frozenset({*TURTLEBOT3_GMAPPING, "maxRange", *WRAPPER_PARAMETERS})
"""Every name a GMapping candidate may set."""


def gmapping_parameters(candidate: dict[str, float | int | bool], range_max_m: float) -> dict[str, float]:
    """The launch's values with the candidate's on top, for a scan reaching `range_max_m`; names checked."""
    unknown = sorted(set(candidate) - GMAPPING_NAMES)
    if unknown:
        known = ", ".join(sorted(GMAPPING_NAMES))
        raise ValueError(f"unknown GMapping parameter(s) {', '.join(unknown)}; known: {known}")
    values = {"maxRange": range_max_m - 0.01, **launch_file_values(candidate)}
    bad = sorted(name for name, value in values.items() if not math.isfinite(value))
    if bad:
        raise ValueError(f"GMapping parameter(s) not finite: {', '.join(bad)}")
    return {name: float(value) for name, value in values.items()}


def launch_file_values(candidate: dict[str, float | int | bool]) -> dict[str, float | int]:
    """What turtlebot3_slam's gmapping_params.yaml holds, with the candidate's values on top: the file a TurtleBot3
    loads instead of its own (integers stay integers)."""
    values: dict[str, float | int] = {**WRAPPER_PARAMETERS, **TURTLEBOT3_GMAPPING}
    for name, value in candidate.items():
        values[name] = int(value) if isinstance(values.get(name), int) else float(value)
    return values
