"""HTTP schemas: `StudyCreate` in, `*Public` out. Every number bounded, unknown fields rejected."""

from __future__ import annotations

from typing import Any, Literal, Self

from pydantic import BaseModel, ConfigDict, Field, StrictBool, ValidationInfo, field_validator, model_validator

from ga import Aggregate, EvaluationPolicy, MogaConfig, ParameterSpace, Racing, race_policy
from ga.constraints import Constraint, bounds_problem
from ga.numbers import JsonFloat, JsonInt, json_float
from ga.strategies import gp_problem
from slam_runner import (
    GMAPPING_PARAMETERS,
    MIMIC_PARAMETERS,
    ROBOT_OF_BACKEND,
    RTABMAP_NAME_PATTERN,
    TRUTH_MEASURES,
    missing_need,
    robot_problem,
)
from worker.protocol import RUNNER_BACKENDS, RunnerChoice, odometry_problem

Proxy = Literal["n_c", "n_e", "eta", "eta_canvas"]
"""eta: the thesis's η, the mean occupied share of the run's local maps; eta_canvas: occupied / all cells of
the saved map (needs no local maps, so any runner gives it)."""
TruthMeasure = Literal[
    "broken_runs",
    "ate",
    "ate_aligned",
    "occupied_error",
    "missed_occupied",
    "free_iou_loss",
    "wrong_closures",
    "coverage_loss",
    "source_error",
    "source_missed",
]
"""slam_runner.truth.measures.TRUTH_MEASURES by name (a test keeps the two equal)."""
Objective = Literal[Proxy, TruthMeasure]  # nested Literals flatten: one list of names in the schema and in errors
Measure = Literal[Objective, "coverage_m2"]
MEASURE_DOC = "; ".join(
    f"{m.name} ({m.unit}{', needs a derived world' if m.needs == 'source_map' else ''}): {m.description}"
    for m in TRUTH_MEASURES.values()
)
StudyStatus = Literal["running", "finished", "failed", "cancelled"]
"""`failed`: it stopped because every evaluation of a generation failed (`reason` says why); nothing to recommend."""
SETUP_POLICY = {1: EvaluationPolicy.ONCE, 2: EvaluationPolicy.ONCE, 3: EvaluationPolicy.EVERY_GENERATION}
MAX_EVALUATIONS = 2_000_000


IMAGE_ONLY_GROUPS = ("Kp/", "Vis/")
"""RTAB-Map's parameter groups that act on camera images only (visual words, visual registration)."""
IMAGE_ONLY = frozenset({"Mem/RehearsalSimilarity"})
"""Single parameters that act on visual words only."""


class SpecConstraint(BaseModel):
    """`min ≤ measure ≤ max` on a measure every run of the study reports (at least one of the two bounds)."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    measure: Measure = Field(examples=["ate"])
    """An objective's name (proxy or truth measure), or coverage_m2 (the map's known area, m²)."""
    min: json_float(allow_inf_nan=False, ge=-1e12, le=1e12) | None = None  # type: ignore[valid-type]
    """The least value a feasible candidate's run may have (in the measure's unit); None: no lower bound."""
    max: json_float(allow_inf_nan=False, ge=-1e12, le=1e12) | None = Field(default=None, examples=[0.05])  # type: ignore[valid-type]
    """The largest value a feasible candidate's run may have; None: no upper bound."""

    @model_validator(mode="after")
    def _bounded(self) -> Self:
        if problem := bounds_problem(self.measure, self.min, self.max):
            raise ValueError(problem)
        return self


def _check_measurable(names: list[str], info: ValidationInfo) -> None:
    """Truth measures need a runner (and, for the source-map pair, a world) that can give them."""
    runner: RunnerChoice | None = info.data.get("runner")
    if runner is None:
        return  # the runner itself was invalid: its own error says so
    world = runner.simulator.world
    reasons = [missing_need(n, runner.name, world if isinstance(world, str) else None) for n in names]
    if problems := [r for r in reasons if r]:
        raise ValueError("; ".join(problems))


class StudyCreate(BaseModel):
    """A study: what to tune, how to rank, which thesis setup, and where candidates run.

    Rules between fields, each a 422 naming the rule: objectives do not repeat; a custom space's genes have
    unique names and keep low ≤ default ≤ high (int genes: whole numbers); the `simulator` runner tunes RTAB-Map
    parameters only (not the `gmapping` preset); `rtabmap_sim` takes `Group/Name` names only; `gmapping_sim` takes
    GMapping's names only, in setups 2 and 3; at most one of
    min_coverage_m2 and min_coverage_fraction."""

    model_config = ConfigDict(
        extra="forbid",
        frozen=True,
        use_attribute_docstrings=True,
        json_schema_extra={
            # "min_coverage_m2 or min_coverage_fraction, not both", as JSON Schema says it (a fuzzer reads it)
            "not": {
                "required": ["min_coverage_m2", "min_coverage_fraction"],
                "properties": {"min_coverage_m2": {"type": "number"}, "min_coverage_fraction": {"type": "number"}},
            },
            "examples": [
                {
                    "name": "setup 3, DR, RoboticsLab",
                    "setup": 3,
                    "ranking": "dr",
                    "population": 50,
                    "generations": 350,
                    "seed": 7,
                    "runner": {"name": "simulator", "simulator": {"world": "roboticslab", "odometry": "kobuki"}},
                }
            ],
        },
    )

    name: str = Field(min_length=1, max_length=100, examples=["setup 3, DR, RoboticsLab"])
    """A name for people (the dashboard, the report); studies are addressed by the id the API returns."""
    space: ParameterSpace | Literal["rtabmap", "rtabmap-loop", "rtabmap-lidar", "gmapping"] = Field(
        default="rtabmap", examples=["rtabmap"]
    )
    """What to tune: `rtabmap` (the thesis's Mem/RehearsalSimilarity, Kp/MaxDepth, Vis/MinInliers with the
    demo launch's defaults), `rtabmap-loop` (loop-closure acceptance and drift: Rtabmap/LoopThr,
    RGBD/OptimizeMaxError, Vis/MinInliers, proximity, feature depth and count, Optimizer/Robust, Grid/RangeMax; for
    rtabmap_sim, as the mimic models only some), `rtabmap-lidar` (RTAB-Map's ICP, proximity, node spacing and grid
    range, for rtabmap_sim on the turtlebot3), `gmapping` (GMapping's particles, update distances, scan-matching and
    motion-model parameters, defaults the TurtleBot3 launch's: for runner gmapping_sim), or your own genes."""
    runner: RunnerChoice = RunnerChoice()
    """Where candidates run: a runner name some worker offers, and the simulator's options."""
    objectives: list[Objective] = Field(
        default=["n_c", "n_e", "eta"],
        min_length=1,
        max_length=4,
        json_schema_extra={"uniqueItems": True},
        examples=[["n_c", "n_e", "eta"]],
        description="What to minimise. The thesis's proxies, from the saved map: n_c Harris corners, n_e contours, "
        "eta the mean occupied share of the run's local maps (eta_canvas: of the saved map's cells). Or the truth "
        "a simulated run knows (runners simulator and rtabmap_sim only; every one a loss, 0 is perfect): "
        + MEASURE_DOC,
    )
    constraints: list[SpecConstraint] = Field(default=[], max_length=8)
    """Bounds on any objective or measure (also coverage_m2, the map's known area in m²), e.g. `{measure: ate,
    max: 0.05}`: a candidate breaking one is infeasible and ranks after every feasible one. Truth measures need
    a runner that knows the truth, as objectives do."""
    paired: StrictBool = True
    """Common random numbers: every evaluation of a generation, and the defaults' baseline, runs on the same
    seed(s) (with `repeats: k`, the same k seeds), new ones each generation, so two candidates differ by their
    parameters and not by their routes. false: each candidate on a seed of its own (the thesis)."""
    ranking: Literal["dc", "dr", "sf", "nsga2"] = Field(default="dr", examples=["dr"])
    """How candidates are ranked: dc Dominance Count, dr Dominance Rank, sf Switching Fitness (one objective at
    a time, switched every `switch_every` generations), nsga2 (non-dominated sorting and crowding)."""
    strategy: Literal["ga", "random", "tpe", "gp"] = Field(default="ga", examples=["ga"])
    """How each generation's children are made: ga, the thesis's (each parent's child by one-gene mutation;
    `crossover_rate` for crossover); random, drawn at random from the space — random search with the same
    ranking, survivors, seeds, reports and verification, the baseline a study of the GA should beat at the
    same size; tpe or gp, asked of Optuna's multi-objective TPE or Gaussian-process sampler, fitted to every
    evaluation so far (gp needs PyTorch: `pip install 'mogaslam[gp]'`, and takes seconds per child). For the
    model-based two, `population` is the batch: how many children are asked before any of them is told — fewer
    per generation learn more per run, more keep more workers busy."""
    setup: Literal[1, 2, 3] = Field(default=3, examples=[3])
    """1: replay one recording; 2: deterministic runs, children only; 3: noisy runs, everyone every generation."""
    population: JsonInt = Field(default=50, ge=2, le=1000, examples=[50])
    """Candidates per generation (the thesis: 50); each makes one child, the best `population` of both survive."""
    generations: JsonInt = Field(default=20, ge=1, le=1000, examples=[60])
    """Generations to run (the thesis: 60 in setups 1–2, 350 in setup 3)."""
    switch_every: JsonInt = Field(default=5, ge=1, le=1000, examples=[5])
    """SF only: generations between objective switches (the thesis: 5)."""
    seed: JsonInt = Field(default=0, ge=0, le=2**31 - 1, examples=[7])
    """Every random choice (initial population, mutations, run seeds) flows from it: same spec and seed, same
    result."""
    evaluation_timeout_s: JsonFloat = Field(default=600.0, ge=1.0, le=86_400.0, examples=[600])
    """A job running longer is killed and recorded as failed (then retried)."""
    retries: JsonInt = Field(default=2, ge=0, le=10, examples=[2])
    """Further attempts after a failed evaluation (worker lost, timeout, crash) before the candidate counts as
    failed."""
    crossover_rate: JsonFloat = Field(default=0.0, ge=0.0, le=1.0, examples=[0.0])
    """Share of children made by uniform crossover of two parents instead of mutation (the thesis: 0, mutation
    only)."""
    repeats: JsonInt = Field(default=1, ge=1, le=10, examples=[1])
    """Mapping runs per evaluation, each with its own seed derived from the evaluation's: the GA ranks on their
    mean, and every member shows mean ± standard deviation (1: one run, as the thesis). Meant for setup 3's noise;
    a job's timeout grows with it (evaluation_timeout_s per run)."""
    racing: Racing | None = Field(default=None, examples=[{"min_runs": 2, "max_runs": 10, "alpha": 0.05}])
    """Setup 3: race each generation's pool instead of one run each (irace, SMAC): every member runs `min_runs`
    times on the generation's shared seeds, then only those no incumbent statistically dominates (paired t-tests
    at `alpha`) get further runs, up to `max_runs`; the eliminated stop early and rank after the rest. The ranking
    sees each member's runs combined by `aggregate`; `elitist: true` keeps each member's runs from generation to
    generation, every generation racing on the same `max_runs` seeds (parents that ran to `max_runs` run no more).
    None: one run each (or `repeats`)."""
    aggregate: Aggregate = Aggregate()
    """How a member's several runs (racing, or `repeats` > 1) combine into the value per objective it is ranked on:
    `{how: mean}` (default), `median`, `worst`, or `cvar` with `cvar_level` (the mean of that worst share of its
    runs). The rate measure broken_runs is always their mean."""
    min_coverage_m2: json_float(ge=0.0, le=1e6) | None = Field(default=None, examples=[20.0])  # type: ignore[valid-type]
    """Degenerate maps never win: a candidate whose map knows less than this many m² is infeasible and ranks
    after every feasible one, in every ranking method (constraint domination). None: no constraint."""
    min_coverage_fraction: json_float(gt=0.0, le=1.0) | None = None  # type: ignore[valid-type]
    # no `examples`: with min_coverage_m2's, an example body composed of every field's example would break "not both"
    """The same bound as a share of the default parameters' run (the baseline), e.g. 0.5: a map that knows less
    than half the area the defaults' map knows infeasible. Generation 0 starts once the baseline is in; if the
    baseline fails after every retry the study runs unconstrained and its report says so. Not with
    min_coverage_m2."""

    @field_validator("objectives")
    @classmethod
    def _measurable_objectives(cls, objectives: list[str], info: ValidationInfo) -> list[str]:
        _check_measurable(objectives, info)
        return objectives

    @field_validator("constraints")
    @classmethod
    def _measurable_constraints(cls, constraints: list[SpecConstraint], info: ValidationInfo) -> list[SpecConstraint]:
        _check_measurable([c.measure for c in constraints], info)
        return constraints

    def _check_robot(self) -> None:
        """The simulated runners each map with one robot: the platform and odometry must be that robot's."""
        backend = RUNNER_BACKENDS.get(self.runner.name)
        if backend is None:
            return
        options = self.runner.simulator
        problem = robot_problem(backend, options.platform)
        if problem:
            raise ValueError(f"runner {self.runner.name} {problem}")
        robot = options.platform or ROBOT_OF_BACKEND[backend]
        problem = odometry_problem(robot, options.odometry)
        if problem:
            raise ValueError(f"{problem} (runner {self.runner.name})")

    @model_validator(mode="after")
    def _check(self) -> Self:
        if len(set(self.objectives)) != len(self.objectives):
            raise ValueError("objectives must not repeat")
        if self.min_coverage_m2 is not None and self.min_coverage_fraction is not None:
            raise ValueError("give min_coverage_m2 or min_coverage_fraction, not both")
        if self.strategy != "ga" and self.crossover_rate > 0:
            raise ValueError(f"crossover_rate crosses the GA's parents: strategy {self.strategy} does not breed")
        if self.strategy == "gp" and (problem := gp_problem()):
            raise ValueError(problem)
        self._check_runs()
        if self.runner.name == "simulator":
            unknown = [g for g in self.parameter_space().names if g not in MIMIC_PARAMETERS]
            if unknown:
                raise ValueError(
                    f"the simulator runner's mimic does not model {', '.join(unknown)} (it models "
                    f"{', '.join(sorted(MIMIC_PARAMETERS))}); real RTAB-Map takes every parameter: runner rtabmap_sim"
                )
        self._check_robot()
        if self.runner.name == "gmapping_sim":
            unknown = [g for g in self.parameter_space().names if g not in GMAPPING_PARAMETERS]
            if unknown:
                raise ValueError(f"gmapping_sim takes GMapping's parameters only; unknown: {', '.join(unknown)}")
            if self.setup == 1:
                raise ValueError(
                    "gmapping_sim runs setups 2 and 3: setup 1 reprocesses a database, a tool GMapping lacks"
                )
        if self.runner.name == "rtabmap_sim":  # the worker's RTAB-Map checks the names against its own table
            malformed = [g for g in self.parameter_space().names if not RTABMAP_NAME_PATTERN.match(g)]
            if malformed:
                raise ValueError(f"not RTAB-Map parameter names (Group/Name): {', '.join(malformed)}")
            self._check_lidar_only_genes()
        if self.expected_evaluations() > MAX_EVALUATIONS:
            raise ValueError(f"population × generations asks for more than {MAX_EVALUATIONS:,} evaluations")
        return self

    def _check_runs(self) -> None:
        """Racing and repeats are two ways to run a member several times; an aggregate needs several runs."""
        if self.racing is not None:
            if self.setup != 3:
                raise ValueError("racing re-runs every member on each generation's seeds: setup 3 only")
            if self.repeats > 1:
                raise ValueError("racing decides how many runs each member gets: give racing or repeats, not both")
            if not self.paired:
                raise ValueError("racing compares members run for run on shared seeds: it needs paired true")
        if self.aggregate.how != "mean" and self.racing is None and self.repeats == 1:
            raise ValueError(
                f"aggregate {self.aggregate.how} combines several runs of a member: give racing or repeats > 1"
            )

    def _check_lidar_only_genes(self) -> None:
        """RTAB-Map on the TurtleBot3 sees no image: a gene acting on images only would tune nothing."""
        if self.runner.simulator.platform != "turtlebot3":
            return
        visual = [g for g in self.parameter_space().names if g.startswith(IMAGE_ONLY_GROUPS) or g in IMAGE_ONLY]
        if visual:
            raise ValueError(
                f"rtabmap_sim on the turtlebot3 maps from its LiDAR alone: {', '.join(visual)} act(s) on camera "
                "images only; use space rtabmap-lidar or name scan parameters (Icp/*, Grid/*, RGBD/*, Reg/*)"
            )

    def parameter_space(self) -> ParameterSpace:
        return ParameterSpace.preset(self.space) if isinstance(self.space, str) else self.space

    def moga_config(self) -> MogaConfig:
        return MogaConfig(
            space=self.parameter_space(),
            objectives=list(self.objectives),
            ranking=self.ranking,
            strategy=self.strategy,
            policy=self.policy(),
            population_size=self.population,
            generations=self.generations,
            switch_every=self.switch_every,
            seed=self.seed,
            max_attempts=self.retries + 1,
            crossover_rate=self.crossover_rate,
            constraints=self.engine_constraints(),
            paired=self.paired,
            racing=self.racing,
            aggregate=self.aggregate,
        )

    def policy(self) -> EvaluationPolicy:
        """The setup's evaluation policy; an elitist race keeps each member's runs (once) in setup 3."""
        return race_policy(self.racing) if self.racing is not None else SETUP_POLICY[self.setup]

    def engine_constraints(self) -> list[Constraint]:
        """The constraints known from the spec alone (min_coverage_fraction's bound waits for the baseline:
        api.baseline.bound_by_baseline)."""
        bounds = [Constraint(measure=c.measure, min=c.min, max=c.max) for c in self.constraints]
        if self.min_coverage_m2 is not None:
            bounds.append(Constraint(measure="coverage_m2", min=self.min_coverage_m2))
        return bounds

    def expected_evaluations(self) -> int:
        """Successful evaluations a complete study records (failures and retries aside; racing: at most, as if no
        member were eliminated)."""
        runs = self.racing.max_runs if self.racing else 1
        if self.policy() is EvaluationPolicy.EVERY_GENERATION:
            return 2 * self.population * self.generations * runs
        return (2 * self.population + self.population * (self.generations - 1)) * runs


class StudyCreated(BaseModel):
    id: str
    links: dict[str, str]


class EvaluationCounts(BaseModel):
    done: int
    """Successful evaluations recorded."""
    failed: int
    """Failed attempts recorded (each is retried up to the study's retries)."""
    running: int
    """Jobs enqueued and not yet recorded."""
    expected: int
    """Successful evaluations a complete study records (racing: at most, every member at max_runs)."""


class GenerationProgress(BaseModel):
    evaluated: int
    """Members of the current generation's pool with a result (success, or failure after every retry); racing:
    runs of the generation with a result."""
    total: int
    """Members the current generation must evaluate (setups 1–2: new children only; setup 3: the whole pool);
    racing: the most runs the generation can still come to (it shrinks as members are eliminated)."""


class StudyPublic(BaseModel):
    id: str
    name: str
    status: StudyStatus
    reason: str | None = None
    """Why a `failed` study stopped, in one line (the commonest error of its last generation); None otherwise."""
    created_at: float
    finished_at: float | None
    generation: int
    """The generation being evaluated (0-based); when finished, the last one."""
    generations: int
    generations_done: int
    generation_progress: GenerationProgress
    evaluations: EvaluationCounts
    throughput_per_s: float
    eta_s: float | None
    """Seconds to go at the throughput so far (racing: at most, from `expected`'s upper bound)."""
    spec: StudyCreate
    links: dict[str, str]


class StudySummary(BaseModel):
    id: str
    name: str
    status: StudyStatus
    reason: str | None = None
    generation: int
    generations: int
    links: dict[str, str]


class CandidateBrief(BaseModel):
    id: int
    params: dict[str, float | int]
    objectives: dict[str, float] | None


class GenerationSummary(BaseModel):
    generation: int
    current_objective: str | None
    fittest: CandidateBrief | None
    front_size: int
    hypervolume: float | None
    failed: int
    infeasible: int
    """Members that broke the study's constraint (min_coverage_m2): ranked after every feasible one."""
    runs: int | None = None
    """Racing: the runs the generation spent; None without racing (one per member, or `repeats`)."""
    eliminated: int = 0
    """Racing: members eliminated before max_runs."""
    runs_saved: int = 0
    """Racing: runs fewer than `repeats: max_runs` would have made."""
    links: dict[str, str]


class MemberPublic(BaseModel):
    candidate: int
    params: dict[str, float | int]
    objectives: dict[str, float] | None
    score: float | None
    place: int
    survived: bool
    nondominated: bool
    violation: float
    """0: feasible (or no constraint); above 0, how far it misses, relative to the bound (0.25: 25 % short)."""
    objectives_std: dict[str, float] | None
    """With `repeats` > 1 or racing: the sample standard deviation of each objective over the runs (objectives:
    their aggregate)."""
    runs: int = 1
    """Runs its objectives combine (racing: as many as it got before it was eliminated)."""
    eliminated_by: int | None = None
    """Racing: the incumbent that statistically dominated it, so it got no more runs."""
    seed: int | None
    worker: str | None
    duration_s: float | None
    error: str | None
    ground_truth: dict[str, Any] | None


class GenerationPublic(BaseModel):
    generation: int
    ranking: str
    score_name: str
    current_objective: str | None
    members: list[MemberPublic]
    """Best first."""
    fittest: int | None
    best: int | None
    worst: int | None
    front: list[int]
    hypervolume: float | None
    hypervolume_reference: list[float] | None
    failed: int
    infeasible: int
    runs: int | None = None
    """Racing: the runs the generation spent."""
    eliminated: int = 0
    runs_saved: int = 0


class FailurePublic(BaseModel):
    key: str
    """The evaluation's key: g{generation}-c{candidate}-a{attempt} (candidate −1: the defaults' baseline)."""
    generation: int
    candidate: int
    attempt: int
    error: str
    """Why it failed, as the worker or the controller said (a command runner's includes its stderr's tail)."""
    worker: str | None
    recorded_at: float


class EvaluationPublic(BaseModel):
    key: str
    generation: int
    attempt: int
    run: int = 0
    """Racing: which of the candidate's runs in the generation (0 otherwise)."""
    seed: int
    objectives: dict[str, float] | None
    error: str | None
    worker: str | None
    duration_s: float | None
    metrics: dict[str, Any] | None
    ground_truth: dict[str, Any] | None
    stats: dict[str, Any] | None
    links: dict[str, str]


class CandidatePublic(BaseModel):
    id: int
    params: dict[str, float | int]
    parent: int | None
    born: int
    evaluations: list[EvaluationPublic]
    links: dict[str, str]


class WorkerPublic(BaseModel):
    name: str
    queues: list[str]
    runners: list[str]
    state: str
    current_job: str | None
    last_heartbeat: str | None
    successful_jobs: int
    failed_jobs: int


class Health(BaseModel):
    status: Literal["ok"]
    redis: str
    workers: int


class Problem(BaseModel):
    """RFC 9457 problem details."""

    type: str = "about:blank"
    title: str
    status: int
    detail: str | None = None
    errors: list[dict[str, Any]] | None = None
