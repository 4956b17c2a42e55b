"""A candidate's parameters as files RTAB-Map and rtabmap_ros read as they are: the step from a finished study to
the robot.

- `rtabmap-ini`: RTAB-Map's own config file (Parameters::readINI: section [Core], keys with '\\' for '/'), for
  `rtabmap -c FILE`, `rtabmap-reprocess -c FILE in.db out.db`, or rtabmap_ros's `cfg` argument;
- `ros-params`: a ROS 2 parameters YAML for the rtabmap node in any namespace (`/**/rtabmap`; rtabmap_ros takes
  RTAB-Map's parameters as strings), for `--params-file FILE`;
- `launch-args`: ROS 1's `rtabmap_args:="--Name value ..."` for `roslaunch rtabmap_ros rtabmap.launch`.
"""

from __future__ import annotations

import json
from typing import Literal

from slam_runner import rtabmap_text

ExportFormat = Literal["rtabmap-ini", "ros-params", "launch-args"]
FORMATS: tuple[str, ...] = ("rtabmap-ini", "ros-params", "launch-args")
MEDIA_TYPES = {"rtabmap-ini": "text/plain", "ros-params": "application/yaml", "launch-args": "text/plain"}
FILE_NAMES = {"rtabmap-ini": "rtabmap.ini", "ros-params": "rtabmap_params.yaml", "launch-args": "rtabmap_args.txt"}


def _header(title: str, comment: str) -> list[str]:
    return [f"{comment} {line}" for line in title.splitlines()]


def render(params: dict[str, float | int | bool], format: ExportFormat, title: str) -> str:
    """`params` (RTAB-Map names) in `format`, with `title` (what and where from) as a leading comment."""
    names = sorted(params)
    if format == "rtabmap-ini":
        lines = [*_header(title, ";"), "[Core]"]
        lines += [f"{name.replace('/', chr(92))}={rtabmap_text(params[name])}" for name in names]
    elif format == "ros-params":
        lines = [*_header(title, "#"), "/**/rtabmap:", "  ros__parameters:"]
        lines += [f"    {name}: {json.dumps(rtabmap_text(params[name]))}" for name in names]
    else:
        args = " ".join(f"--{name} {rtabmap_text(params[name])}" for name in names)
        lines = [*_header(title, "#"), f'rtabmap_args:="{args}"']
    return "\n".join(lines) + "\n"
