"""A candidate's parameters as files RTAB-Map and rtabmap_ros read as they are: the step from a finished study to
the robot.

- `rtabmap-ini`: RTAB-Map's own config file (Parameters::readINI: section [Core], keys with '\\' for '/'), for
  `rtabmap -c FILE`, `rtabmap-reprocess -c FILE in.db out.db`, or rtabmap_ros's `cfg` argument;
- `ros-params`: a ROS 2 parameters YAML for the rtabmap node in any namespace (`/**/rtabmap`; rtabmap_ros takes
  RTAB-Map's parameters as strings), for `--params-file FILE`;
- `launch-args`: ROS 1's `rtabmap_args:="--Name value ..."` for `roslaunch rtabmap_ros rtabmap.launch`;
- `gmapping-params`: for a GMapping study, the TurtleBot3's `gmapping_params.yaml` (turtlebot3_slam/config) with
  the candidate's values on top, for slam_gmapping's `<rosparam command="load" file="..."/>`.
"""

from __future__ import annotations

import json
from typing import Literal

from slam_runner import gmapping_launch_values, rtabmap_text

ExportFormat = Literal["rtabmap-ini", "ros-params", "launch-args", "gmapping-params"]
FORMATS: tuple[str, ...] = ("rtabmap-ini", "ros-params", "launch-args", "gmapping-params")
MEDIA_TYPES = {
    "rtabmap-ini": "text/plain",
    "ros-params": "application/yaml",
    "launch-args": "text/plain",
    "gmapping-params": "application/yaml",
}
FILE_NAMES = {
    "rtabmap-ini": "rtabmap.ini",
    "ros-params": "rtabmap_params.yaml",
    "launch-args": "rtabmap_args.txt",
    "gmapping-params": "gmapping_params.yaml",
}


def _header(title: str, comment: str) -> list[str]:
    return [f"{comment} {line}" for line in title.splitlines()]


def render(params: dict[str, float | int | bool], format: ExportFormat, title: str) -> str:
    """`params` (RTAB-Map's or GMapping's names) in `format`, with `title` (what and where from) as a comment."""
    names = sorted(params)
    if format == "gmapping-params":
        values = gmapping_launch_values(params)
        lines = [*_header(title, "#"), *(f"{name}: {json.dumps(value)}" for name, value in values.items())]
    elif format == "rtabmap-ini":
        lines = [*_header(title, ";"), "[Core]"]
        lines += [f"{name.replace('/', chr(92))}={rtabmap_text(params[name])}" for name in names]
    elif format == "ros-params":
        lines = [*_header(title, "#"), "/**/rtabmap:", "  ros__parameters:"]
        lines += [f"    {name}: {json.dumps(rtabmap_text(params[name]))}" for name in names]
    else:
        args = " ".join(f"--{name} {rtabmap_text(params[name])}" for name in names)
        lines = [*_header(title, "#"), f'rtabmap_args:="{args}"']
    return "\n".join(lines) + "\n"
