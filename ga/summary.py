"""Generation summaries: the fittest, best and worst candidates, the Pareto front and its hypervolume."""

from __future__ import annotations

import moocore
import numpy as np

from ga.dominance import nondominated
from ga.racing import RaceStatus
from ga.ranking import Ranking, SwitchingFitness
from ga.state import GenerationRecord, PoolMember, StudyState


def hypervolume(F: np.ndarray, reference: list[float]) -> float:
    """Hypervolume (moocore) dominated by the rows of F that strictly beat `reference` in every objective."""
    ref = np.asarray(reference, dtype=float)
    F = np.asarray(F, dtype=float)
    inside = F[(ref > F).all(axis=1)] if F.size else F
    if inside.shape[0] == 0:
        return 0.0
    return float(moocore.hypervolume(inside, ref=ref))


def summarise(
    state: StudyState,
    F: np.ndarray,
    ranking: Ranking,
    survivors: list[int],
    hv_reference: list[float] | None,
    violation: np.ndarray | None = None,
    race: RaceStatus | None = None,
) -> GenerationRecord:
    """The record of the generation `state` is in, ranked as `ranking` (rows of F follow `state.pool`).

    fittest = best = the first in rank order, as the thesis plots it (DC: highest count; DR: the first rank-0
    member; SF: best on the current objective): a feasible member whenever there is one. worst = the last
    member with a successful evaluation. The front is the feasible members' (all valid ones' if none is).
    """
    config = state.config
    violation = np.zeros(len(state.pool)) if violation is None else violation
    valid = np.isfinite(F).all(axis=1)
    infeasible = valid & (violation > 0)
    contenders = valid & ~infeasible if (valid & ~infeasible).any() else valid
    front_mask = np.zeros(len(state.pool), dtype=bool)
    if contenders.any():
        front_mask[np.flatnonzero(contenders)] = nondominated(F[contenders])
    survived = set(survivors)
    members = [
        PoolMember(
            candidate=state.pool[i],
            objectives=state.objectives_of(state.pool[i], state.generation),
            score=None if np.isnan(ranking.score[i]) else float(ranking.score[i]),
            place=place,
            survived=state.pool[i] in survived,
            nondominated=bool(front_mask[i]),
            violation=float(violation[i]),
            runs=race.runs[state.pool[i]] if race else 1,
            eliminated_by=race.eliminated.get(state.pool[i]) if race else None,
        )
        for place, i in enumerate(ranking.order)
    ]
    ranked_valid = [state.pool[i] for i in ranking.order if valid[i]]
    current = None
    if config.ranking == SwitchingFitness.name:
        current = config.objectives[
            SwitchingFitness(config.switch_every).objective_index(state.generation, len(config.objectives))
        ]
    return GenerationRecord(
        generation=state.generation,
        ranking=config.ranking,
        score_name=ranking.score_name,
        current_objective=current,
        members=members,
        fittest=ranked_valid[0] if ranked_valid else None,
        best=ranked_valid[0] if ranked_valid else None,
        worst=ranked_valid[-1] if ranked_valid else None,
        front=[state.pool[i] for i in ranking.order if front_mask[i]],
        hypervolume=hypervolume(F[front_mask], hv_reference) if hv_reference and front_mask.any() else None,
        failed=int((~valid).sum()),
        infeasible=int(infeasible.sum()),
        **(_racing_figures(state, race) if race else {}),
    )


def _racing_figures(state: StudyState, race: RaceStatus) -> dict[str, int]:
    """Runs spent by the generation (every attempt), members eliminated, and run slots saved against every member
    the generation evaluates making `max_runs` runs (`repeats: max_runs` with the same policy: the whole pool;
    elitist, the members new to it)."""
    assert state.config.racing is not None
    g = state.generation
    now = [[e for e in state.evaluations.get(cid, []) if e.generation == g] for cid in state.pool]
    slots = sum(len({e.run for e in evaluations}) for evaluations in now)
    evaluated = [cid for cid in state.pool if not any(e.generation < g for e in state.evaluations.get(cid, []))]
    members = len(evaluated) if state.config.racing.elitist else len(state.pool)
    return {
        "runs": sum(len(evaluations) for evaluations in now),
        "eliminated": len(race.eliminated),
        "runs_saved": members * state.config.racing.max_runs - slots,
    }
