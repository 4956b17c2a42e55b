"""The serializable state of one MOGA study: everything needed to resume it anywhere, as pydantic models."""

from __future__ import annotations

import math
from enum import StrEnum
from typing import Any, Literal, Self

from pydantic import BaseModel, ConfigDict, Field, model_validator

from ga.constraints import Constraint, total_violation
from ga.keys import evaluation_key
from ga.space import ParameterSpace, Params

RankingName = Literal["dc", "dr", "sf", "nsga2"]
StrategyName = Literal["ga", "random"]


class EvaluationPolicy(StrEnum):
    """When a pool member is (re-)evaluated (thesis 6.3)."""

    ONCE = "once"
    """Setups 1 and 2: a candidate's first successful evaluation stands for its whole life."""
    EVERY_GENERATION = "every_generation"
    """Setup 3: noisy runs, so every pool member is evaluated afresh each generation with a new seed."""


class MogaConfig(BaseModel):
    """What the engine needs to know about a study; a service's study spec maps onto it."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    space: ParameterSpace
    objectives: list[str] = Field(min_length=1, max_length=16)
    ranking: RankingName = "dr"
    strategy: StrategyName = "ga"
    """How each generation's children are made: `ga` by mutating (and with `crossover_rate`, crossing) the
    parents; `random` drawn from the space independently of them — random search with the GA's bookkeeping (the
    same ranking, (μ+λ) survivors, seeds and evaluations), the baseline a search must beat at equal size."""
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

    @model_validator(mode="after")
    def _check(self) -> Self:
        if len(set(self.objectives)) != len(self.objectives):
            raise ValueError("objectives must not repeat")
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

    @property
    def key(self) -> str:
        return evaluation_key(self.generation, self.candidate, self.attempt)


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

    @property
    def key(self) -> str:
        return evaluation_key(self.generation, self.candidate, self.attempt)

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

    def member(self, candidate: int) -> PoolMember:
        for m in self.members:
            if m.candidate == candidate:
                return m
        raise KeyError(candidate)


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

    def objectives_of(self, candidate: int, generation: int) -> dict[str, float] | None:
        """The first successful evaluation's objectives, or None."""
        for e in self.evaluations_for(candidate, generation):
            if e.ok:
                return e.objectives
        return None

    def violation_of(self, candidate: int, generation: int) -> float:
        """The constraint violation of the first successful evaluation; 0 without constraints, and 0 for a member
        whose every attempt failed (it ranks last for its failure, not for a violation)."""
        if not self.config.constraints:
            return 0.0
        for e in self.evaluations_for(candidate, generation):
            if e.ok:
                return total_violation(self.config.constraints, e.measures)
        return 0.0

    def objective_row(self, candidate: int, generation: int) -> list[float]:
        """Minimised objectives in config order; +inf for a member whose evaluation failed."""
        objectives = self.objectives_of(candidate, generation)
        if objectives is None:
            return [math.inf] * len(self.config.objectives)
        return [float(objectives[name]) for name in self.config.objectives]
