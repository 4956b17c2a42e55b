"""What crosses the queue: an evaluation job and its outcome, as pydantic models sent as JSON (never pickle)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StringConstraints

from ga import EvaluationRequest
from ga.numbers import JsonInt, json_float
from worker.inline_world import StrictInlineWorld

EVALUATE = "worker.jobs.evaluate"
"""The only job function workers run (an allow-list of one)."""

SETUP_MODES: dict[int, Literal["replay", "deterministic", "noisy"]] = {1: "replay", 2: "deterministic", 3: "noisy"}

WorldName = Annotated[str, StringConstraints(pattern=r"^[A-Za-z0-9_\-]{1,64}$")]
"""A world by name, never a path: built in (slam_runner.world.BUILTIN_WORLDS) or in the worker's worlds directory."""


class SimulatorOptions(BaseModel):
    """The built-in simulated run's options (the HTTP client picks values, never programs or paths)."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    world: WorldName | StrictInlineWorld = Field(default="roboticslab", examples=["roboticslab"])
    """A world by name — built in (roboticslab, qbot2_room, office_partition, tb3_office) or NAME.yaml in the
    worker's worlds directory; never a path — or the world itself, inline: the world YAML's schema as JSON
    (what `mogaslam world from-map` writes, without `source_map`), bounded in points, objects, textures and
    visual features (worker.inline_world)."""

    @property
    def world_name(self) -> str:
        """The world's name for people: the name given, or the inline world's own."""
        return self.world if isinstance(self.world, str) else self.world.name

    odometry: Literal["gazebo", "kobuki"] = Field(default="gazebo", examples=["kobuki"])
    """Odometry error model: gazebo (the simulated TurtleBot2's near-perfect odometry) or kobuki (a real
    Kobuki's drift)."""
    time_cap_s: json_float(ge=10.0, le=3600.0) | None = Field(default=None, examples=[300])  # type: ignore[valid-type]
    """Simulated seconds of exploration at most; None: the world's own cap, else 300 s."""
    recording_seed: JsonInt = Field(default=0, ge=0, le=2**31 - 1)
    """Setup 1: the seed of the one recording every candidate replays."""


class RunnerChoice(BaseModel):
    """Which runner evaluates a study's candidates, and its options."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    name: str = Field(default="simulator", pattern=r"^[A-Za-z0-9_\-]{1,64}$", examples=["simulator"])
    """simulator (built in), rtabmap_sim (real RTAB-Map on the simulated robot), or a runner a worker's
    machine configures (a Gazebo VM, a robot): a name only, never a command."""
    simulator: SimulatorOptions = SimulatorOptions()
    """The simulated run's world and odometry (simulator and rtabmap_sim runners)."""


class EvaluationJob(BaseModel):
    """One rq job: evaluate one candidate in one generation, attempt `request.attempt`."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    study: str
    job_id: str
    request: EvaluationRequest
    setup: Literal[1, 2, 3]
    runner: RunnerChoice
    repeats: JsonInt = Field(default=1, ge=1, le=10)
    """Runs of the candidate this job makes and averages (worker.repeats)."""


class EvaluationOutcome(BaseModel):
    """What a job returns: objectives and the run's figures, or the reason it failed."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    objectives: dict[str, float] | None = None
    error: str | None = None
    worker: str = ""
    duration_s: float = 0.0
    metrics: dict[str, Any] = Field(default_factory=dict)
    ground_truth: dict[str, Any] = Field(default_factory=dict)
    stats: dict[str, Any] = Field(default_factory=dict)
    map_pgm_zlib: str | None = None


def job_id(study: str, request: EvaluationRequest) -> str:
    """Deterministic per (study, generation, candidate, attempt): a duplicate enqueue is the same job."""
    return f"{study}-g{request.generation}-c{request.candidate}-a{request.attempt}"
