"""Exported parameters read back as the tools that consume them read them (RTAB-Map's INI, ROS 2 YAML, ROS 1
roslaunch arguments); real RTAB-Map loading the INI is in test_rtabmap.py."""

from __future__ import annotations

import configparser
import shlex

import yaml

from api.export import render

PARAMS = {"Mem/RehearsalSimilarity": 0.2931, "Kp/MaxDepth": 4.0, "Vis/MinInliers": 17}


def test_rtabmap_ini_has_a_core_section_with_backslash_keys():
    ini = configparser.ConfigParser(comment_prefixes=(";",), delimiters=("=",))
    ini.optionxform = str  # RTAB-Map's keys are case-sensitive
    ini.read_string(render(PARAMS, "rtabmap-ini", "study s: candidate 3"))
    assert dict(ini["Core"]) == {"Mem\\RehearsalSimilarity": "0.2931", "Kp\\MaxDepth": "4", "Vis\\MinInliers": "17"}


def test_ros_params_are_strings_for_the_rtabmap_node():
    data = yaml.safe_load(render(PARAMS, "ros-params", "study s: candidate 3"))
    assert data == {"/**/rtabmap": {"ros__parameters": {k: str(v).removesuffix(".0") for k, v in PARAMS.items()}}}


def test_launch_args_are_one_roslaunch_argument():
    line = render(PARAMS, "launch-args", "study s\ncandidate 3").splitlines()[-1]
    name, _, value = shlex.split(line)[0].partition(":=")
    assert name == "rtabmap_args"
    assert shlex.split(value) == ["--Kp/MaxDepth", "4", "--Mem/RehearsalSimilarity", "0.2931", "--Vis/MinInliers", "17"]
