"""Evaluate one candidate: a mapping run (simulated here; real RTAB-Map runs plug in as worker runners) and the
map-quality metrics of the map it saves. Knows nothing of queues or studies."""

from slam_runner.maps.metrics import OBJECTIVES, MapMetrics, map_metrics
from slam_runner.runs.mimic import make_recording
from slam_runner.runs.recording import Recording
from slam_runner.runs.result import RunResult
from slam_runner.runs.setups import DETERMINISTIC_PHYSICAL_SEED, MODES
from slam_runner.runs.simulate import simulate
from slam_runner.truth.measures import TRUTH_MEASURES, TRUTH_RUNNERS, missing_need, run_measures

__all__ = [
    "DETERMINISTIC_PHYSICAL_SEED",
    "MODES",
    "OBJECTIVES",
    "TRUTH_MEASURES",
    "TRUTH_RUNNERS",
    "MapMetrics",
    "Recording",
    "RunResult",
    "make_recording",
    "map_metrics",
    "missing_need",
    "run_measures",
    "simulate",
]
