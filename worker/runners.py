"""Runners: how a worker turns an evaluation job into a mapping run. One abstract base, one class per kind.

The built-in `simulator` runner needs no configuration. Runners that execute programs (real RTAB-Map, ROS,
robots) are configured on the worker's own machine; a job only names the runner and carries parameters.
"""

from __future__ import annotations

import fcntl
import tempfile
from abc import ABC, abstractmethod
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from slam_runner.external.commands import (
    CommandRunnerConfig,
    ExternalResult,
    RtabmapRunnerConfig,
    run_command,
    run_rtabmap,
)
from slam_runner.process import RunFailed
from slam_runner.truth.measures import run_measures
from worker.protocol import RUNNER_BACKENDS, SETUP_MODES, EvaluationJob, EvaluationOutcome
from worker.runner_config import RunnerFile
from worker.worlds import WorldDirectory


class Runner(ABC):
    name: str

    @abstractmethod
    def run(self, job: EvaluationJob) -> EvaluationOutcome:
        """Evaluate one candidate; raise on failure (the reason is recorded, the study goes on)."""


class SimulatorRunner(Runner):
    """slam_runner's simulated mapping run with the fast built-in mimic making the map; setup 1 replays one
    recording made (and cached) in-process."""

    name = "simulator"
    backend = RUNNER_BACKENDS[name]

    def __init__(self, worlds: WorldDirectory | None = None) -> None:
        self.worlds = worlds or WorldDirectory()

    def run(self, job: EvaluationJob) -> EvaluationOutcome:
        from slam_runner import simulate

        options = job.runner.simulator
        result = simulate(
            dict(job.request.params),
            world=self.worlds.resolve(options.world),
            mode=SETUP_MODES[job.setup],
            odometry=options.odometry,
            seed=job.request.seed,
            recording=self._recording(job),
            time_cap_s=options.time_cap_s,
            backend=self.backend,
            recording_seed=options.recording_seed,
            platform=options.platform,
        )
        return EvaluationOutcome(
            objectives=result.objectives,
            metrics=result.metrics.model_dump(),
            ground_truth=result.ground_truth.model_dump(),
            stats=result.stats,
            measures=run_measures(result.ground_truth),
            map_pgm_zlib=result.map_pgm_zlib,
        )

    def _recording(self, job: EvaluationJob):
        from slam_runner import make_recording

        options = job.runner.simulator
        if SETUP_MODES[job.setup] != "replay":
            return None
        world = self.worlds.resolve(options.world)
        return make_recording(world, options.odometry, options.recording_seed, options.time_cap_s)


class RtabmapSimRunner(SimulatorRunner):
    """The same simulated robot with real RTAB-Map 0.23.8 making the map (closed loop through the bridge;
    setup 1: `rtabmap-reprocess -g2` on a database recorded once per worker machine). Offered by every worker
    whose machine has `mogaslam rtabmap install`'s build."""

    name = "rtabmap_sim"
    backend = RUNNER_BACKENDS[name]

    def _recording(self, job: EvaluationJob):
        return None  # setup 1 reprocesses the recorded database (slam_runner.runs.rtabmap)


class GmappingSimRunner(SimulatorRunner):
    """Real GMapping (openslam_gmapping) on the simulated TurtleBot3 and its LDS-01 LiDAR, closed loop (setups 2 and
    3). Offered by every worker whose machine has `mogaslam gmapping install`'s build."""

    name = "gmapping_sim"
    backend = RUNNER_BACKENDS[name]

    def _recording(self, job: EvaluationJob):
        return None  # GMapping explores itself: setup 1 is refused with its reason


class ExternalRunner(Runner):
    """A runner configured on this machine (slam_runner.external.commands): a command pipeline or RTAB-Map's tools.

    A physical robot (`robot: true`) runs one evaluation at a time on this machine (a file lock, so two worker
    processes cannot drive it at once) and, with `confirm`, waits for a person to place it at the start pose.
    """

    def __init__(self, name: str, config: CommandRunnerConfig | RtabmapRunnerConfig, confirm: bool = False) -> None:
        self.name = name
        self.config = config
        self.confirm = confirm and config.robot

    def run(self, job: EvaluationJob) -> EvaluationOutcome:
        with self._robot_lock():
            if self.confirm:
                self._ask_person(job)
            try:
                result = self._execute(job)
            except RunFailed as exc:
                raise RuntimeError(f"{self.name}: {exc}") from None
        return EvaluationOutcome(
            objectives=result.objectives,
            metrics=result.metrics.model_dump(),
            map_pgm_zlib=result.map_pgm_zlib,
            stats={"runner": self.name, "kind": self.config.kind},
        )

    def _execute(self, job: EvaluationJob) -> ExternalResult:
        params = dict(job.request.params)
        if isinstance(self.config, RtabmapRunnerConfig):
            return run_rtabmap(self.config, params)
        values = {
            "seed": job.request.seed,
            "study": job.study,
            "generation": job.request.generation,
            "candidate": job.request.candidate,
            "attempt": job.request.attempt,
        }
        return run_command(self.config, params, values)

    @contextmanager
    def _robot_lock(self) -> Iterator[None]:
        if not self.config.robot:
            yield
            return
        lock_path = Path(tempfile.gettempdir()) / f"mogaslam-robot-{self.name}.lock"
        with lock_path.open("w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)

    def _ask_person(self, job: EvaluationJob) -> None:
        prompt = (
            f"[{self.name}] study {job.study}, generation {job.request.generation}, candidate "
            f"{job.request.candidate}: place the robot at its start pose, then press Enter "
            "(type 'skip' to fail this evaluation): "
        )
        if input(prompt).strip().lower() == "skip":
            raise RuntimeError(f"{self.name}: skipped by the operator")


BUILTIN_RUNNERS: dict[str, type[Runner]] = {SimulatorRunner.name: SimulatorRunner}


def configured_runners(
    file: RunnerFile | None, confirm: bool = False, worlds: WorldDirectory | None = None
) -> dict[str, Runner]:
    """The built-in simulator, real RTAB-Map's and real GMapping's where this machine has them built, and the runner
    file's;
    the simulated runners see the built-in worlds and this machine's `worlds`."""
    from slam_runner.backends.gmapping.locate import find_gmapping
    from slam_runner.backends.rtabmap.locate import find_rtabmap

    runners: dict[str, Runner] = {SimulatorRunner.name: SimulatorRunner(worlds)}
    if find_rtabmap() is not None:
        runners[RtabmapSimRunner.name] = RtabmapSimRunner(worlds)
    if find_gmapping() is not None:
        runners[GmappingSimRunner.name] = GmappingSimRunner(worlds)
    if file is not None:
        runners.update({name: ExternalRunner(name, config, confirm) for name, config in file.runners.items()})
    return runners
