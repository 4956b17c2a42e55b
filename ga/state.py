"""The serializable state of one MOGA study: everything needed to resume it anywhere, as pydantic models."""

from __future__ import annotations

import math
from enum import StrEnum
from typing import Any, Literal, Self

from pydantic import BaseModel, ConfigDict, Field, model_validator

from ga.aggregate import Aggregate
from ga.constraints import Constraint, total_violation
from ga.keys import evaluation_key
from ga.racing import FAILED, PENDING, Racing
from ga.space import ParameterSpace, Params

RankingName = Literal["dc", "dr", "sf", "nsga2"]
StrategyName = Literal["ga", "random", "tpe", "gp"]


class EvaluationPolicy(StrEnum):
    """When a pool member is (re-)evaluated (thesis 6.3)."""

    ONCE = "once"
    """Setups 1 and 2: a candidate's first successful evaluation stands for its whole life."""
    EVERY_GENERATION = "every_generation"
    """Setup 3: noisy runs, so every pool member is evaluated afresh each generation with a new seed."""


def race_policy(racing: Racing) -> EvaluationPolicy:
    """The evaluation policy a race needs: an elitist one keeps runs (once), the other re-runs every generation."""
    return EvaluationPolicy.ONCE if racing.elitist else EvaluationPolicy.EVERY_GENERATION


class MogaConfig(BaseModel):
    """What the engine needs to know about a study; a service's study spec maps onto it."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    space: ParameterSpace
    objectives: list[str] = Field(min_length=1, max_length=16)
    ranking: RankingName = "dr"
    strategy: StrategyName = "ga"
    """How each generation's children are made (ga.strategies): `ga` by mutating (and with `crossover_rate`,
    crossing) the parents; `random` drawn from the space independently of them — random search with the GA's
    bookkeeping (the same ranking, (μ+λ) survivors, seeds and evaluations), the baseline a search must beat at
    equal size; `tpe` and `gp` asked of Optuna's TPE and GP samplers, fitted to every trial so far."""
    policy: EvaluationPolicy = EvaluationPolicy.ONCE
    population_size: int = Field(default=50, ge=2, le=10_000)
    generations: int = Field(default=60, ge=1, le=100_000)
    switch_every: int = Field(default=5, ge=1, le=10_000)
    seed: int = Field(default=0, ge=0, le=2**63 - 1)
    max_attempts: int = Field(default=3, ge=1, le=20)
    crossover_rate: float = Field(default=0.0, ge=0.0, le=1.0)
    paired: bool = False
    """Common random numbers: every evaluation of a generation runs on that generation's one seed (ga.seeds).
    False (the thesis, and every state saved before pairing existed): each candidate on a seed of its own."""
    constraints: list[Constraint] = Field(default_factory=list, max_length=16)
    """Bounds on measures each evaluation reports; breaking one makes a candidate infeasible (ga.constraints)."""
    hv_reference: list[float] | None = None
    racing: Racing | None = None
    """Setup 3 only: each generation races its pool on shared seeds (ga.racing) instead of one run each; an
    elitist race keeps each member's runs (policy once)."""
    aggregate: Aggregate = Aggregate()
    """How a raced candidate's runs combine into what the ranking sees (ga.aggregate)."""

    @model_validator(mode="after")
    def _check(self) -> Self:
        if len(set(self.objectives)) != len(self.objectives):
            raise ValueError("objectives must not repeat")
        if self.racing is not None and self.policy is not race_policy(self.racing):
            raise ValueError(
                "an elitist race keeps each member's runs: policy once"
                if self.racing.elitist
                else "racing re-runs the whole pool on each generation's seeds: policy every_generation"
            )
        if self.hv_reference is not None and len(self.hv_reference) != len(self.objectives):
            raise ValueError("hv_reference needs one value per objective")
        return self


class Candidate(BaseModel):
    """One parameter set, born in a generation from a parent (None for the random initial population)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: int
    params: Params
    parent: int | None = None
    born: int = 0


class EvaluationRequest(BaseModel):
    """One mapping run the engine still needs; (generation, candidate, attempt) identifies it."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    candidate: int
    generation: int
    attempt: int
    seed: int
    params: Params
    run: int = 0
    """Which of the candidate's runs in this generation (racing; 0 otherwise)."""

    @property
    def key(self) -> str:
        return evaluation_key(self.generation, self.candidate, self.attempt, self.run)


class Evaluation(BaseModel):
    """The outcome of one request: objectives, or the reason it failed. `info` carries extras (worker, time)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    candidate: int
    generation: int
    attempt: int
    seed: int
    objectives: dict[str, float] | None = None
    error: str | None = None
    measures: dict[str, float] = Field(default_factory=dict)
    """What the run measured besides its proxies (coverage_m2, truth measures such as ate): an objective may name
    any of them; as recorded, only the values the study's constraints bound are kept."""
    info: dict[str, Any] = Field(default_factory=dict)
    run: int = 0
    """Which of the candidate's runs in this generation (racing; 0 otherwise)."""

    @property
    def key(self) -> str:
        return evaluation_key(self.generation, self.candidate, self.attempt, self.run)

    @model_validator(mode="after")
    def _one_outcome(self) -> Self:
        if (self.objectives is None) == (self.error is None):
            raise ValueError("an evaluation has either objectives or an error")
        return self

    @property
    def ok(self) -> bool:
        return self.objectives is not None

    def with_objectives_from_measures(self, names: list[str] | tuple[str, ...]) -> Evaluation:
        """A success with each of `names` that the run reported among its measures (a truth measure such as `ate`)
        joined to its objectives, so an objective may be any measure; a failure as it is."""
        if self.objectives is None:
            return self
        found = {name: self.measures[name] for name in names if name in self.measures}
        return self.model_copy(update={"objectives": {**found, **self.objectives}}) if found else self

    @classmethod
    def failure(cls, request: EvaluationRequest, error: str, **info: Any) -> Evaluation:
        return cls(**_request_fields(request), error=error, info=info)

    @classmethod
    def success(
        cls,
        request: EvaluationRequest,
        objectives: dict[str, float],
        *,
        measures: dict[str, float] | None = None,
        **info: Any,
    ) -> Evaluation:
        return cls(**_request_fields(request), objectives=objectives, measures=measures or {}, info=info)


def _request_fields(request: EvaluationRequest) -> dict[str, int]:
    return {
        "candidate": request.candidate,
        "generation": request.generation,
        "attempt": request.attempt,
        "seed": request.seed,
        "run": request.run,
    }


class PoolMember(BaseModel):
    """A candidate's standing in one generation's pool."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    candidate: int
    objectives: dict[str, float] | None
    """None when every attempt failed: such a member is ranked last."""
    score: float | None
    place: int
    survived: bool
    nondominated: bool
    violation: float = 0.0
    """0 when feasible (or the study has no constraints); above 0, how far it misses (ga.constraints)."""
    runs: int = 1
    """Successful runs its objectives aggregate (racing: however many it got before it was eliminated)."""
    eliminated_by: int | None = None
    """Racing: the incumbent that statistically dominated it, so it got no more runs; ranked after the rest."""


class GenerationRecord(BaseModel):
    """A finished generation: the ranked pool and the figures the thesis reports."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    generation: int
    ranking: RankingName
    score_name: str
    current_objective: str | None = None
    """SF only: the objective this generation optimised."""
    members: list[PoolMember]
    """Best first."""
    fittest: int | None
    best: int | None
    worst: int | None
    front: list[int]
    hypervolume: float | None
    failed: int
    infeasible: int = 0
    """Members with a successful evaluation that break a constraint (ranked after every feasible one)."""
    runs: int | None = None
    """Racing: the runs the generation spent (every attempt, the failed ones too); None otherwise."""
    eliminated: int = 0
    """Racing: members eliminated before max_runs."""
    runs_saved: int = 0
    """Racing: runs fewer than `repeats: max_runs` would have made of the same pool."""

    def member(self, candidate: int) -> PoolMember:
        for m in self.members:
            if m.candidate == candidate:
                return m
        raise KeyError(candidate)


class Trial(BaseModel):
    """One evaluated member as a model-based strategy learns from it: parameters, the objectives it was ranked on
    (None: it failed), and its constraint violation."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    params: Params
    values: list[float] | None
    violation: float = 0.0


class StudyState(BaseModel):
    """Everything about a study at one moment; `ga.engine` turns one state into the next."""

    model_config = ConfigDict(extra="forbid")

    config: MogaConfig
    generation: int = 0
    candidates: dict[int, Candidate]
    population: list[int]
    """Parents of the current generation, best first."""
    pool: list[int]
    """Parents then children: the members the current generation ranks."""
    evaluations: dict[int, list[Evaluation]] = Field(default_factory=dict)
    history: list[GenerationRecord] = Field(default_factory=list)
    hv_reference: list[float] | None = None
    rng_state: dict[str, Any]
    next_id: int
    """The id the next bred candidate gets."""
    trials: list[Trial] = Field(default_factory=list)
    """Strategies tpe and gp only: every evaluated member so far, what their sampler is fitted to (kept by
    `compact`, since the archive of past generations is the controller's, not the engine's)."""
    finished: bool = False
    stopped: str | None = None
    """Why the study finished before its last generation (every evaluation of a generation failed), in one line;
    None when it ran to the end. A finished state with a reason is a failed study, not a result."""

    def evaluations_for(self, candidate: int, generation: int) -> list[Evaluation]:
        """The evaluations that decide `candidate`'s objectives in `generation` under the study's policy."""
        evaluations = self.evaluations.get(candidate, [])
        if self.config.policy is EvaluationPolicy.EVERY_GENERATION:
            return [e for e in evaluations if e.generation == generation]
        return evaluations

    def runs_of(self, candidate: int, generation: int) -> list[Evaluation | str | None]:
        """Per run index, the run's first success, or FAILED (every attempt failed), or PENDING."""
        evaluations = self.evaluations_for(candidate, generation)
        count = max((e.run for e in evaluations), default=-1) + 1
        runs: list[Evaluation | str | None] = []
        for r in range(count):
            tries = [e for e in evaluations if e.run == r]
            success = next((e for e in tries if e.ok), None)
            runs.append(success or (FAILED if len(tries) >= self.config.max_attempts else PENDING))
        return runs

    def successful_runs(self, candidate: int, generation: int) -> list[Evaluation] | None:
        """The successes its objectives aggregate, or None when a run failed every attempt (or none succeeded)."""
        runs = self.runs_of(candidate, generation)
        if not runs or any(not isinstance(r, Evaluation) for r in runs if r is not PENDING):
            return None
        ok = [r for r in runs if isinstance(r, Evaluation)]
        return ok or None

    def objectives_of(self, candidate: int, generation: int) -> dict[str, float] | None:
        """Its objectives: one run's (the first success), or a raced candidate's runs aggregated; None if failed."""
        runs = self.successful_runs(candidate, generation)
        if runs is None:
            return None
        if len(runs) == 1:
            return runs[0].objectives
        return self.config.aggregate.of_runs([r.objectives or {} for r in runs])

    def measures_of(self, candidate: int, generation: int, first: int | None = None) -> dict[str, float]:
        """The constrained measures of its runs (the first `first` only, if given), aggregated like objectives."""
        runs = self.successful_runs(candidate, generation) or []
        runs = runs[:first] if first is not None else runs
        if len(runs) <= 1:
            return runs[0].measures if runs else {}
        return self.config.aggregate.of_runs([r.measures for r in runs])

    def violation_of(self, candidate: int, generation: int, first: int | None = None) -> float:
        """The constraint violation of its (aggregated) measures; 0 without constraints, and 0 for a member whose
        every attempt failed (it ranks last for its failure, not for a violation)."""
        if not self.config.constraints or self.successful_runs(candidate, generation) is None:
            return 0.0
        return total_violation(self.config.constraints, self.measures_of(candidate, generation, first))

    def objective_row(self, candidate: int, generation: int) -> list[float]:
        """Minimised objectives in config order; +inf for a member whose evaluation failed."""
        objectives = self.objectives_of(candidate, generation)
        if objectives is None:
            return [math.inf] * len(self.config.objectives)
        return [float(objectives[name]) for name in self.config.objectives]
