"""Where a generation's children come from: the GA's variation, random draws, or Optuna's samplers.

Each strategy is one `Strategy` subclass overriding `children`: given the state (its population, and for the
model-based samplers every trial so far) and the study's generator, it proposes one child per parent. Everything
else — ranking, (μ+λ) survival, seeds, racing, reports — is the engine's and the same for every strategy, so a
comparison between strategies compares only how they propose.

`tpe` and `gp` ask Optuna (multi-objective TPE; a Gaussian process) through its ask/tell interface on an in-memory
study rebuilt each generation from the trials the state records: the sampler's seed is drawn from the study's own
generator, so a restart rebuilds the same study and proposes the same children. Constraint violations reach
Optuna as its trial constraints (≤ 0 feasible). A generation's children are asked one after another without a
tell in between — a batch of |P| asks in flight, which TPE's constant liar and GP's pending-trial handling take
into account.
"""

from __future__ import annotations

import warnings
from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np

from ga.space import Gene, Params
from ga.state import Evaluation, StudyState, Trial
from ga.variation import make_children

Offspring = list[tuple[Params, int | None]]
"""(child's parameters, its parent's id or None) per child."""


class Strategy(ABC):
    name: ClassVar[str]
    keeps_trials: ClassVar[bool] = False
    """Whether the engine must record every evaluated member as a trial for it (the model-based samplers)."""

    @abstractmethod
    def children(self, state: StudyState, rng: np.random.Generator) -> Offspring:
        """One child per member of `state.population`."""


class Genetic(Strategy):
    """The thesis's: each parent's child by one-gene mutation (`crossover_rate`: some by uniform crossover)."""

    name = "ga"

    def children(self, state: StudyState, rng: np.random.Generator) -> Offspring:
        parents = [state.candidates[cid] for cid in state.population]
        made = make_children([p.params for p in parents], state.config.space, rng, state.config.crossover_rate)
        return [(params, parent.id) for params, parent in zip(made, parents, strict=True)]


class RandomSearch(Strategy):
    """Children drawn uniformly from the space, nobody's: the baseline a search must beat at the same size."""

    name = "random"

    def children(self, state: StudyState, rng: np.random.Generator) -> Offspring:
        return [(state.config.space.sample(rng), None) for _ in state.population]


class OptunaSampler(Strategy):
    """Children asked of an Optuna sampler fitted to every trial so far."""

    keeps_trials = True

    def children(self, state: StudyState, rng: np.random.Generator) -> Offspring:
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        space = state.config.space
        distributions = {g.name: _distribution(g) for g in space.genes}
        seed = int(rng.integers(0, 2**31 - 1))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # experimental-feature notices, not the user's concern
            study = optuna.create_study(
                directions=["minimize"] * len(state.config.objectives), sampler=self.sampler(seed)
            )
            study.add_trials([_frozen(t, distributions) for t in state.trials])
            asked = [study.ask(distributions) for _ in state.population]
        return [(space.validate_params(trial.params), None) for trial in asked]

    @abstractmethod
    def sampler(self, seed: int):
        """The Optuna sampler, seeded."""


class TreeParzen(OptunaSampler):
    """Optuna's TPE (multi-objective when the study has several objectives), multivariate, constant liar."""

    name = "tpe"

    def sampler(self, seed: int):
        from optuna.samplers import TPESampler

        return TPESampler(seed=seed, multivariate=True, constant_liar=True)


class GaussianProcess(OptunaSampler):
    """Optuna's GP sampler (log EHVI for several objectives; needs PyTorch)."""

    name = "gp"

    def sampler(self, seed: int):
        from optuna.samplers import GPSampler

        return GPSampler(seed=seed)


def _distribution(gene: Gene):
    from optuna.distributions import FloatDistribution, IntDistribution

    if gene.kind == "int":
        return IntDistribution(int(gene.low), int(gene.high))
    return FloatDistribution(float(gene.low), float(gene.high))


def _frozen(trial: Trial, distributions: dict):
    import optuna

    params = {name: trial.params[name] for name in distributions}
    if trial.values is None:
        return optuna.trial.create_trial(state=optuna.trial.TrialState.FAIL, params=params, distributions=distributions)
    return optuna.trial.create_trial(
        values=trial.values, params=params, distributions=distributions, constraints={"violation": trial.violation}
    )


STRATEGIES: dict[str, type[Strategy]] = {s.name: s for s in (Genetic, RandomSearch, TreeParzen, GaussianProcess)}


def make_strategy(name: str) -> Strategy:
    return STRATEGIES[name]()


def trials_of(state: StudyState, F: np.ndarray, violation: np.ndarray) -> list[Trial]:
    """The trials a ranked generation adds: every pool member it evaluated (setups 1–2: the new children; setup 3:
    the whole pool, each a fresh noisy observation; an elitist race: the members new to it), failed ones as
    failures."""
    g = state.generation
    fresh = [i for i, cid in enumerate(state.pool) if _first_evaluated_in(state.evaluations_for(cid, g), g)]
    return [
        Trial(
            params=state.candidates[state.pool[i]].params,
            values=[float(v) for v in F[i]] if np.isfinite(F[i]).all() else None,
            violation=float(violation[i]),
        )
        for i in fresh
    ]


def gp_problem() -> str | None:
    """Why `strategy: gp` cannot run here (Optuna's GP sampler needs PyTorch), or None."""
    try:
        import torch  # noqa: F401
    except ImportError:
        return "strategy gp needs PyTorch (Optuna's GPSampler): pip install 'mogaslam[gp]'"
    return None


def _first_evaluated_in(evaluations: list[Evaluation], generation: int) -> bool:
    """Whether these evaluations (those that decide a member in `generation`) began in it."""
    return any(e.generation == generation for e in evaluations) and not any(
        e.generation < generation for e in evaluations
    )
