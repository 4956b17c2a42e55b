"""Evaluate one candidate: a mapping run (the mimic or real RTAB-Map making the map of a simulated robot's
exploration) and the quality of the map it saves. Knows nothing of queues or studies.

This is the package's public face: tables and measures load with it; the simulator itself (numba kernels, the
pose graph, OpenCV) loads only when a run is asked for, so the API, which reads the tables, never loads it.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from slam_runner.backends.gmapping.params import GMAPPING_NAMES as GMAPPING_PARAMETERS
from slam_runner.backends.gmapping.params import launch_file_values as gmapping_launch_values
from slam_runner.backends.launch import NAME_PATTERN as RTABMAP_NAME_PATTERN
from slam_runner.backends.launch import rtabmap_text
from slam_runner.backends.mimic.params import NAMES as MIMIC_PARAMETERS
from slam_runner.backends.robots import ROBOT_OF_BACKEND, ROBOTS_OF_BACKEND, robot_problem
from slam_runner.maps.metrics import OBJECTIVES, MapMetrics, map_metrics
from slam_runner.runs.setups import DETERMINISTIC_PHYSICAL_SEED, MODES
from slam_runner.truth.measures import TRUTH_MEASURES, TRUTH_RUNNERS, missing_need, run_measures

if TYPE_CHECKING:
    from slam_runner.runs.mimic import make_recording
    from slam_runner.runs.recording import Recording
    from slam_runner.runs.result import RunResult
    from slam_runner.runs.simulate import simulate

_RUNS = {
    "simulate": "slam_runner.runs.simulate",
    "make_recording": "slam_runner.runs.mimic",
    "RunResult": "slam_runner.runs.result",
    "Recording": "slam_runner.runs.recording",
}


def __getattr__(name: str) -> object:
    """`simulate`, `make_recording`, `RunResult`, `Recording`: imported on first use."""
    if name in _RUNS:
        return getattr(importlib.import_module(_RUNS[name]), name)
    raise AttributeError(f"module 'slam_runner' has no attribute {name!r}")


__all__ = [
    "DETERMINISTIC_PHYSICAL_SEED",
    "GMAPPING_PARAMETERS",
    "MIMIC_PARAMETERS",
    "MODES",
    "OBJECTIVES",
    "ROBOTS_OF_BACKEND",
    "ROBOT_OF_BACKEND",
    "RTABMAP_NAME_PATTERN",
    "TRUTH_MEASURES",
    "TRUTH_RUNNERS",
    "MapMetrics",
    "Recording",
    "RunResult",
    "gmapping_launch_values",
    "make_recording",
    "map_metrics",
    "missing_need",
    "robot_problem",
    "rtabmap_text",
    "run_measures",
    "simulate",
]
