"""One mapping run with real RTAB-Map 0.23.8 making the map, in any of the thesis's three setups.

- Setups 2 and 3 (`deterministic`, `noisy`): the closed loop of slam_runner.runs.closed_loop with the bridge as its
  back-end. Every 1 Hz keyframe (rendered RGB-D, the scan, wheel odometry) goes to `Rtabmap::process`; the
  robot plans on the grid RTAB-Map answers with, so the parameters change the route as in the thesis.
- Setup 1 (`replay`): a database recorded once with the default parameters (the closed loop with
  `bridge/database` set, cached per world/odometry/seed/time cap), then per candidate the thesis's own command
  `rtabmap-reprocess -g2 --Name value ... in.db out.db` (with `-db`: the map saved in out.db, with its origin,
  rather than a PGM without one); the map the objectives and ground truth come from and the optimised poses
  are read from out.db (backends.rtabmap.database).

η is the thesis's: the mean over the run's local grids (RTAB-Map's own, as the bridge received them) of
obstacle / all cells. In setup 1 the thesis had none (reprocess printed no log); here it is the same mean over
the recording's local grids of the nodes the candidate's reprocessed graph kept.
"""

from __future__ import annotations

import dataclasses
import fcntl
import json
import re
import tempfile
from pathlib import Path

import numpy as np

from slam_runner.backends.base import BackendResult
from slam_runner.backends.bridge_pool import BridgePool
from slam_runner.backends.robots import ROBOT_OF_BACKEND
from slam_runner.backends.rtabmap.backend import (
    STAMP_EPOCH_S,
    NodeFrame,
    RtabmapBackend,
    RtabmapLidarBackend,
    rtabmap_result,
)
from slam_runner.backends.rtabmap.bridge import Bridge
from slam_runner.backends.rtabmap.database import read_saved_graph
from slam_runner.backends.rtabmap.locate import RTABMAP_VERSION, RtabmapInstall, mogaslam_home, require_rtabmap
from slam_runner.backends.rtabmap.params import bridge_parameters, check_names
from slam_runner.backends.rtabmap.tools import RtabmapTools, reprocess
from slam_runner.maps.files import read_map_yaml, write_map
from slam_runner.runs.closed_loop import Trace, explore
from slam_runner.runs.request import RunRequest
from slam_runner.runs.result import RunResult, run_result
from slam_runner.runs.rtabmap_timings import closed_loop_timings
from slam_runner.runs.setups import physical_seed
from slam_runner.runs.world_cache import world_and_bank
from slam_runner.sensors.platform import Platform, platform

CLOSURE_TOTAL = re.compile(r"Total loop closures = (\d+)")
RECORDING_FORMAT = 4  # bump when what a recording holds changes (4: the kd-tree vocabulary): old ones are made anew
TOOL_TIMEOUT_S = 600.0
RTABMAP_DETECTION_HZ = 1.0
BRIDGES = BridgePool()
"""This process's idle bridge, kept for its next run (a worker's runs follow one another)."""


def _explore(
    params: dict[str, float | int | bool],
    world: str,
    mode: str,
    odometry: str,
    seed: int,
    time_cap_s: float,
    install: RtabmapInstall,
    timeout_s: float,
    *,
    robot: str = "turtlebot2",
    database: Path | None = None,
    maps_dir: Path | None = None,
) -> tuple[Trace, RtabmapBackend, BackendResult]:
    """Explore with the bridge as back-end (writing `database` if given, its maps into `maps_dir` if given)."""
    loaded, bank = world_and_bank(world)
    plat = rtabmap_platform(odometry, robot)
    with BRIDGES.session(install, lambda: Bridge(install, sessions=True), timeout_s) as bridge:
        bridge.init(bridge_parameters(params, robot), database)
        if plat.lidar is not None:
            backend: RtabmapBackend = RtabmapLidarBackend(bridge, plat.lidar, maps_dir)
        else:
            backend = RtabmapBackend(bridge, plat.require_camera("RTAB-Map's TurtleBot2 launch"), maps_dir)
        trace = explore(loaded, plat, bank, backend, physical_seed(mode, seed), time_cap_s)
        outcome = backend.finish()
    return trace, backend, outcome


def rtabmap_platform(odometry: str, robot: str) -> Platform:
    """The robot as RTAB-Map sees it: one frame a second (Rtabmap/DetectionRate, 1 Hz), also from a LiDAR that
    scans at 5 Hz (rtabmap_slam's node processes the latest scan once a second)."""
    plat = platform(odometry, robot)
    return dataclasses.replace(plat, keyframe_hz=RTABMAP_DETECTION_HZ)


def run_real_rtabmap(request: RunRequest, install: RtabmapInstall | None = None) -> RunResult:
    """One candidate's run with real RTAB-Map in any setup (setup 1 replays its own database, never a recording
    of the mimic's frames)."""
    if request.recording is not None:
        raise ValueError("real RTAB-Map replays its own database (recording_seed), not a mimic's recording")
    install = install or require_rtabmap()
    check_names(request.params, install)
    return run_replay(request, install) if request.mode == "replay" else run_closed_loop(request, install)


def run_closed_loop(request: RunRequest, install: RtabmapInstall, bridge_timeout_s: float = 120.0) -> RunResult:
    """Setups 2 and 3 with real RTAB-Map; the same RunResult as the mimic's."""
    r = request
    trace, backend, outcome = _explore(
        r.params, r.world, r.mode, r.odometry, r.seed, r.time_cap_s, install, bridge_timeout_s, robot=r.robot
    )
    loaded = world_and_bank(r.world)[0]
    timings = closed_loop_timings(trace, backend)
    return run_result(
        outcome, request, loaded=loaded, sim_time_s=trace.sim_time_s, stats=trace.summary(), timings=timings
    )


# --- setup 1 -------------------------------------------------------------------------------------------------


def recording_database(
    world: str, odometry: str, seed: int, time_cap_s: float, install: RtabmapInstall, robot: str = "turtlebot2"
) -> Path:
    """The setup-1 database: a closed-loop run with the default parameters, recorded once per machine and cached
    (a file lock: two workers on one machine record it once). Beside it, a JSON of every node's stamp, true pose
    and local-grid cell counts (ground truth by stamp), and the reference map of its local grids at true poses."""
    on = "" if robot == ROBOT_OF_BACKEND["rtabmap"] else f"-{robot}"
    key = f"{Path(world).stem}{on}-{odometry}-s{seed}-t{time_cap_s:g}-f{RECORDING_FORMAT}"
    folder = mogaslam_home() / "recordings" / f"rtabmap-{RTABMAP_VERSION}"
    database = folder / f"{key}.db"
    if database.is_file():
        return database
    folder.mkdir(parents=True, exist_ok=True)
    with (folder / f"{key}.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not database.is_file():  # nobody recorded it while we waited
            _record(world, odometry, seed, time_cap_s, install, folder, key, robot)
    return database


def _record(
    world: str, odometry: str, seed: int, time_cap_s: float, install: RtabmapInstall, folder: Path, key: str, robot: str
) -> None:
    with tempfile.TemporaryDirectory(prefix="mogaslam-record-", dir=folder) as tmp:
        partial = Path(tmp) / "recording.db"
        _, backend, _ = _explore(
            {},
            world,
            "noisy",
            odometry,
            seed,
            time_cap_s,
            install,
            TOOL_TIMEOUT_S,
            robot=robot,
            database=partial,
            maps_dir=Path(tmp),
        )
        nodes = [_node_json(f) for f in backend.frames_by_id().values()]
        sidecar = {"world": world, "odometry": odometry, "nodes": nodes}
        (Path(tmp) / "recording.json").write_text(json.dumps(sidecar))
        write_map(read_map_yaml(Path(tmp) / "reference.yaml"), folder, stem=f"{key}-reference")
        (Path(tmp) / "recording.json").rename(folder / f"{key}.json")
        partial.rename(folder / f"{key}.db")  # the database last: its presence means the recording is complete


def _node_json(frame: NodeFrame) -> dict:
    return {
        "id": frame.id,
        "stamp": STAMP_EPOCH_S + frame.t_s,
        "truth": [float(v) for v in frame.truth],
        "local_grid": list(frame.local_grid) if frame.local_grid else None,
    }


def installed_tools(install: RtabmapInstall) -> RtabmapTools:
    """The installed RTAB-Map's reprocess and export tools."""
    return RtabmapTools(
        str(install.binary("rtabmap-reprocess")), str(install.binary("rtabmap-export")), install.env(), TOOL_TIMEOUT_S
    )


def run_replay(request: RunRequest, install: RtabmapInstall) -> RunResult:
    """Setup 1 with the real `rtabmap-reprocess` on the recorded database."""
    world, odometry, params = request.world, request.odometry, request.params
    database = recording_database(world, odometry, request.recording_seed, request.time_cap_s, install, request.robot)
    recorded = json.loads(database.with_suffix(".json").read_text())
    by_stamp = {round(n["stamp"], 3): n for n in recorded["nodes"]}
    tools = installed_tools(install)
    with tempfile.TemporaryDirectory(prefix="mogaslam-reprocess-") as tmp:
        out = Path(tmp)
        log = reprocess(tools, params, database, out, g2=True, into_database=True)
        saved = read_saved_graph(out / "output.db")
    frames = {}
    for node, stamp in saved.stamps.items():
        known = by_stamp.get(round(stamp, 3))
        if node in saved.poses and known is not None:
            grid = tuple(known["local_grid"]) if known["local_grid"] else None
            truth = np.array(known["truth"])
            frames[node] = NodeFrame(node, stamp - STAMP_EPOCH_S, np.zeros(3), truth, np.zeros(0), grid)
    loaded = world_and_bank(world)[0]
    reference_map = read_map_yaml(database.with_name(database.stem + "-reference.yaml"))
    total = CLOSURE_TOTAL.search(log)
    stats = {
        "stop_reason": "end of recording",
        "recording": database.name,
        "map_from": "rtabmap-reprocess -g2 -db",
        "closures_from": "rtabmap-reprocess's total (links not read back: wrong closures are not judged in setup 1)",
    }
    closures = int(total.group(1)) if total else 0
    stats["reprocess_closures"] = closures
    outcome = rtabmap_result(saved.poses, [], frames, saved.occupancy, reference_map, {}, closure_total=closures)
    sim_time = max((f.t_s for f in frames.values()), default=0.0)
    return run_result(outcome, request, loaded=loaded, sim_time_s=sim_time, stats=stats)
