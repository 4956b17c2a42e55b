"""What crosses the queue: an evaluation job and its outcome, as pydantic models sent as JSON (never pickle)."""

from __future__ import annotations

from typing import Annotated, Any, Literal, Self

from pydantic import BaseModel, ConfigDict, Field, StringConstraints, model_validator

from ga import Aggregate, EvaluationRequest
from ga.numbers import JsonInt, json_float
from worker.inline_world import StrictInlineWorld

EVALUATE = "worker.jobs.evaluate"
"""The only job function workers run (an allow-list of one)."""
ERROR_CHARS = 500
"""A failure's reason is cut to its last this many characters (a member's here, a job's traceback in the
controller)."""

SETUP_MODES: dict[int, Literal["replay", "deterministic", "noisy"]] = {1: "replay", 2: "deterministic", 3: "noisy"}

WorldName = Annotated[str, StringConstraints(pattern=r"^[A-Za-z0-9_\-]{1,64}$")]
"""A world by name, never a path: built in (slam_runner.world.model.BUILTIN_WORLDS) or in the worker's worlds
directory."""


RUNNER_BACKENDS = {"simulator": "mimic", "rtabmap_sim": "rtabmap", "gmapping_sim": "gmapping"}
"""The runners that simulate the robot, and the back-end each maps with (slam_runner's ROBOT_OF_BACKEND says on
which robot)."""
REAL_DRIFT = {"turtlebot2": "kobuki", "turtlebot3": "real"}
"""Each robot's name for a real robot's odometry drift (gazebo, the near-perfect one, is both robots')."""


def odometry_problem(robot: str, odometry: str) -> str | None:
    """Why `odometry` is not `robot`'s (another robot's real drift), or None."""
    other = next((drift for r, drift in REAL_DRIFT.items() if r != robot and drift == odometry), None)
    if other is None:
        return None
    return f"odometry {other!r} is not the {robot}'s: its real drift is {REAL_DRIFT[robot]!r}"


class SimulatorOptions(BaseModel):
    """The built-in simulated run's options (the HTTP client picks values, never programs or paths)."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    world: WorldName | StrictInlineWorld = Field(default="roboticslab", examples=["roboticslab"])
    """A world by name — built in (roboticslab, qbot2_room, office_partition, tb3_office, twin_shelves) or
    NAME.yaml in the worker's worlds directory; never a path — or the world itself, inline: the world YAML's
    schema as JSON (what `mogaslam world from-map` writes, without `source_map`), bounded in points, objects,
    textures and visual features (worker.inline_world)."""

    @property
    def world_name(self) -> str:
        """The world's name for people: the name given, or the inline world's own."""
        return self.world if isinstance(self.world, str) else self.world.name

    platform: Literal["turtlebot2", "turtlebot3"] | None = Field(default=None, examples=["turtlebot2"])
    """The robot: a TurtleBot2 with its Kinect (runners simulator and rtabmap_sim) or a TurtleBot3 Burger with its
    LDS-01 LiDAR (gmapping_sim, or rtabmap_sim in RTAB-Map's LiDAR-only mode); None: the runner's own (rtabmap_sim:
    the TurtleBot2)."""
    odometry: Literal["gazebo", "kobuki", "real"] = Field(default="gazebo", examples=["kobuki"])
    """Odometry error model: gazebo (the simulated robot's near-perfect odometry), kobuki (a real TurtleBot2's
    Kobuki drift) or real (a real TurtleBot3's drift)."""

    @model_validator(mode="after")
    def _odometry_fits_the_robot(self) -> Self:
        problem = odometry_problem(self.platform, self.odometry) if self.platform else None
        if problem:
            raise ValueError(problem)
        return self

    time_cap_s: json_float(ge=10.0, le=3600.0) | None = Field(default=None, examples=[300])  # type: ignore[valid-type]
    """Simulated seconds of exploration at most; None: the world's own cap, else 300 s."""
    recording_seed: JsonInt = Field(default=0, ge=0, le=2**31 - 1)
    """Setup 1: the seed of the one recording every candidate replays."""


class RunnerChoice(BaseModel):
    """Which runner evaluates a study's candidates, and its options."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    name: str = Field(default="simulator", pattern=r"^[A-Za-z0-9_\-]{1,64}$", examples=["simulator"])
    """simulator (built in), rtabmap_sim (real RTAB-Map on the simulated TurtleBot2), gmapping_sim (real GMapping on
    the simulated TurtleBot3), or a runner a worker's
    machine configures (a Gazebo VM, a robot): a name only, never a command."""
    simulator: SimulatorOptions = SimulatorOptions()
    """The simulated run's world, robot and odometry (simulator, rtabmap_sim and gmapping_sim runners)."""


class EvaluationJob(BaseModel):
    """One rq job: evaluate one candidate in one generation, attempt `request.attempt`."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    study: str
    job_id: str
    request: EvaluationRequest
    setup: Literal[1, 2, 3]
    runner: RunnerChoice
    repeats: JsonInt = Field(default=1, ge=1, le=10)
    """Runs of the candidate this job makes and combines (worker.repeats)."""
    aggregate: Aggregate = Aggregate()
    """How the repeats combine (the study's `aggregate`)."""


MAX_BATCH = 16
"""Candidates one rq job evaluates at most (api.batching sizes a batch from measured evaluation times)."""


class BatchMember(BaseModel):
    """One candidate of a batch, under the id its outcome is posted as (worker.keys.job_outcome)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    job_id: str
    request: EvaluationRequest
    seal: str = Field(default="", max_length=128)
    """The controller's seal over this member's EvaluationJob (api.seal), echoed with its outcome: a job altered in
    the queue no longer matches it."""


class EvaluationBatch(BaseModel):
    """One rq job: candidates of one study a worker evaluates one after another, posting each one's outcome as it
    finishes. Batching spreads rq's per-job cost and the controller's per-job step over several quick
    evaluations; each candidate keeps its own outcome, retry and failure record (api.batching)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    study: str
    job_id: str
    """The rq job's id: batch_job_id of its members' ids."""
    members: list[BatchMember] = Field(min_length=1, max_length=MAX_BATCH)
    setup: Literal[1, 2, 3]
    runner: RunnerChoice
    repeats: JsonInt = Field(default=1, ge=1, le=10)
    aggregate: Aggregate = Aggregate()
    member_timeout_s: JsonInt | None = Field(default=None, ge=1)
    """Each member's time limit (the study's evaluation timeout × repeats): a member that overruns fails alone
    and the batch goes on. None: only rq's timeout for the whole job."""

    def jobs(self) -> list[EvaluationJob]:
        """Each member as the one-candidate job a runner evaluates."""
        shared = {
            "study": self.study,
            "setup": self.setup,
            "runner": self.runner,
            "repeats": self.repeats,
            "aggregate": self.aggregate,
        }
        return [EvaluationJob(job_id=m.job_id, request=m.request, **shared) for m in self.members]

    @classmethod
    def of(cls, jobs: list[EvaluationJob]) -> EvaluationBatch:
        """A batch of one study's jobs (they share study, setup, runner and repeats)."""
        first = jobs[0]
        return cls(
            study=first.study,
            job_id=batch_job_id([j.job_id for j in jobs]),
            members=[BatchMember(job_id=j.job_id, request=j.request) for j in jobs],
            setup=first.setup,
            runner=first.runner,
            repeats=first.repeats,
            aggregate=first.aggregate,
        )


class EvaluationOutcome(BaseModel):
    """What a job returns: objectives and the run's figures, or the reason it failed."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    objectives: dict[str, float] | None = None
    error: str | None = None
    worker: str = ""
    started_at: float = 0.0
    """When the run started, in seconds since the epoch on its worker's clock: with duration_s, a worker's
    timeline (bench/service.py reads from it where the workers' time went beside the runs)."""
    duration_s: float = 0.0
    metrics: dict[str, Any] = Field(default_factory=dict)
    ground_truth: dict[str, Any] = Field(default_factory=dict)
    stats: dict[str, Any] = Field(default_factory=dict)
    measures: dict[str, float] = Field(default_factory=dict)
    """The run's truth measures (slam_runner.truth.measures: losses such as ate, occupied_error), for objectives,
    constraints and verification; empty from a runner that knows no truth."""
    map_pgm_zlib: str | None = None
    job: EvaluationJob | None = None
    """The job as the worker ran it, and the seal it came with: the controller records the outcome only if the
    seal is its own over exactly this job (api.seal), and drops both once checked."""
    seal: str = Field(default="", max_length=128)


def job_id(study: str, request: EvaluationRequest) -> str:
    """Deterministic per (study, generation, candidate, attempt): a duplicate enqueue is the same job."""
    return f"{study}-{request.key}"


def batch_job_id(member_ids: list[str]) -> str:
    """A batch's rq id: its first member's id and its size (rq allows letters, digits, `_` and `-` only). A
    member is in flight in one batch only and its id is never asked for again once recorded, so the id is unique
    and the same when a crashed controller enqueues the batch again."""
    return member_ids[0] if len(member_ids) == 1 else f"{member_ids[0]}-b{len(member_ids)}"
