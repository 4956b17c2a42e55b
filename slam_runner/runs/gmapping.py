"""One mapping run with real GMapping making the map, on a TurtleBot3 with its LDS-01 LiDAR (setups 2 and 3).

Setup 1 is not offered: the thesis's replay reprocesses one recorded database with each candidate's parameters,
and GMapping has no such tool (a replay of recorded scans would be a different experiment: say so rather than
pretend). GMapping's own randomness (its particle filter's sampling, drand48) is seeded with the run's seed.
"""

from __future__ import annotations

import time

from slam_runner.backends.gmapping.backend import GmappingBackend
from slam_runner.backends.gmapping.bridge import GmappingBridge
from slam_runner.backends.gmapping.locate import GmappingInstall, require_gmapping
from slam_runner.backends.gmapping.params import WRAPPER_PARAMETERS, gmapping_parameters
from slam_runner.runs.closed_loop import explore
from slam_runner.runs.recording import Recording
from slam_runner.runs.result import RunResult, run_result
from slam_runner.runs.setups import Mode, physical_seed
from slam_runner.runs.world_cache import world_and_bank
from slam_runner.sensors.platform import platform

BRIDGE_TIMEOUT_S = 120.0


def run_gmapping(
    params: dict[str, float | int | bool],
    *,
    world: str,
    mode: Mode,
    odometry: str,
    seed: int,
    time_cap_s: float,
    recording: Recording | None = None,
    recording_seed: int = 0,
    robot: str = "turtlebot3",
    started: float | None = None,
    install: GmappingInstall | None = None,
) -> RunResult:
    """One candidate's closed-loop run with real GMapping; the same RunResult as every back-end's."""
    started = time.perf_counter() if started is None else started
    if mode == "replay":
        raise ValueError("GMapping runs in setups 2 and 3 only: setup 1 reprocesses a database, a tool GMapping lacks")
    if recording is not None:
        raise ValueError("GMapping explores itself: it takes no recording")
    plat = platform(odometry, robot)
    if plat.lidar is None:
        raise ValueError(f"GMapping needs a LiDAR: the {robot} has none (use the turtlebot3)")
    install = install or require_gmapping()
    values = gmapping_parameters(params, plat.lidar.range_max_m)
    loaded, bank = world_and_bank(world)
    lidar = plat.lidar
    with GmappingBridge(install, timeout_s=BRIDGE_TIMEOUT_S) as bridge:
        bridge.init(
            {k: v for k, v in values.items() if k not in WRAPPER_PARAMETERS},
            seed=seed, beams=lidar.beams, angle_increment=lidar.increment_rad, range_max_m=lidar.range_max_m,
        )  # fmt: skip
        backend = GmappingBackend(bridge, lidar, values["map_update_interval"])
        trace = explore(loaded, plat, bank, backend, physical_seed(mode, seed), time_cap_s)
        outcome = backend.finish()
    stats = {
        "stop_reason": trace.stop_reason,
        "goals": trace.goals,
        "blacklisted": trace.blacklisted,
        "collisions": trace.collisions,
        "platform": robot,
    }
    return run_result(
        outcome, params=params, world=world, loaded=loaded, mode=mode, odometry=odometry, seed=seed,
        sim_time_s=trace.sim_time_s, stats=stats, started=started,
    )  # fmt: skip
