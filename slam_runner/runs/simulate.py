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
from functools import lru_cache
from pathlib import Path
from typing import Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict

from slam_runner.backends.mimic.backend import RtabmapMimic
from slam_runner.backends.mimic.params import RtabmapParams
from slam_runner.maps.codec import occupancy_from_zlib, pgm_from_zlib, zlib_from_map
from slam_runner.maps.files import map_yaml
from slam_runner.maps.grid import assemble, canvas_half_size, local_grid_counts, local_map_eta
from slam_runner.maps.metrics import MapMetrics, map_metrics
from slam_runner.maps.occupancy import OccupancyMap
from slam_runner.runs.closed_loop import explore
from slam_runner.runs.recording import Frame, Recording
from slam_runner.sensors.features import FeatureBank, build_feature_bank
from slam_runner.sensors.platform import Platform, platform
from slam_runner.sensors.scan import SCAN_BEAMS
from slam_runner.truth.groundtruth import (
    GroundTruth,
    absolute_trajectory_error,
    final_error,
    map_errors,
    source_agreement,
)
from slam_runner.world.model import World, load_world

Mode = Literal["replay", "deterministic", "noisy"]
MODES: tuple[str, ...] = ("replay", "deterministic", "noisy")
Backend = Literal["mimic", "rtabmap"]
BACKENDS: tuple[str, ...] = ("mimic", "rtabmap")
DEFAULT_TIME_CAP_S = 300.0
DETERMINISTIC_PHYSICAL_SEED = 0
ALGORITHM_STREAM = 3


class RunResult(BaseModel):
    """Everything one run produced: the thesis objectives, the map, the ground truth and the paths."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    params: dict[str, float | int | bool]
    world: str
    mode: Mode
    odometry: str
    seed: int
    objectives: dict[str, float]
    metrics: MapMetrics
    ground_truth: GroundTruth
    map_pgm_zlib: str
    """The map_saver PGM, zlib-compressed and base64-encoded (a 400×400 map shrinks to a few kB)."""
    map_yaml: str
    estimated_path: list[tuple[float, float, float]]
    true_path: list[tuple[float, float, float]]
    closures: list[tuple[int, int]]
    """Accepted loop closures as (older node, newer node)."""
    stats: dict[str, float | int | str]
    duration_s: float

    def pgm_bytes(self) -> bytes:
        return pgm_from_zlib(self.map_pgm_zlib)

    def occupancy(self) -> OccupancyMap:
        x, y, yaw = yaml.safe_load(self.map_yaml)["origin"]
        return occupancy_from_zlib(self.map_pgm_zlib, self.metrics.resolution_m, (float(x), float(y), float(yaw)))


@lru_cache(maxsize=8)
def _load(world: str, stamp: float) -> tuple[World, FeatureBank]:
    loaded = load_world(world)
    return loaded, build_feature_bank(loaded)


def world_and_bank(world: str) -> tuple[World, FeatureBank]:
    """A world and its feature bank, cached per process (a file's modification time is part of the key)."""
    path = Path(world)
    return _load(world, path.stat().st_mtime if path.is_file() else 0.0)


def time_cap(world: str, time_cap_s: float | None) -> float:
    """The simulated seconds a run may explore: as asked, else the world's `time_cap_s`, else the default."""
    if time_cap_s is not None:
        return float(time_cap_s)
    return world_and_bank(world)[0].spec.time_cap_s or DEFAULT_TIME_CAP_S


def _backend(params: RtabmapParams, plat: Platform, seed: int) -> RtabmapMimic:
    rng = np.random.default_rng([seed, ALGORITHM_STREAM])
    return RtabmapMimic(params, plat.camera, rng)


@lru_cache(maxsize=8)
def make_recording(
    world: str = "roboticslab", odometry: str = "gazebo", seed: int = 0, time_cap_s: float | None = None
) -> Recording:
    """The setup-1 input: a closed-loop run with the default parameters, its frame stream recorded."""
    time_cap_s = time_cap(world, time_cap_s)
    loaded, bank = world_and_bank(world)
    plat = platform(odometry)
    backend = _backend(RtabmapParams(), plat, seed)
    trace = explore(loaded, plat, bank, backend, seed, time_cap_s)
    return Recording.from_frames(trace.frames, world=world, odometry=odometry, seed=seed)


def simulate(
    params: dict[str, float | int | bool],
    *,
    world: str = "roboticslab",
    mode: Mode = "deterministic",
    odometry: str = "gazebo",
    seed: int = 0,
    recording: Recording | None = None,
    time_cap_s: float | None = None,
    backend: Backend = "mimic",
    recording_seed: int = 0,
) -> RunResult:
    """Run one candidate; `params` are RTAB-Map names (any not given keep the demo launch's values).

    `backend="mimic"` is the fast built-in RTAB-Map-like back-end; `backend="rtabmap"` makes the map with real
    RTAB-Map 0.23.8 through the bridge (slam_runner.runs.rtabmap; needs `mogaslam rtabmap install`).
    `time_cap_s` None: the world's own cap (a derived building's is longer), else DEFAULT_TIME_CAP_S."""
    started = time.perf_counter()
    time_cap_s = time_cap(world, time_cap_s)
    if mode not in MODES:
        raise ValueError(f"unknown mode {mode!r}; expected one of {', '.join(MODES)}")
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; expected one of {', '.join(BACKENDS)}")
    if backend == "rtabmap":
        from slam_runner.runs import rtabmap as real

        if mode == "replay":
            return real.run_replay(
                params, world=world, odometry=odometry, seed=seed, time_cap_s=time_cap_s, recording_seed=recording_seed
            )
        return real.run_closed_loop(params, world=world, mode=mode, odometry=odometry, seed=seed, time_cap_s=time_cap_s)
    rtabmap = RtabmapParams.from_names(params)
    if mode == "replay":
        recording = recording or make_recording(world, odometry, recording_seed, time_cap_s)
        if (recording.world, recording.odometry) != (world, odometry):
            raise ValueError(f"the recording is of {recording.world}/{recording.odometry}, not {world}/{odometry}")
    loaded, bank = world_and_bank(world)
    plat = platform(odometry)
    backend = _backend(rtabmap, plat, seed)
    stats: dict[str, float | int | str] = {}
    if mode == "replay":
        assert recording is not None
        frames: list[Frame] = recording.to_frames()
        for frame in frames:
            backend.process(frame)
        sim_time = frames[-1].t_s if frames else 0.0
        stats["stop_reason"] = "end of recording"
    else:
        physical = DETERMINISTIC_PHYSICAL_SEED if mode == "deterministic" else seed
        trace = explore(loaded, plat, bank, backend, physical, time_cap_s)
        sim_time = trace.sim_time_s
        stats.update(
            stop_reason=trace.stop_reason, goals=trace.goals, blacklisted=trace.blacklisted, collisions=trace.collisions
        )
    return _result(params, world, mode, odometry, seed, loaded, plat, backend, rtabmap, sim_time, stats, started)


def _result(params, world, mode, odometry, seed, loaded, plat, backend, rtabmap, sim_time, stats, started):
    """Maps, metrics and ground truth of a finished back-end."""
    bearings = plat.camera.beam_bearings(SCAN_BEAMS)
    estimated = backend.poses
    truth = np.array([n.truth for n in backend.nodes]).reshape(-1, 3)
    scans = [n.ranges for n in backend.nodes]
    half = canvas_half_size(estimated, truth)
    estimated_map = assemble(estimated, scans, bearings, rtabmap.grid_cell_size, half)
    reference_map = assemble(truth, scans, bearings, rtabmap.grid_cell_size, half, reuse=mode == "replay")
    metrics = map_metrics(estimated_map)
    points = plat.camera.width_px / SCAN_BEAMS  # the full scan's points per beam of the thinned one
    ate, ate_aligned = absolute_trajectory_error(estimated, truth)
    attempts = backend.stats.attempts
    accepted = [a for a in attempts if a.accepted]
    ground_truth = GroundTruth(
        ate_m=ate,
        ate_aligned_m=ate_aligned,
        final_error_m=final_error(estimated, truth),
        **map_errors(estimated_map, reference_map, loaded),
        closures_accepted=len(accepted),
        closures_rejected=len(attempts) - len(accepted),
        closures_wrong=sum(a.wrong for a in accepted),
        exploration_time_s=sim_time,
        source_map=source_agreement(estimated_map, loaded, estimated, truth),
    )
    stats.update(
        frames=backend.stats.frames,
        nodes=len(backend.nodes),
        rehearsal_merged=backend.stats.rehearsal_merged,
        small_displacement_dropped=backend.stats.small_displacement_dropped,
        bad_signatures=backend.stats.bad_signatures,
        words_per_frame=backend.stats.keypoints / max(backend.stats.frames, 1),
        inliers_per_closure=float(np.median([a.inliers for a in accepted])) if accepted else 0.0,
        proximity_accepted=sum(a.kind == "proximity" for a in accepted),
        global_accepted=sum(a.kind == "global" for a in accepted),
        registrations_failed=sum(not a.registered for a in attempts),
        rejected_by_optimizer=sum(a.registered and not a.accepted for a in attempts),
    )
    return RunResult(
        params=params,
        world=world,
        mode=mode,
        odometry=odometry,
        seed=seed,
        objectives={
            **metrics.objectives(),
            "eta": local_map_eta([local_grid_counts(bearings, r, rtabmap.grid_cell_size, points) for r in scans]),
        },
        metrics=metrics,
        ground_truth=ground_truth,
        map_pgm_zlib=zlib_from_map(estimated_map),
        map_yaml=map_yaml(estimated_map, "map.pgm"),
        estimated_path=[tuple(map(float, p)) for p in estimated],
        true_path=[tuple(map(float, p)) for p in truth],
        closures=[(a.source, a.to) for a in accepted],
        stats=stats,
        duration_s=time.perf_counter() - started,
    )
