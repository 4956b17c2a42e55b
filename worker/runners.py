"""Runners: how a worker turns an evaluation job into a mapping run. One abstract base, one class per kind.

The built-in `simulator` runner needs no configuration. Runners that execute programs (real RTAB-Map, ROS,
robots) are configured on the worker's own machine; a job only names the runner and carries parameters.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

from worker.protocol import SETUP_MODES, EvaluationJob, EvaluationOutcome


class Runner(ABC):
    name: str

    @abstractmethod
    def run(self, job: EvaluationJob) -> EvaluationOutcome:
        """Evaluate one candidate; raise on failure (the reason is recorded, the study goes on)."""


class SimulatorRunner(Runner):
    """slam_runner's simulated RTAB-Map run; setup 1 replays one recording made (and cached) in-process."""

    name = "simulator"

    def run(self, job: EvaluationJob) -> EvaluationOutcome:
        from slam_runner import make_recording, simulate

        options = job.runner.simulator
        mode = SETUP_MODES[job.setup]
        recording = None
        if mode == "replay":
            recording = make_recording(options.world, options.odometry, options.recording_seed, options.time_cap_s)
        result = simulate(
            dict(job.request.params),
            world=options.world,
            mode=mode,
            odometry=options.odometry,
            seed=job.request.seed,
            recording=recording,
            time_cap_s=options.time_cap_s,
        )
        return EvaluationOutcome(
            objectives=result.objectives,
            metrics=result.metrics.model_dump(),
            ground_truth=result.ground_truth.model_dump(),
            stats=result.stats,
            map_pgm_zlib=result.map_pgm_zlib,
        )


BUILTIN_RUNNERS: dict[str, type[Runner]] = {SimulatorRunner.name: SimulatorRunner}
