"""`simulate`: one candidate's simulated mapping run, in any of the thesis's three setups.

    from slam_runner import simulate
    result = simulate({"Vis/MinInliers": 12}, world="roboticslab", mode="deterministic", odometry="kobuki", seed=1)

Modes (thesis 6.3):
- `replay` (setup 1): one recording of an exploration made with the default parameters (by `make_recording`)
  is re-run through the back-end with the candidate's parameters, as rtabmap-reprocess reprocesses one
  database. `seed` drives only the back-end's own randomness (RANSAC).
- `deterministic` (setup 2): closed loop, the robot's odometry and sensor noise fixed (the same realisation
  for every candidate, as if the world had none of its own randomness); the route depends only on the
  parameters and `seed` (RANSAC). A candidate evaluated twice with the same seed gives the same map.
- `noisy` (setup 3): closed loop with odometry and sensor noise drawn from `seed`: a fresh seed, a new run.

Same (params, world, odometry, mode, seed) ⇒ byte-identical map, in any process.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Literal

from slam_runner.backends.robots import BACKENDS, ROBOT_OF_BACKEND, robot_problem
from slam_runner.runs.gmapping import run_gmapping
from slam_runner.runs.mimic import run_mimic
from slam_runner.runs.recording import Recording
from slam_runner.runs.request import RunRequest
from slam_runner.runs.result import RunResult
from slam_runner.runs.rtabmap import run_real_rtabmap
from slam_runner.runs.setups import Mode, check_mode
from slam_runner.runs.world_cache import time_cap

BackendName = Literal["mimic", "rtabmap", "gmapping"]
RUNS: dict[str, Callable[[RunRequest], RunResult]] = {
    "mimic": run_mimic,
    "rtabmap": run_real_rtabmap,
    "gmapping": run_gmapping,
}


def simulate(
    params: dict[str, float | int | bool],
    *,
    world: str = "roboticslab",
    mode: Mode = "deterministic",
    odometry: str = "gazebo",
    seed: int = 0,
    recording: Recording | None = None,
    time_cap_s: float | None = None,
    backend: BackendName = "mimic",
    recording_seed: int = 0,
    platform: str | None = None,
) -> RunResult:
    """Run one candidate; `params` are RTAB-Map names (any not given keep the demo launch's values).

    `backend="mimic"` is the fast built-in RTAB-Map-like back-end; `backend="rtabmap"` makes the map with real
    RTAB-Map 0.23.8 through the bridge (runs.rtabmap; needs `mogaslam rtabmap install`).
    `backend="gmapping"`: real GMapping on a TurtleBot3's LiDAR (setups 2 and 3; `mogaslam gmapping install`).
    `platform` None: the back-end's robot (ROBOT_OF_BACKEND); one it cannot map with (ROBOTS_OF_BACKEND) is an
    error naming those it can.
    `time_cap_s` None: the world's own cap (a derived building's is longer), else DEFAULT_TIME_CAP_S."""
    started = time.perf_counter()
    time_cap_s = time_cap(world, time_cap_s)
    check_mode(mode)
    if backend not in RUNS:
        raise ValueError(f"unknown backend {backend!r}; expected one of {', '.join(BACKENDS)}")
    problem = robot_problem(backend, platform)
    if problem:
        raise ValueError(f"the {backend} back-end {problem}")
    robot = platform or ROBOT_OF_BACKEND[backend]
    request = RunRequest(
        params, world, mode, odometry, seed, time_cap_s, recording, recording_seed, robot=robot, started=started
    )
    return RUNS[backend](request)
