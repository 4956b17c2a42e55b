"""One mapping run with real RTAB-Map 0.23.8 making the map, in any of the thesis's three setups.

- Setups 2 and 3 (`deterministic`, `noisy`): the closed loop of slam_runner.runs.closed_loop with the bridge as its
  back-end. Every 1 Hz keyframe (rendered RGB-D, the scan, wheel odometry) goes to `Rtabmap::process`; the
  robot plans on the grid RTAB-Map answers with, so the parameters change the route as in the thesis.
- Setup 1 (`replay`): a database recorded once with the default parameters (the closed loop with
  `bridge/database` set, cached per world/odometry/seed/time cap), then per candidate the thesis's own command
  `rtabmap-reprocess -g2 --Name value ... in.db out.db` for the map the objectives come from, and
  `rtabmap-export --map --poses` of out.db for the map's origin and the optimised poses ground truth needs.

η is the thesis's: the mean over the run's local grids (RTAB-Map's own, as the bridge received them) of
obstacle / all cells. In setup 1 the thesis had none (reprocess printed no log); here it is the same mean over
the recording's local grids of the nodes the candidate's reprocessed graph kept.
"""

from __future__ import annotations

import fcntl
import json
import re
import tempfile
import time
from pathlib import Path

import numpy as np

from slam_runner.backends.rtabmap.backend import STAMP_EPOCH_S, NodeFrame, RtabmapBackend
from slam_runner.backends.rtabmap.bridge import Bridge, FinishReply, LoopLink
from slam_runner.backends.rtabmap.locate import RTABMAP_VERSION, RtabmapInstall, mogaslam_home, require_rtabmap
from slam_runner.backends.rtabmap.params import DEMO_TURTLEBOT_MAPPING, bridge_parameters, check_names, rtabmap_text
from slam_runner.maps.codec import zlib_from_map, zlib_from_pgm
from slam_runner.maps.files import map_yaml, read_map_yaml, read_rtabmap_g2_pgm, write_map
from slam_runner.maps.grid import local_map_eta
from slam_runner.maps.metrics import map_metrics
from slam_runner.maps.occupancy import OccupancyMap, on_canvas
from slam_runner.process import RunFailed, check, run, tail
from slam_runner.runs.closed_loop import Trace, explore
from slam_runner.runs.simulate import DETERMINISTIC_PHYSICAL_SEED, RunResult, world_and_bank
from slam_runner.se2 import between, wrap
from slam_runner.sensors.platform import platform
from slam_runner.truth.groundtruth import (
    GroundTruth,
    absolute_trajectory_error,
    final_error,
    map_errors,
    source_agreement,
)
from slam_runner.world.model import World

CLOSURE_KINDS = {1: "global", 2: "proximity", 3: "proximity_time"}
CLOSURE_TOTAL = re.compile(r"Total loop closures = (\d+)")
WRONG_CLOSURE_M, WRONG_CLOSURE_RAD = 0.2, np.radians(5)
RECORDING_FORMAT = 3  # bump when what a recording holds changes: old ones are then made anew
TOOL_TIMEOUT_S = 600.0


def _closed_loop(
    params: dict[str, float | int | bool],
    world: str,
    mode: str,
    odometry: str,
    seed: int,
    time_cap_s: float,
    install: RtabmapInstall,
    database: Path | None,
    out_dir: Path,
    timeout_s: float,
) -> tuple[World, RtabmapBackend, Trace, FinishReply, dict[int, NodeFrame]]:
    """Explore with the bridge as back-end (writing `database` if given); the maps land in `out_dir`."""
    loaded, bank = world_and_bank(world)
    plat = platform(odometry)
    physical = DETERMINISTIC_PHYSICAL_SEED if mode == "deterministic" else seed
    with Bridge(install, timeout_s=timeout_s) as bridge:
        bridge.init(bridge_parameters(params), database)
        backend = RtabmapBackend(bridge, plat.camera)
        trace = explore(loaded, plat, bank, backend, physical, time_cap_s)
        frames = backend.frames_by_id()
        final = bridge.finish({i: f.truth for i, f in frames.items()}, out_dir)
    return loaded, backend, trace, final, frames


def run_closed_loop(
    params: dict[str, float | int | bool],
    *,
    world: str,
    mode: str,
    odometry: str,
    seed: int,
    time_cap_s: float,
    install: RtabmapInstall | None = None,
    bridge_timeout_s: float = 120.0,
) -> RunResult:
    """Setups 2 and 3 with real RTAB-Map; the same RunResult as the mimic's."""
    started = time.perf_counter()
    install = install or require_rtabmap()
    check_names(params, install)
    with tempfile.TemporaryDirectory(prefix="mogaslam-rtabmap-") as tmp:
        out = Path(tmp)
        loaded, backend, trace, final, frames = _closed_loop(
            params, world, mode, odometry, seed, time_cap_s, install, None, out, bridge_timeout_s
        )
        estimated_map = read_map_yaml(out / "map.yaml")
        reference_map = read_map_yaml(out / "reference.yaml")
        rtabmap_pgm = (out / "map.pgm").read_bytes()  # RTAB-Map's own file, its header naming the bridge's RTAB-Map
    stats = {
        "stop_reason": trace.stop_reason,
        "goals": trace.goals,
        "blacklisted": trace.blacklisted,
        "collisions": trace.collisions,
        **_frame_statistics(backend.frame_stats),
    }
    return _result(
        params, world, mode, odometry, seed, loaded, estimated_map, reference_map, final.poses, final.links, frames,
        trace.sim_time_s, stats, started, pgm=rtabmap_pgm,
    )  # fmt: skip


# --- setup 1 -------------------------------------------------------------------------------------------------


def recording_database(world: str, odometry: str, seed: int, time_cap_s: float, install: RtabmapInstall) -> Path:
    """The setup-1 database: a closed-loop run with the default parameters, recorded once per machine and cached
    (a file lock: two workers on one machine record it once). Beside it, a JSON of every node's stamp, true pose
    and local-grid cell counts (ground truth by stamp), and the reference map of its local grids at true poses."""
    key = f"{Path(world).stem}-{odometry}-s{seed}-t{time_cap_s:g}-f{RECORDING_FORMAT}"
    folder = mogaslam_home() / "recordings" / f"rtabmap-{RTABMAP_VERSION}"
    database = folder / f"{key}.db"
    if database.is_file():
        return database
    folder.mkdir(parents=True, exist_ok=True)
    with (folder / f"{key}.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not database.is_file():  # nobody recorded it while we waited
            _record(world, odometry, seed, time_cap_s, install, folder, key)
    return database


def _record(
    world: str, odometry: str, seed: int, time_cap_s: float, install: RtabmapInstall, folder: Path, key: str
) -> None:
    with tempfile.TemporaryDirectory(prefix="mogaslam-record-", dir=folder) as tmp:
        partial = Path(tmp) / "recording.db"
        _, _, _, _, frames = _closed_loop(
            {}, world, "noisy", odometry, seed, time_cap_s, install, partial, Path(tmp), TOOL_TIMEOUT_S
        )
        nodes = [_node_json(f) for f in frames.values()]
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


def reprocess_argv(install: RtabmapInstall, params: dict, database: Path, output: Path) -> list[str]:
    """The thesis's command: `rtabmap-reprocess -g2 --Name value ... in.db out.db` (values after `--Name`, so a
    value can never be read as an option; names are validated RTAB-Map names)."""
    argv = [str(install.binary("rtabmap-reprocess")), "-g2"]
    for name in sorted(params):
        argv += [f"--{name}", rtabmap_text(params[name])]
    return [*argv, str(database), str(output)]


def run_replay(
    params: dict[str, float | int | bool],
    *,
    world: str,
    odometry: str,
    seed: int,
    time_cap_s: float,
    recording_seed: int = 0,
    install: RtabmapInstall | None = None,
) -> RunResult:
    """Setup 1 with the real `rtabmap-reprocess` on the recorded database."""
    started = time.perf_counter()
    install = install or require_rtabmap()
    check_names(params, install)
    database = recording_database(world, odometry, recording_seed, time_cap_s, install)
    recorded = json.loads(database.with_suffix(".json").read_text())
    by_stamp = {round(n["stamp"], 3): n for n in recorded["nodes"]}
    with tempfile.TemporaryDirectory(prefix="mogaslam-reprocess-") as tmp:
        out = Path(tmp)
        output_db = out / "output.db"
        argv = reprocess_argv(install, params, database, output_db)
        done = run(argv, timeout_s=TOOL_TIMEOUT_S, cwd=out, env=install.env())
        check(done, "rtabmap-reprocess")
        g2 = out / "output_map.pgm"
        if not g2.is_file():
            raise RunFailed(f"rtabmap-reprocess -g2 wrote no {g2.name}; output: {tail(done.stdout + done.stderr)}")
        thesis_map = read_rtabmap_g2_pgm(g2, float(DEMO_TURTLEBOT_MAPPING["Grid/CellSize"]))
        export = [
            str(install.binary("rtabmap-export")), "--map", "--poses", "--poses_format", "11",
            "--output_dir", str(out), "--output", "export", str(output_db),
        ]  # fmt: skip
        exported = run(export, timeout_s=TOOL_TIMEOUT_S, cwd=out, env=install.env())
        check(exported, "rtabmap-export")
        if not (out / "export.yaml").is_file():
            raise RunFailed(f"rtabmap-export --map wrote no export.yaml; output: {tail(exported.stdout)}")
        estimated_map = read_map_yaml(out / "export.yaml")
        poses, stamps = _read_poses_format_11(out / "export_poses.txt")
    frames = {}
    for node, stamp in stamps.items():
        known = by_stamp.get(round(stamp, 3))
        if known is not None:
            grid = tuple(known["local_grid"]) if known["local_grid"] else None
            truth = np.array(known["truth"])
            frames[node] = NodeFrame(node, stamp - STAMP_EPOCH_S, np.zeros(3), truth, np.zeros(0), grid)
    loaded = world_and_bank(world)[0]
    reference_map = read_map_yaml(database.with_name(database.stem + "-reference.yaml"))
    total = CLOSURE_TOTAL.search(done.stdout)
    stats = {
        "stop_reason": "end of recording",
        "recording": database.name,
        "map_from": "rtabmap-reprocess -g2",
        "closures_from": "rtabmap-reprocess's total (links not read back: wrong closures are not judged in setup 1)",
        "reprocess_closures": int(total.group(1)) if total else 0,
    }
    result = _result(
        params, world, "replay", odometry, seed, loaded, estimated_map, reference_map, poses, [], frames,
        max((f.t_s for f in frames.values()), default=0.0), stats, started, objective_map=thesis_map,
    )  # fmt: skip
    return result


def _read_poses_format_11(path: Path) -> tuple[dict[int, np.ndarray], dict[int, float]]:
    """rtabmap-export's format 11: `stamp x y z qx qy qz qw id` per line (after a '#' header)."""
    poses, stamps = {}, {}
    if not path.is_file():
        raise RunFailed(f"rtabmap-export --poses wrote no {path.name}")
    for line in path.read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        stamp, x, y, _z, qx, qy, qz, qw, node = (float(v) for v in line.split()[:9])
        yaw = np.arctan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
        poses[int(node)] = np.array([x, y, yaw])
        stamps[int(node)] = stamp
    return poses, stamps


# --- results ---------------------------------------------------------------------------------------------------


def _frame_statistics(per_frame: list[dict[str, float]]) -> dict[str, float | int]:
    """What RTAB-Map logged per frame, summarised: words per frame, inliers of accepted closures."""
    words = [s["Keypoint/Current_frame/words"] for s in per_frame if s.get("Keypoint/Current_frame/words", 0) > 0]
    accepted = [s for s in per_frame if s.get("Loop/Id/", 0) > 0]
    inliers = [s["Loop/Visual_inliers/"] for s in accepted if s.get("Loop/Visual_inliers/", 0) > 0]
    return {
        "words_per_frame": float(np.mean(words)) if words else 0.0,
        "dictionary_size": int(per_frame[-1].get("Keypoint/Dictionary_size/words", 0)) if per_frame else 0,
        "inliers_per_closure": float(np.median(inliers)) if inliers else 0.0,
        "rejected_hypotheses": int(sum(s.get("Loop/RejectedHypothesis/", 0) for s in per_frame)),
        "rehearsal_merged": int(sum(s.get("Memory/Rehearsal_merged/", 0) > 0 for s in per_frame)),
        "rtabmap_ms_per_frame": float(np.mean([s.get("Timing/Total/ms", 0.0) for s in per_frame] or [0.0])),
    }


def _is_wrong(link: LoopLink, frames: dict[int, NodeFrame]) -> bool:
    a, b = frames.get(link.source), frames.get(link.target)
    if a is None or b is None:
        return False
    true = between(a.truth, b.truth)
    error = link.transform - true
    return bool(np.hypot(error[0], error[1]) > WRONG_CLOSURE_M or abs(wrap(error[2])) > WRONG_CLOSURE_RAD)


def _result(
    params, world, mode, odometry, seed, loaded, estimated_map: OccupancyMap, reference_map: OccupancyMap,
    poses: dict[int, np.ndarray], links: list[LoopLink], frames: dict[int, NodeFrame], sim_time: float,
    stats: dict, started: float, objective_map: OccupancyMap | None = None, pgm: bytes | None = None,
) -> RunResult:  # fmt: skip
    ids = [i for i in sorted(poses) if i in frames]
    index = {node: k for k, node in enumerate(ids)}  # closures are reported as positions on the path
    estimated = np.array([poses[i] for i in ids]).reshape(-1, 3)
    truth = np.array([frames[i].truth for i in ids]).reshape(-1, 3)
    objective_map = objective_map or estimated_map
    metrics = map_metrics(objective_map)
    ate, ate_aligned = absolute_trajectory_error(estimated, truth)
    closures = [link for link in links if link.kind in CLOSURE_KINDS]
    ground_truth = GroundTruth(
        ate_m=ate,
        ate_aligned_m=ate_aligned,
        final_error_m=final_error(estimated, truth),
        **map_errors(estimated_map, on_canvas(reference_map, estimated_map), loaded),
        closures_accepted=len(closures) or int(stats.get("reprocess_closures", 0)),
        closures_rejected=int(stats.get("rejected_hypotheses", 0)),
        closures_wrong=sum(_is_wrong(link, frames) for link in closures),
        exploration_time_s=sim_time,
        source_map=source_agreement(estimated_map, loaded, estimated, truth),
    )
    grids = [frames[i].local_grid for i in ids if frames[i].local_grid is not None]
    stats.update(
        backend=f"rtabmap {RTABMAP_VERSION}",
        nodes=len(ids),
        global_accepted=sum(link.kind == 1 for link in closures),
        proximity_accepted=sum(link.kind in (2, 3) for link in closures),
    )
    return RunResult(
        params=params,
        world=world,
        mode=mode,
        odometry=odometry,
        seed=seed,
        objectives={**metrics.objectives(), "eta": local_map_eta([(o, e + g) for o, e, g in grids])},
        metrics=metrics,
        ground_truth=ground_truth,
        map_pgm_zlib=zlib_from_pgm(pgm) if pgm is not None else zlib_from_map(objective_map),
        map_yaml=map_yaml(objective_map, "map.pgm"),
        estimated_path=[tuple(map(float, p)) for p in estimated],
        true_path=[tuple(map(float, p)) for p in truth],
        closures=[(index[c.target], index[c.source]) for c in closures if {c.target, c.source} <= set(index)],
        stats=stats,
        duration_s=time.perf_counter() - started,
    )
