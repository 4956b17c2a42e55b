"""One mapping run with real GMapping making the map, on a TurtleBot3 with its LDS-01 LiDAR (setups 2 and 3).

Setup 1 is not offered: the thesis's replay reprocesses one recorded database with each candidate's parameters,
and GMapping has no such tool (a replay of recorded scans would be a different experiment: say so rather than
pretend). GMapping's own randomness (its particle filter's sampling, drand48) is seeded with the run's seed.
"""

from __future__ import annotations

from slam_runner.backends.gmapping.backend import GmappingBackend
from slam_runner.backends.gmapping.bridge import GmappingBridge
from slam_runner.backends.gmapping.locate import GmappingInstall, require_gmapping
from slam_runner.backends.gmapping.params import WRAPPER_PARAMETERS, gmapping_parameters
from slam_runner.runs.closed_loop import explore
from slam_runner.runs.request import RunRequest
from slam_runner.runs.result import RunResult, run_result
from slam_runner.runs.world_cache import world_and_bank

BRIDGE_TIMEOUT_S = 120.0


def run_gmapping(request: RunRequest, install: GmappingInstall | None = None) -> RunResult:
    """One candidate's closed-loop run with real GMapping; the same RunResult as every back-end's."""
    if request.mode == "replay":
        raise ValueError("GMapping runs in setups 2 and 3 only: setup 1 reprocesses a database, a tool GMapping lacks")
    if request.recording is not None:
        raise ValueError("GMapping explores itself: it takes no recording")
    plat = request.platform
    lidar = plat.lidar
    if lidar is None:
        raise ValueError(f"GMapping needs a LiDAR: the {request.robot} has none (use the turtlebot3)")
    install = install or require_gmapping()
    values = gmapping_parameters(request.params, lidar.range_max_m)
    loaded, bank = world_and_bank(request.world)
    with GmappingBridge(install, timeout_s=BRIDGE_TIMEOUT_S) as bridge:
        bridge.init(
            {k: v for k, v in values.items() if k not in WRAPPER_PARAMETERS},
            seed=request.seed, beams=lidar.beams, angle_increment=lidar.increment_rad, range_max_m=lidar.range_max_m,
        )  # fmt: skip
        backend = GmappingBackend(bridge, lidar, values["map_update_interval"])
        trace = explore(loaded, plat, bank, backend, request.physical_seed, request.time_cap_s)
        outcome = backend.finish()
    stats = {**trace.summary(), "platform": request.robot}
    return run_result(outcome, request, loaded=loaded, sim_time_s=trace.sim_time_s, stats=stats)
