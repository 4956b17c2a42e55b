import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ga import (
    RTABMAP,
    Evaluation,
    EvaluationPolicy,
    EvaluationRequest,
    MogaConfig,
    StudyState,
    ask,
    dominance_rank,
    hypervolume,
    outstanding,
    run_to_end,
    start,
    tell,
)

OBJECTIVES = ["n_c", "n_e", "eta"]


def config(**overrides) -> MogaConfig:
    base = {"space": RTABMAP, "objectives": OBJECTIVES, "population_size": 8, "generations": 4, "seed": 11}
    return MogaConfig(**{**base, **overrides})


def synthetic(request: EvaluationRequest) -> Evaluation:
    """A deterministic stand-in for a mapping run with a trade-off between the objectives."""
    p = request.params
    depth, inliers, rehearsal = p["Kp/MaxDepth"], p["Vis/MinInliers"], p["Mem/RehearsalSimilarity"]
    noise = np.random.default_rng(request.seed).normal(0, 0.01)
    return Evaluation.success(
        request,
        {
            "n_c": round(40 + 3 * abs(depth - 4) + inliers),
            "n_e": round(30 - inliers + rehearsal * 3),
            "eta": 0.01 + 0.001 * depth + noise * 0.0,
        },
    )


def test_generation_zero_is_parents_then_one_child_each():
    state = start(config())
    assert len(state.population) == 8 and len(state.pool) == 16
    assert state.pool[:8] == state.population
    children = [state.candidates[c] for c in state.pool[8:]]
    assert [c.parent for c in children] == state.population
    assert len(ask(state)) == 16


def test_same_seed_same_study_and_different_seed_differs():
    a = run_to_end(start(config()), synthetic)
    b = run_to_end(start(config()), synthetic)
    c = run_to_end(start(config(seed=12)), synthetic)
    assert a.model_dump_json() == b.model_dump_json()
    assert a.population != c.population or a.candidates != c.candidates


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 1000), st.sampled_from(["dc", "dr", "sf", "nsga2"]))
def test_state_round_trips_through_json(seed, ranking):
    state = start(config(seed=seed, ranking=ranking, generations=3))
    state = tell(state, [synthetic(r) for r in ask(state)][:5])
    state = tell(state, [synthetic(r) for r in ask(state)])
    again = StudyState.model_validate_json(state.model_dump_json())
    assert again == state
    assert again.model_dump_json() == state.model_dump_json()
    assert run_to_end(again, synthetic) == run_to_end(state, synthetic)


def test_setup_2_asks_only_for_new_children():
    state = start(config(policy=EvaluationPolicy.ONCE))
    state = tell(state, [synthetic(r) for r in ask(state)])
    assert state.generation == 1
    asked = {r.candidate for r in ask(state)}
    children = set(state.pool[8:])
    assert asked == children
    assert all(state.candidates[c].born == 1 for c in asked)


def test_setup_3_asks_for_every_pool_member_with_fresh_seeds():
    state = start(config(policy=EvaluationPolicy.EVERY_GENERATION))
    first = {r.candidate: r.seed for r in ask(state)}
    state = tell(state, [synthetic(r) for r in ask(state)])
    second = {r.candidate: r.seed for r in ask(state)}
    assert set(second) == set(state.pool)
    survivors = set(state.population)
    assert all(second[c] != first[c] for c in survivors)


def test_selection_keeps_the_best_of_parents_and_children():
    state = start(config(ranking="dr", population_size=10, generations=2))
    state = tell(state, [synthetic(r) for r in ask(state)])
    record = state.history[0]
    F = np.array([[record.member(c).objectives[o] for o in OBJECTIVES] for c in [m.candidate for m in record.members]])
    rank = dominance_rank(F)
    kept = [m.survived for m in record.members]
    assert sum(kept) == 10
    # every survivor has a dominance rank no worse than every member that was dropped
    assert max(rank[np.array(kept)]) <= min(rank[~np.array(kept)])
    assert state.population == [m.candidate for m in record.members[:10]]


def test_duplicates_stale_results_and_the_first_result_win():
    state = start(config())
    requests = ask(state)
    first = synthetic(requests[0])
    other = Evaluation.success(requests[0], {"n_c": 1.0, "n_e": 1.0, "eta": 0.0})
    state = tell(state, [first, other, first])
    assert state.evaluations[requests[0].candidate] == [first]
    assert tell(state, [other]) is state  # nothing new
    state = tell(state, [synthetic(r) for r in ask(state)])
    stale = synthetic(requests[1])
    assert tell(state, [stale]) is state


def test_failures_are_retried_then_ranked_last_never_dropped():
    cfg = config(max_attempts=2, generations=2)
    state = start(cfg)
    victim = state.pool[3]

    def flaky(request):
        if request.candidate == victim:
            return Evaluation.failure(request, "worker lost")
        return synthetic(request)

    state = tell(state, [flaky(r) for r in ask(state)])
    assert [r.candidate for r in ask(state)] == [victim] and ask(state)[0].attempt == 1
    state = tell(state, [flaky(r) for r in ask(state)])
    record = state.history[0]
    assert record.members[-1].candidate == victim and record.members[-1].objectives is None
    assert record.failed == 1 and len(record.members) == 16
    assert [e.error for e in state.evaluations[victim]] == ["worker lost", "worker lost"]


def test_incomplete_or_non_finite_objectives_fail_the_evaluation():
    state = start(config())
    request = ask(state)[0]
    state = tell(state, [Evaluation.success(request, {"n_c": 3.0, "n_e": float("nan"), "eta": 0.1})])
    (recorded,) = state.evaluations[request.candidate]
    assert not recorded.ok and "non-finite" in recorded.error


def test_sf_records_the_current_objective():
    state = run_to_end(start(config(ranking="sf", switch_every=2, generations=5)), synthetic)
    assert [r.current_objective for r in state.history] == ["n_c", "n_c", "n_e", "n_e", "eta"]


def test_summary_has_front_hypervolume_and_a_fixed_reference():
    state = run_to_end(start(config(generations=5)), synthetic)
    assert state.finished and len(state.history) == 5
    reference = state.hv_reference
    assert reference is not None and len(reference) == 3
    volumes = [r.hypervolume for r in state.history]
    assert all(v is not None and v > 0 for v in volumes)
    last = state.history[-1]
    front = np.array([[last.member(c).objectives[o] for o in OBJECTIVES] for c in last.front])
    assert last.hypervolume == hypervolume(front, reference)
    assert last.fittest == last.members[0].candidate and last.front
    assert all(last.member(c).nondominated for c in last.front)


def test_a_compact_state_steps_exactly_like_the_full_one():
    from ga import compact

    for policy in EvaluationPolicy:
        full = start(config(policy=policy, generations=4))
        small = compact(full)
        while not full.finished:
            results = [synthetic(r) for r in ask(full)]
            assert ask(small) == ask(full)
            full, small = tell(full, results), compact(tell(small, results))
            assert small.population == full.population and small.pool == full.pool
            assert small.history == [] and set(small.candidates) <= set(full.candidates)
        assert small.finished


def test_outstanding_counts_what_ask_would_return_in_every_state():
    for policy in EvaluationPolicy:
        state = start(config(policy=policy, max_attempts=2, generations=3))
        while not state.finished:
            requests = ask(state)
            assert outstanding(state) == len(requests) > 0
            half = [synthetic(r) if r.candidate % 2 else Evaluation.failure(r, "lost") for r in requests]
            state = tell(state, half)  # failures retried once, then ranked last
            assert outstanding(state) == len(ask(state))
        assert outstanding(state) == 0 == len(ask(state))


def test_random_search_draws_children_from_the_space_not_from_their_parents():
    """strategy random: every child is nobody's, drawn across the whole space (not one gene from a parent); the
    rest of the study is the GA's; the same seed asks for the same runs twice."""
    state = start(config(strategy="random", population_size=30))
    children = [state.candidates[cid] for cid in state.pool[30:]]
    assert all(c.parent is None for c in children)
    parents = [state.candidates[cid].params for cid in state.pool[:30]]
    changed = [sum(c.params[g] != p[g] for g in c.params) for c, p in zip(children, parents, strict=True)]
    assert max(changed) == 3  # a GA child differs from its parent in one gene; a random draw in all three
    ga_children = [start(config(population_size=30)).candidates[cid] for cid in range(30, 60)]
    assert all(c.parent is not None for c in ga_children)
    assert ask(start(config(strategy="random"))) == ask(start(config(strategy="random")))
    finished = run_to_end(start(config(strategy="random")), synthetic)
    assert finished.finished and len(finished.history) == 4
    assert run_to_end(start(config(strategy="random")), synthetic).history == finished.history
