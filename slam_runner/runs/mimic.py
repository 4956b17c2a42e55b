"""Runs with the built-in mimic as the back-end: the closed loop of setups 2 and 3, the replay of setup 1, and
the recording that replay reads."""

from __future__ import annotations

import time
from functools import lru_cache

import numpy as np

from slam_runner.backends.mimic.backend import RtabmapMimic
from slam_runner.backends.mimic.live_map import live_half_size
from slam_runner.backends.mimic.params import RtabmapParams
from slam_runner.runs.closed_loop import explore
from slam_runner.runs.recording import Recording
from slam_runner.runs.result import RunResult, run_result
from slam_runner.runs.setups import Mode, physical_seed
from slam_runner.runs.world_cache import time_cap, world_and_bank
from slam_runner.sensors.platform import platform

ALGORITHM_STREAM = 3


def _mimic(params: RtabmapParams, world: str, odometry: str, seed: int, *, replay: bool = False) -> RtabmapMimic:
    """The mimic for one run: RANSAC's randomness from the run's seed, the live map sized to the world."""
    rng = np.random.default_rng([seed, ALGORITHM_STREAM])
    half = live_half_size(world_and_bank(world)[0])
    return RtabmapMimic(params, platform(odometry).camera, rng, live_half_size_m=half, cache_reference=replay)


@lru_cache(maxsize=8)
def make_recording(
    world: str = "roboticslab", odometry: str = "gazebo", seed: int = 0, time_cap_s: float | None = None
) -> Recording:
    """The setup-1 input: a closed-loop run with the default parameters, its frame stream recorded."""
    time_cap_s = time_cap(world, time_cap_s)
    loaded, bank = world_and_bank(world)
    backend = _mimic(RtabmapParams(), world, odometry, seed)
    trace = explore(loaded, platform(odometry), bank, backend, seed, time_cap_s)
    return Recording.from_frames(trace.frames, world=world, odometry=odometry, seed=seed)


def run_mimic(
    params: dict[str, float | int | bool],
    *,
    world: str,
    mode: Mode,
    odometry: str,
    seed: int,
    time_cap_s: float,
    recording: Recording | None,
    recording_seed: int,
    started: float | None = None,
) -> RunResult:
    """One candidate's run with the mimic, in any setup (`recording`: setup 1's frames, else made here)."""
    started = time.perf_counter() if started is None else started
    mimic_params = RtabmapParams.from_names(params)
    if mode == "replay":
        recording = recording or make_recording(world, odometry, recording_seed, time_cap_s)
        if (recording.world, recording.odometry) != (world, odometry):
            raise ValueError(f"the recording is of {recording.world}/{recording.odometry}, not {world}/{odometry}")
    loaded, bank = world_and_bank(world)
    backend = _mimic(mimic_params, world, odometry, seed, replay=mode == "replay")
    if mode == "replay":
        assert recording is not None
        frames = recording.to_frames()
        for frame in frames:
            backend.process(frame)
        sim_time = frames[-1].t_s if frames else 0.0
        stats: dict[str, float | int | str] = {"stop_reason": "end of recording"}
    else:
        trace = explore(loaded, platform(odometry), bank, backend, physical_seed(mode, seed), time_cap_s)
        sim_time = trace.sim_time_s
        stats = {
            "stop_reason": trace.stop_reason,
            "goals": trace.goals,
            "blacklisted": trace.blacklisted,
            "collisions": trace.collisions,
        }
    return run_result(
        backend.finish(), params=params, world=world, loaded=loaded, mode=mode, odometry=odometry, seed=seed,
        sim_time_s=sim_time, stats=stats, started=started,
    )  # fmt: skip
