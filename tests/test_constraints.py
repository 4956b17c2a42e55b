"""Constraint domination (ga.constraints): feasible members first in every ranking method, ranked among
themselves only; infeasible ones after them by how far they miss; failed ones last. Degenerate maps never win."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from ga import (
    RANKERS,
    RTABMAP,
    Constraint,
    Evaluation,
    EvaluationRequest,
    MogaConfig,
    ask,
    make_ranker,
    run_to_end,
    start,
    tell,
    total_violation,
)

pools = st.integers(2, 24).flatmap(
    lambda n: st.tuples(
        arrays(np.float64, (n, 3), elements=st.integers(0, 9).map(float)),
        arrays(np.float64, (n,), elements=st.sampled_from([0.0, 0.0, 0.25, 1.0, 3.0])),
    )
)


@pytest.mark.parametrize("name", sorted(RANKERS))
@given(pool=pools)
def test_every_method_ranks_feasible_first_among_themselves_then_by_violation(name, pool):
    F, violation = pool
    ids = np.arange(F.shape[0])
    order = make_ranker(name).rank(F, ids, 7, violation).order.tolist()
    feasible = [i for i in order if violation[i] == 0]
    assert order[: len(feasible)] == feasible  # no infeasible member ahead of a feasible one
    alone = make_ranker(name).rank(F[violation == 0], ids[violation == 0], 7).order  # as if the rest were absent
    assert feasible == [int(ids[violation == 0][i]) for i in alone]
    infeasible = order[len(feasible) :]
    assert [(violation[i], i) for i in infeasible] == sorted((violation[i], i) for i in infeasible)


def test_failed_members_come_after_infeasible_ones():
    F = np.array([[np.inf] * 3, [9, 9, 9], [1, 1, 1], [0, 0, 0]], dtype=float)
    for name in RANKERS:
        order = make_ranker(name).rank(F, np.arange(4), 0, np.array([0.0, 0.0, 0.0, 2.0])).order.tolist()
        assert order == [2, 1, 3, 0], name  # the dominant row 3 misses its constraint: it ranks after both


def test_violation_is_relative_to_the_bound_and_unmeasured_is_unbounded():
    at_least = Constraint(measure="coverage_m2", min=20)
    assert at_least.violation(25) == 0 and at_least.violation(15) == 0.25
    assert Constraint(measure="x", max=0).violation(0.5) == 0.5
    assert total_violation([at_least], {}) == math.inf
    assert total_violation([at_least, Constraint(measure="y", max=4)], {"coverage_m2": 10, "y": 6}) == 0.5 + 0.5
    with pytest.raises(ValueError, match="needs a min or a max"):
        Constraint(measure="coverage_m2")
    with pytest.raises(ValueError, match="exceeds max"):
        Constraint(measure="coverage_m2", min=3, max=1)


def shallow_wins(request: EvaluationRequest) -> Evaluation:
    """Seeing less scores better on every proxy — and covers less: the thesis's degenerate optimum."""
    depth = request.params["Kp/MaxDepth"]
    objectives = {"n_c": depth, "n_e": depth + request.params["Vis/MinInliers"] / 100, "eta": depth / 10}
    return Evaluation.success(request, objectives, measures={"coverage_m2": 10 * depth})


def test_a_coverage_constraint_keeps_degenerate_maps_out_of_the_population():
    base = {"space": RTABMAP, "objectives": ["n_c", "n_e", "eta"], "population_size": 10, "generations": 12}
    free = run_to_end(start(MogaConfig(**base, seed=3)), shallow_wins)
    assert min(free.candidates[c].params["Kp/MaxDepth"] for c in free.population) < 3  # unconstrained: shallow
    bounded = MogaConfig(**base, seed=3, constraints=[Constraint(measure="coverage_m2", min=30)])
    state = run_to_end(start(bounded), shallow_wins)
    assert all(state.candidates[c].params["Kp/MaxDepth"] >= 3 for c in state.population)
    last = state.history[-1]
    assert last.infeasible == sum(m.violation > 0 for m in last.members) and last.infeasible > 0
    assert state.candidates[last.best].params["Kp/MaxDepth"] >= 3 and last.member(last.best).violation == 0
    assert all(last.member(c).violation == 0 for c in last.front)
    first = state.history[0].members
    places = [m.violation > 0 for m in first if m.objectives is not None]
    assert places == sorted(places)  # feasible ones above infeasible ones


def test_an_evaluation_without_the_constrained_measure_fails():
    config = MogaConfig(
        space=RTABMAP,
        objectives=["n_c"],
        population_size=2,
        generations=1,
        constraints=[Constraint(measure="a", min=1)],
    )
    state = start(config)
    first = ask(state)[0]
    state = tell(state, [Evaluation.success(first, {"n_c": 1.0})])
    recorded = state.evaluations[first.candidate][0]
    assert not recorded.ok and "missing constrained measures ['a']" in recorded.error
