"""Strategies (ga.strategies): every one deterministic for a given seed — the same asks twice, also after a saved
state is restored — and the model-based ones fitted to the trials the state records."""

from __future__ import annotations

import os

import numpy as np
import pytest

from ga import (
    RTABMAP,
    Constraint,
    Evaluation,
    EvaluationPolicy,
    EvaluationRequest,
    MogaConfig,
    StudyState,
    ask,
    hypervolume,
    start,
    tell,
)
from ga.strategies import gp_problem

STRATEGIES = ["ga", "random", "tpe", "gp"]


def config(strategy: str, **overrides) -> MogaConfig:
    base = {"space": RTABMAP, "objectives": ["a", "b"], "strategy": strategy, "population_size": 3, "seed": 9}
    return MogaConfig(**{**base, "generations": 2 if strategy == "gp" else 4, **overrides})


def quadratic(request: EvaluationRequest) -> Evaluation:
    """Two objectives in tension over the thesis's genes: the best depth is 7 m for one, 0 for the other."""
    p = request.params
    a = (p["Kp/MaxDepth"] - 7) ** 2 + 0.1 * p["Vis/MinInliers"]
    b = p["Kp/MaxDepth"] + abs(p["Mem/RehearsalSimilarity"] - 0.2)
    return Evaluation.success(request, {"a": a, "b": b}, measures={"coverage_m2": 10 * p["Mem/RehearsalSimilarity"]})


def asks(config: MogaConfig) -> tuple[list[list[dict]], StudyState]:
    state, asked = start(config), []
    while not state.finished:
        requests = ask(state)
        asked.append([dict(r.params) for r in requests])
        state = tell(state, [quadratic(r) for r in requests])
    return asked, state


def _needs(strategy: str) -> None:
    """gp needs PyTorch: skipped without it, except in CI (.ci/run installs it)."""
    if strategy == "gp" and gp_problem():
        if os.environ.get("CI"):
            pytest.fail("PyTorch must be installed in CI (.ci/run installs torch for strategy gp)")
        pytest.skip(gp_problem())


@pytest.mark.parametrize("strategy", STRATEGIES)
def test_each_strategy_asks_the_same_twice_and_differs_with_the_seed(strategy):
    _needs(strategy)
    first, _ = asks(config(strategy))
    assert asks(config(strategy))[0] == first
    assert asks(config(strategy, seed=10))[0] != first
    for generation in first:
        for params in generation:
            assert RTABMAP.validate_params(params) == params  # within the space, typed as its genes


@pytest.mark.parametrize("strategy", ["tpe", "gp"])
def test_a_restored_state_proposes_the_same_children(strategy):
    _needs(strategy)
    state = start(config(strategy, generations=3))
    state = tell(state, [quadratic(r) for r in ask(state)])  # generation 0 ranked, generation 1's children asked
    restored = StudyState.model_validate_json(state.model_dump_json())
    after, after_restore = (tell(s, [quadratic(r) for r in ask(s)]) for s in (state, restored))
    assert ask(after) == ask(after_restore) and after.candidates == after_restore.candidates


def test_the_model_based_samplers_learn_from_every_evaluation_recorded_as_a_trial():
    _, state = asks(config("tpe", constraints=[Constraint(measure="coverage_m2", min=2.0)]))
    assert len(state.trials) == 6 + 3 * 3  # generation 0 evaluates parents and children, then children only
    assert all(t.values is not None and len(t.values) == 2 for t in state.trials)
    assert any(t.violation > 0 for t in state.trials) and any(t.violation == 0 for t in state.trials)
    _, ga_state = asks(config("ga"))
    assert ga_state.trials == []  # the GA keeps none: its state stays as small as before


def test_in_setup_3_every_pool_member_is_a_fresh_trial_each_generation():
    _, state = asks(config("tpe", policy=EvaluationPolicy.EVERY_GENERATION))
    assert len(state.trials) == 4 * 6


def test_tpe_finds_more_of_the_front_than_random_search_on_a_smooth_problem():
    """Not a benchmark (bench/tuning.py is): a sanity check that TPE's proposals use what it was told. Both studies'
    every evaluation against one reference point, on three study seeds."""

    def covered(strategy: str, seed: int) -> float:
        state = asks(config(strategy, generations=12, seed=seed))[1]
        points = [[e.objectives[o] for o in ("a", "b")] for es in state.evaluations.values() for e in es if e.ok]
        return hypervolume(np.array(points), [60.0, 12.0])

    for seed in (1, 2, 3):
        assert covered("tpe", seed) > covered("random", seed), seed
