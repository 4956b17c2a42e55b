"""Runs with the built-in mimic as the back-end: the closed loop of setups 2 and 3, the replay of setup 1, and
the recording that replay reads."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from slam_runner.backends.mimic.backend import RtabmapMimic
from slam_runner.backends.mimic.live_map import live_half_size
from slam_runner.backends.mimic.params import RtabmapParams
from slam_runner.runs.closed_loop import explore
from slam_runner.runs.recording import Recording
from slam_runner.runs.request import RunRequest
from slam_runner.runs.result import RunResult, run_result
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


def run_mimic(request: RunRequest) -> RunResult:
    """One candidate's run with the mimic, in any setup (setup 1 replays `request.recording`, else one made here)."""
    world, odometry, mode = request.world, request.odometry, request.mode
    mimic_params = RtabmapParams.from_names(request.params)
    backend = _mimic(mimic_params, world, odometry, request.seed, replay=mode == "replay")
    loaded, bank = world_and_bank(world)
    if mode == "replay":
        recording = request.recording or make_recording(world, odometry, request.recording_seed, request.time_cap_s)
        if (recording.world, recording.odometry) != (world, odometry):
            raise ValueError(f"the recording is of {recording.world}/{recording.odometry}, not {world}/{odometry}")
        frames = recording.to_frames()
        for frame in frames:
            backend.process(frame)
        sim_time = frames[-1].t_s if frames else 0.0
        stats: dict[str, float | int | str] = {"stop_reason": "end of recording"}
    else:
        trace = explore(loaded, request.platform, bank, backend, request.physical_seed, request.time_cap_s)
        sim_time, stats = trace.sim_time_s, trace.summary()
    return run_result(backend.finish(), request, loaded=loaded, sim_time_s=sim_time, stats=stats)
