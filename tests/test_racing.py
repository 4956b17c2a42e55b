"""Racing (ga.racing) and aggregates (ga.aggregate): a clearly worse candidate stops after min_runs, a tied one runs
to max_runs, the race replays the same from any saved state, and the ranking sees each member's runs combined."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from ga import (
    RTABMAP,
    Aggregate,
    Constraint,
    Evaluation,
    EvaluationPolicy,
    EvaluationRequest,
    MogaConfig,
    Racing,
    StudyState,
    ask,
    race_status,
    start,
    tell,
)
from ga.racing import FAILED, PENDING, RunTable, race
from ga.seeds import generation_seed, race_seed, repeat_seed

RACING = Racing(min_runs=2, max_runs=6, alpha=0.05)
ELITIST = Racing(min_runs=2, max_runs=6, alpha=0.05, elitist=True)


def table(**rows: list) -> RunTable:
    """A run table from candidate id → per-run values (a number per run, one objective)."""
    return RunTable(
        rows={
            int(c[1:]): [v if v is PENDING or v == FAILED else np.array([float(v)]) for v in runs]
            for c, runs in rows.items()
        }
    )


def test_a_clearly_worse_candidate_stops_after_min_runs_and_a_tied_one_runs_on():
    status = race(table(c0=[1.0, 1.1], c1=[5.0, 5.2], c2=[1.1, 1.0]), RACING)
    assert status.eliminated == {1: 0} and status.runs[1] == 2
    assert status.needed == [(0, 2), (2, 2)]  # the tied pair gets run 2, the loser nothing
    full = race(table(c0=[1.0, 1.1, 0.9, 1.2, 1.0, 1.1], c1=[5.0, 5.2], c2=[1.1, 1.0, 1.2, 0.9, 1.1, 1.0]), RACING)
    assert full.over and full.runs == {0: 6, 1: 2, 2: 6} and full.eliminated == {1: 0}


def test_nothing_is_decided_before_every_member_has_min_runs():
    status = race(table(c0=[1.0], c1=[5.0, 5.2]), RACING)
    assert status.needed == [(0, 1)] and status.eliminated == {}


def test_a_difference_within_the_noise_is_not_enough():
    """Worse on average but with a spread the two runs cannot see past: it stays in the race."""
    status = race(table(c0=[1.0, 3.0], c1=[2.0, 2.5]), RACING)
    assert status.eliminated == {} and status.needed == [(0, 2), (1, 2)]


def test_deterministic_runs_decide_by_sign_and_a_tie_is_never_eliminated():
    status = race(table(c0=[2.0, 2.0], c1=[2.0, 2.0], c2=[2.5, 2.5]), RACING)
    assert status.eliminated == {2: 0}


def test_a_failed_run_takes_its_candidate_out_and_the_race_goes_on():
    status = race(table(c0=[1.0, 1.1], c1=[FAILED], c2=[5.0, 5.1]), RACING)
    assert status.failed == {1} and status.eliminated == {2: 0} and status.needed == [(0, 2)]


def test_a_member_failing_mid_race_keeps_the_eliminations_it_made_and_gets_no_more_runs():
    before = race(table(c0=[1.0, 1.1], c1=[5.0, 5.2], c2=[1.1, 1.0]), RACING)
    after = race(table(c0=[1.0, 1.1, FAILED], c1=[5.0, 5.2], c2=[1.1, 1.0]), RACING)
    assert before.eliminated == after.eliminated == {1: 0}
    assert after.failed == {0} and after.needed == [(2, 2)]


def test_an_infeasible_incumbent_never_eliminates_a_feasible_candidate():
    rows = table(c0=[1.0, 1.1], c1=[5.0, 5.2]).rows
    infeasible_best = RunTable(rows=rows, violation=lambda c, k: 1.0 if c == 0 else 0.0)
    assert race(infeasible_best, RACING).eliminated == {}
    assert race(RunTable(rows=rows, violation=lambda c, k: 1.0 if c == 1 else 0.0), RACING).eliminated == {1: 0}


def test_multi_objective_elimination_needs_dominance_on_every_objective():
    trade_off = RunTable(rows={0: [np.array([1.0, 9.0])] * 2, 1: [np.array([9.0, 1.0]), np.array([9.1, 1.0])]})
    assert race(trade_off, RACING).eliminated == {}
    worse = RunTable(rows={0: [np.array([1.0, 1.0])] * 2, 1: [np.array([9.0, 1.0]), np.array([9.1, 1.0])]})
    assert race(worse, RACING).eliminated == {1: 0}


def test_racing_bounds_are_checked():
    with pytest.raises(ValidationError, match="min_runs ≤ max_runs"):
        Racing(min_runs=5, max_runs=3)
    with pytest.raises(ValidationError):
        Racing(min_runs=1)  # a paired test needs two runs
    with pytest.raises(ValidationError, match="every_generation"):
        MogaConfig(space=RTABMAP, objectives=["n_c"], racing=RACING)
    with pytest.raises(ValidationError, match="policy once"):
        MogaConfig(space=RTABMAP, objectives=["n_c"], policy="every_generation", racing=ELITIST)


def test_run_r_of_a_racing_generation_meets_the_noise_of_repeat_r():
    assert [race_seed(7, 3, r) for r in range(4)] == [repeat_seed(generation_seed(7, 3), r) for r in range(4)]


# --- the engine, racing -------------------------------------------------------------------------------------


def racing_config(**overrides) -> MogaConfig:
    base = {
        "space": RTABMAP,
        "objectives": ["n_c", "n_e"],
        "policy": EvaluationPolicy.EVERY_GENERATION,
        "population_size": 6,
        "generations": 3,
        "seed": 5,
        "racing": RACING,
    }
    return MogaConfig(**{**base, **overrides})


def noisy(request: EvaluationRequest) -> Evaluation:
    """A noisy trade-off: a candidate's true quality plus run noise drawn from the run's seed (shared by all)."""
    p = request.params
    noise = np.random.default_rng(request.seed).normal(0, 1, 2)
    n_c = 40 + 3 * abs(p["Kp/MaxDepth"] - 4) + p["Vis/MinInliers"] + noise[0]
    n_e = 30 - p["Vis/MinInliers"] + 3 * p["Mem/RehearsalSimilarity"] + noise[1]
    return Evaluation.success(request, {"n_c": float(n_c), "n_e": float(n_e)})


def run(config: MogaConfig, evaluate=noisy) -> tuple[StudyState, list[list[str]]]:
    state, asked = start(config), []
    while not state.finished:
        requests = ask(state)
        asked.append([f"{r.key}@{r.seed}" for r in requests])
        state = tell(state, [evaluate(r) for r in requests])
    return state, asked


def test_a_racing_study_is_deterministic_and_spends_fewer_runs_than_max_runs_each():
    state, asked = run(racing_config())
    again, asked_again = run(racing_config())
    assert asked == asked_again and state.history == again.history
    pool = 2 * state.config.population_size
    for record in state.history:
        assert record.runs is not None and record.runs + record.runs_saved == pool * RACING.max_runs
        assert record.eliminated == sum(m.eliminated_by is not None for m in record.members) > 0
        assert sum(m.runs for m in record.members) == record.runs  # no failures here
        for m in record.members:
            assert m.runs == RACING.max_runs or (m.eliminated_by is not None and m.runs >= RACING.min_runs)
    assert run(racing_config(seed=6))[1] != asked


def test_the_eliminated_rank_after_the_rest_and_every_run_of_a_round_shares_its_seed():
    state, asked = run(racing_config())
    for record in state.history:
        places = [m.eliminated_by is not None for m in record.members]
        assert places == sorted(places)  # every survivor of the race before every eliminated member
    seeds_of_run: dict[str, set[str]] = {}
    for entry in asked[0]:  # generation 0's first ask: runs 0 and 1 of every member
        key, seed = entry.rsplit("@", 1)
        seeds_of_run.setdefault("r1" if "-r1-" in key else "r0", set()).add(seed)
    assert sorted(seeds_of_run) == ["r0", "r1"] and all(len(s) == 1 for s in seeds_of_run.values())
    assert len(asked[0]) == 2 * 2 * state.config.population_size


def test_an_elitist_race_keeps_each_members_runs_and_races_the_children_on_the_parents_seeds():
    config = racing_config(policy=EvaluationPolicy.ONCE, racing=ELITIST, generations=4)
    state, asked = run(config)
    assert run(config)[1] == asked  # deterministic
    seeds = {race_seed(config.seed, 0, r) for r in range(ELITIST.max_runs)}
    assert {int(entry.rsplit("@", 1)[1]) for generation in asked for entry in generation} <= seeds
    for record in state.history[1:]:
        g = record.generation
        kept = [m for m in record.members if state.candidates[m.candidate].born < g]
        new = [m for m in record.members if state.candidates[m.candidate].born == g]
        runs_now = [e for m in record.members for e in state.evaluations[m.candidate] if e.generation == g]
        assert {e.candidate for e in runs_now} <= {m.candidate for m in new} | {
            m.candidate for m in kept if m.eliminated_by is not None or m.runs < ELITIST.max_runs
        }  # a parent that ran to max_runs runs no more
        assert record.runs == len(runs_now) and record.runs + record.runs_saved == len(new) * ELITIST.max_runs
        for m in kept:  # ranked on every run it has, from whichever generation
            assert m.runs == sum(e.ok for e in state.evaluations[m.candidate])
    spent = sum(r.runs for r in state.history)
    every = run(racing_config(generations=4))[0]
    assert spent < sum(r.runs for r in every.history)  # parents are not re-run


def test_a_raced_member_is_ranked_on_its_runs_combined():
    state, _ = run(racing_config(generations=1, aggregate=Aggregate(how="worst")))
    record = state.history[0]
    for m in record.members:
        runs = [e.objectives for e in state.evaluations[m.candidate] if e.ok]
        assert m.objectives == {name: max(r[name] for r in runs) for name in ("n_c", "n_e")}


def test_a_saved_racing_state_replays_the_same_race():
    state = start(racing_config())
    state = tell(state, [noisy(r) for r in ask(state)])  # min_runs of everyone: the first decisions are made
    restored = StudyState.model_validate_json(state.model_dump_json())
    assert race_status(restored) == race_status(state) and ask(restored) == ask(state)


def test_constraints_see_a_raced_members_runs_combined():
    constrained = racing_config(generations=1, constraints=[Constraint(measure="coverage_m2", min=10.0)])

    def covering(request: EvaluationRequest) -> Evaluation:
        base = noisy(request)
        return base.model_copy(update={"measures": {"coverage_m2": 9.0 + request.run}})  # mean of 0..5: 11.5

    state, _ = run(constrained, covering)
    for m in state.history[0].members:
        assert (m.violation > 0) == (m.runs <= 2)  # 2 runs: mean 9.5 < 10


# --- aggregates ---------------------------------------------------------------------------------------------


def test_each_aggregate_combines_runs_as_named():
    runs = [1.0, 2.0, 9.0, 4.0]
    assert Aggregate().of(runs) == 4.0
    assert Aggregate(how="median").of(runs) == 3.0
    assert Aggregate(how="worst").of(runs) == 9.0
    assert Aggregate(how="cvar", cvar_level=0.5).of(runs) == 6.5  # the worst half: 9 and 4
    assert Aggregate(how="cvar", cvar_level=0.1).of(runs) == 9.0  # at least one run
    assert Aggregate(how="worst").of([0.0, 1.0, 0.0, 0.0], "broken_runs") == 0.25  # a rate: always the mean
    assert Aggregate(how="cvar", cvar_level=0.25).label() == "CVaR 25 %"
