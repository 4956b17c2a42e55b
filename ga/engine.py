"""The ask/tell engine: pure functions from one `StudyState` to the next.

`ask(state)` lists the evaluations the current generation still needs; `tell(state, results)` records results
and, once every pool member is resolved (evaluated, or failed `max_attempts` times), ranks the pool, keeps the
best |P| (μ+λ truncation, thesis 6.2.1), and breeds the next generation's children.

Nothing here does I/O or keeps hidden state, so a controller may call `ask` as often as it likes, deliver a
result twice, or restart from a saved state: the first result for a (generation, candidate, attempt) wins,
later copies and results for past generations are ignored, and every seed is a function of the study seed.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable

import numpy as np

from ga.racing import RaceStatus, RunTable, race
from ga.ranking import Ranking, SwitchingFitness, make_ranker
from ga.seeds import generator_from_state, generator_state, race_seed, run_seed, study_generator
from ga.state import Candidate, Evaluation, EvaluationRequest, MogaConfig, StudyState
from ga.strategies import make_strategy, trials_of
from ga.summary import summarise


def start(config: MogaConfig) -> StudyState:
    """Generation 0: |P| random parameter sets and one child each."""
    rng = study_generator(config.seed)
    parents = [Candidate(id=i, params=config.space.sample(rng), born=0) for i in range(config.population_size)]
    state = StudyState(
        config=config,
        candidates={c.id: c for c in parents},
        population=[c.id for c in parents],
        pool=[],
        hv_reference=config.hv_reference,
        rng_state=generator_state(rng),
        next_id=config.population_size,
    )
    return _breed(state)


def ask(state: StudyState) -> list[EvaluationRequest]:
    """The evaluations still needed before the current generation can be ranked (or, racing, before its race can
    go on), in pool order."""
    return [
        EvaluationRequest(
            candidate=cid,
            generation=state.generation,
            attempt=attempt,
            run=run,
            seed=_seed(state, cid, run),
            params=state.candidates[cid].params,
        )
        for cid, run, attempt in _outstanding(state)
    ]


def _seed(state: StudyState, cid: int, run: int) -> int:
    config = state.config
    if config.racing is not None:  # an elitist race's seeds are generation 0's, for every generation
        return race_seed(config.seed, 0 if config.racing.elitist else state.generation, run)
    return run_seed(config.seed, state.generation, cid, config.paired)


def outstanding(state: StudyState) -> int:
    """How many evaluations `ask` would return, without building them (a controller asks this at every step)."""
    return len(_outstanding(state))


def _outstanding(state: StudyState) -> list[tuple[int, int, int]]:
    """(candidate, run, next attempt) of the runs with neither a success nor every attempt used up that the
    generation needs now: run 0 of every pool member, or, racing, the runs the race asks for next."""
    if state.finished:
        return []
    racing = state.config.racing is not None
    needed = race_status(state).needed if racing else [(cid, 0) for cid in state.pool]
    pending = []
    for cid, run in needed:
        tries = [e for e in state.evaluations_for(cid, state.generation) if e.run == run]
        if any(e.ok for e in tries) or len(tries) >= state.config.max_attempts:
            continue
        pending.append((cid, run, len(tries)))
    return pending


def race_status(state: StudyState) -> RaceStatus:
    """The current generation's race, replayed from its recorded runs (a racing study only)."""
    assert state.config.racing is not None
    relevant = _relevant_objectives(state)
    rows = {}
    for cid in state.pool:
        rows[cid] = [
            np.array([float((run.objectives or {})[name]) for name in relevant]) if isinstance(run, Evaluation) else run
            for run in state.runs_of(cid, state.generation)
        ]
    table = RunTable(rows=rows, violation=lambda cid, k: state.violation_of(cid, state.generation, first=k))
    return race(table, state.config.racing)


def race_progress(state: StudyState) -> tuple[int, int]:
    """(runs of the current generation resolved, the most it can still come to): every contender may run on to
    max_runs, the eliminated and the failed get no more; an elitist race's runs kept from earlier generations
    are not this generation's."""
    assert state.config.racing is not None
    g = state.generation
    status = race_status(state)
    runs = {cid: state.runs_of(cid, g) for cid in state.pool}
    resolved = {cid: sum(r is not None for r in rs) for cid, rs in runs.items()}
    kept = sum(1 for rs in runs.values() for r in rs if isinstance(r, Evaluation) and r.generation < g)
    out = status.eliminated.keys() | status.failed
    remaining = sum(state.config.racing.max_runs - resolved[cid] for cid in state.pool if cid not in out)
    done = sum(resolved.values()) - kept
    return done, done + remaining


def _relevant_objectives(state: StudyState) -> list[str]:
    """The objectives the generation's ranking decides on: SF's current one, or all of them."""
    config = state.config
    if config.ranking == SwitchingFitness.name:
        index = SwitchingFitness(config.switch_every).objective_index(state.generation, len(config.objectives))
        return [config.objectives[index]]
    return list(config.objectives)


def tell(state: StudyState, results: Iterable[Evaluation]) -> StudyState:
    """A new state with `results` recorded, advanced by one generation if that completed it."""
    wanted = {r.key: r for r in ask(state)}
    accepted: dict[int, list[Evaluation]] = {}
    for result in results:
        request = wanted.pop(result.key, None)
        if request is None:
            continue  # a duplicate, a stale generation, or an attempt already recorded
        measures = [c.measure for c in state.config.constraints]
        accepted.setdefault(result.candidate, []).append(_checked(result, request, state.config.objectives, measures))
    if not accepted:
        return state
    evaluations = {**state.evaluations}
    for cid, new in accepted.items():
        evaluations[cid] = [*evaluations.get(cid, []), *new]
    state = state.model_copy(update={"evaluations": evaluations})
    return _advance(state) if not _outstanding(state) else state


def run_to_end(state: StudyState, evaluate) -> StudyState:
    """Drive a study in-process: the reference loop a distributed controller must agree with."""
    while not state.finished:
        state = tell(state, [evaluate(request) for request in ask(state)])
    return state


def _checked(result: Evaluation, request: EvaluationRequest, objectives: list[str], measures: list[str]) -> Evaluation:
    """The result as recorded: its seed is the request's; an objective the run reported among its measures (a truth
    measure such as `ate`) joins its objectives; incomplete or non-finite objectives, or a constrained measure it
    does not report, fail it."""
    kept = {m: result.measures[m] for m in measures if m in result.measures}  # what the constraints bound only
    result = result.with_objectives_from_measures(objectives)
    result = result.model_copy(update={"seed": request.seed, "measures": kept})
    if not result.ok:
        return result
    assert result.objectives is not None
    missing = [name for name in objectives if name not in result.objectives]
    bad = [name for name in objectives if name in result.objectives and not math.isfinite(result.objectives[name])]
    unmeasured = [m for m in measures if not math.isfinite(result.measures.get(m, math.nan))]
    if missing or bad or unmeasured:
        reason = (
            f"missing objectives {missing}"
            if missing
            else f"non-finite objectives {bad}"
            if bad
            else f"missing constrained measures {unmeasured}"
        )
        return Evaluation.failure(request, f"invalid result: {reason}", **result.info)
    return result


def _advance(state: StudyState) -> StudyState:
    """Rank the complete pool, keep the best |P|, and breed the next generation (or finish). Racing: members
    ranked on their aggregated runs, the eliminated after the rest (each was shown worse than an incumbent)."""
    config = state.config
    F = np.array([state.objective_row(cid, state.generation) for cid in state.pool], dtype=float)
    ids = np.array(state.pool)
    violation = np.array([state.violation_of(cid, state.generation) for cid in state.pool])
    ranker = make_ranker(config.ranking, switch_every=config.switch_every)
    ranking = ranker.rank(F, ids, state.generation, violation)
    status = race_status(state) if config.racing is not None else None
    if status is not None:
        ranking = _eliminated_last(ranking, F, [cid in status.eliminated for cid in state.pool])
    survivors = [int(ids[i]) for i in ranking.order[: config.population_size]]
    hv_reference = state.hv_reference or _reference_from(F)
    record = summarise(state, F, ranking, survivors, hv_reference, violation, status)
    trials = [*state.trials, *trials_of(state, F, violation)] if make_strategy(config.strategy).keeps_trials else []
    state = state.model_copy(
        update={
            "history": [*state.history, record],
            "population": survivors,
            "hv_reference": hv_reference,
            "trials": trials,
        }
    )
    if record.failed == len(record.members):
        return state.model_copy(update={"pool": [], "finished": True, "stopped": _all_failed(state)})
    if state.generation + 1 >= config.generations:
        return state.model_copy(update={"pool": [], "finished": True})
    return _breed(state.model_copy(update={"generation": state.generation + 1}))


def _eliminated_last(ranking: Ranking, F: np.ndarray, eliminated: list[bool]) -> Ranking:
    """The order with the eliminated members after every other successful one (in their own order), before the
    failed ones."""
    failed = ~np.isfinite(F).all(axis=1)
    tiers = [[i for i in ranking.order if not failed[i] and not eliminated[i]]]
    tiers += [[i for i in ranking.order if eliminated[i]], [i for i in ranking.order if failed[i]]]
    order = np.array([i for tier in tiers for i in tier], dtype=ranking.order.dtype)
    return Ranking(order=order, score=ranking.score, score_name=ranking.score_name)


def _all_failed(state: StudyState) -> str:
    """One line for a generation in which no member succeeded: breeding from it would only repeat the failure
    (a world no worker has, a runner that crashes), so the study stops and says the commonest reason."""
    errors = [
        e.error or ""
        for cid in state.pool
        for e in state.evaluations_for(cid, state.generation)
        if e.generation == state.generation
    ]
    reason, count = Counter(errors).most_common(1)[0] if errors else ("no evaluation was made", 0)
    return (
        f"every evaluation of generation {state.generation} failed ({len(state.pool)} candidates, "
        f"{len(errors)} attempts); commonest reason ({count}×): {reason}"
    )


def _breed(state: StudyState) -> StudyState:
    """One child per member of the current population, made by the study's strategy (ga.strategies); the pool
    becomes parents then children."""
    rng = generator_from_state(state.rng_state)
    offspring = make_strategy(state.config.strategy).children(state, rng)
    next_id = state.next_id
    children = [
        Candidate(id=next_id + i, params=params, parent=parent, born=state.generation)
        for i, (params, parent) in enumerate(offspring)
    ]
    return state.model_copy(
        update={
            "candidates": {**state.candidates, **{c.id: c for c in children}},
            "pool": [*state.population, *(c.id for c in children)],
            "rng_state": generator_state(rng),
            "next_id": next_id + len(children),
        }
    )


def compact(state: StudyState) -> StudyState:
    """The state with only what the engine still needs: the current pool's candidates and evaluations, no
    history. `ask`/`tell` behave exactly as on the full state; a controller archives the rest itself."""
    keep = set(state.pool) | set(state.population)
    return state.model_copy(
        update={
            "candidates": {cid: c for cid, c in state.candidates.items() if cid in keep},
            "evaluations": {cid: e for cid, e in state.evaluations.items() if cid in keep},
            "history": [],
        }
    )


def _reference_from(F: np.ndarray) -> list[float] | None:
    """The study's hypervolume reference, fixed from its first ranked generation: the worst value seen per
    objective plus 10 % of its magnitude (1.0 where it is 0). None while no evaluation has succeeded."""
    finite = F[np.isfinite(F).all(axis=1)]
    if finite.size == 0:
        return None
    worst = finite.max(axis=0)
    return [float(w + 0.1 * abs(w)) if w != 0 else 1.0 for w in worst]
