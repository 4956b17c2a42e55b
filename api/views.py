"""Public views of a study, assembled from the store (the routers stay thin)."""

from __future__ import annotations

import time
from statistics import stdev

from api.baseline import BASELINE_CANDIDATE
from api.schemas import (
    CandidateBrief,
    CandidatePublic,
    EvaluationCounts,
    EvaluationPublic,
    GenerationProgress,
    GenerationPublic,
    GenerationSummary,
    MemberPublic,
    StudyPublic,
    StudySummary,
)
from api.store import EvaluationRecord, StudyStore, parse_spec, progress_fields
from ga import Candidate, EvaluationPolicy, GenerationRecord, PoolMember
from ga.keys import evaluation_key


def progress(store: StudyStore, study: str, meta: dict[str, str]) -> tuple[int, GenerationProgress]:
    """(current generation, its progress) from the meta the controller writes at every commit; a study stored by
    an older version without them is read from its state."""
    if "progress_generation" not in meta:
        meta = {k: str(v) for k, v in progress_fields(store.state(study)).items()}
    evaluated, total = int(meta["progress_evaluated"]), int(meta["progress_total"])
    return int(meta["progress_generation"]), GenerationProgress(evaluated=evaluated, total=total)


def study_links(study: str) -> dict[str, str]:
    base = f"/studies/{study}"
    return {"self": base, "generations": f"{base}/generations", "cancel": f"{base}/cancel"}


def study_public(store: StudyStore, study: str) -> StudyPublic | None:
    """The study's status, or None if there is no such study (read in one round trip: dashboards poll it)."""
    snapshot = store.status_snapshot(study)
    if snapshot is None:
        return None
    meta, (done, failed, running) = snapshot
    spec = parse_spec(meta["spec"].encode())
    generation, generation_progress = progress(store, study, meta)
    expected = spec.expected_evaluations()
    started = float(meta["started_at"])
    finished_at = float(meta["finished_at"]) if "finished_at" in meta else None
    elapsed = (finished_at or time.time()) - started
    throughput = done / elapsed if elapsed > 0 else 0.0
    status = meta["status"]
    eta = max(expected - done, 0) / throughput if status == "running" and throughput > 0 else None
    return StudyPublic(
        id=study,
        name=spec.name,
        status=status,
        reason=meta.get("reason"),
        created_at=float(meta["created_at"]),
        finished_at=finished_at,
        generation=generation,
        generations=spec.generations,
        generations_done=int(meta.get("generations_done", 0)),
        generation_progress=generation_progress,
        evaluations=EvaluationCounts(done=done, failed=failed, running=running, expected=expected),
        throughput_per_s=throughput,
        eta_s=eta,
        spec=spec,
        links=study_links(study),
    )


def study_summary(store: StudyStore, study: str) -> StudySummary:
    meta = store.meta(study)
    spec = parse_spec(meta["spec"].encode())
    return StudySummary(
        id=study,
        name=spec.name,
        status=meta["status"],
        reason=meta.get("reason"),
        generation=progress(store, study, meta)[0],
        generations=spec.generations,
        links=study_links(study),
    )


def generation_summaries(store: StudyStore, study: str, numbers: list[int]) -> list[GenerationSummary]:
    """The summaries of the finished generations `numbers`."""
    records = store.generations_at(study, numbers)
    fittest_ids = [r.fittest for r in records if r.fittest is not None]
    candidates = store.candidates(study, sorted(set(fittest_ids)))
    summaries = []
    for record in records:
        brief = None
        if record.fittest is not None:
            c = candidates[record.fittest]
            brief = CandidateBrief(id=c.id, params=c.params, objectives=record.member(c.id).objectives)
        summaries.append(
            GenerationSummary(
                generation=record.generation,
                current_objective=record.current_objective,
                fittest=brief,
                front_size=len(record.front),
                hypervolume=record.hypervolume,
                failed=record.failed,
                infeasible=record.infeasible,
                runs=record.runs,
                eliminated=record.eliminated,
                runs_saved=record.runs_saved,
                links={"self": f"/studies/{study}/generations/{record.generation}"},
            )
        )
    return summaries


def _evaluation_behind(
    record: GenerationRecord, cid: int, records: dict[str, EvaluationRecord]
) -> EvaluationRecord | None:
    """The evaluation behind a member's objectives: its success (setups 1–2: from whichever generation ran it;
    setup 3: this generation's), else its last failed attempt."""
    mine = sorted(
        (r for r in records.values() if r.evaluation.candidate == cid),
        key=lambda r: (r.evaluation.generation, r.evaluation.run, r.evaluation.attempt),
    )
    here = [r for r in mine if r.evaluation.generation == record.generation] or mine
    ok = [r for r in here if r.evaluation.ok]
    return ok[0] if ok else (here[-1] if here else None)


def _evaluation_keys(store: StudyStore, study: str, candidate: Candidate, generation: int | None) -> list[str]:
    """Every key a candidate's evaluations can have: setups 1–2 evaluate it in its birth generation only,
    setup 3 in every generation it lives (`generation` narrows that to one; an elitist race's runs of earlier
    generations count in later ones); attempts up to the retries; racing, runs up to max_runs."""
    spec = store.spec(study)
    runs = range(spec.racing.max_runs if spec.racing else 1)
    elitist = spec.racing is not None and spec.racing.elitist
    if spec.moga_config().policy is EvaluationPolicy.ONCE and not elitist:
        generations = [candidate.born]
    elif generation is not None and not elitist:
        generations = [generation]
    else:
        last = generation if generation is not None else store.state(study).generation
        generations = list(range(candidate.born, last + 1))
    return [evaluation_key(g, candidate.id, a, r) for g in generations for r in runs for a in range(spec.retries + 1)]


def generation_public(store: StudyStore, study: str, record: GenerationRecord) -> GenerationPublic:
    ids = [m.candidate for m in record.members]
    candidates = store.candidates(study, ids)
    wanted = [k for c in candidates.values() for k in _evaluation_keys(store, study, c, record.generation)]
    records = store.records_for(study, wanted)
    members = []
    for m in record.members:
        r = _evaluation_behind(record, m.candidate, records)
        info = r.evaluation.info if r else {}
        members.append(
            MemberPublic(
                candidate=m.candidate,
                params=candidates[m.candidate].params,
                objectives=m.objectives,
                score=m.score,
                place=m.place,
                survived=m.survived,
                nondominated=m.nondominated,
                violation=m.violation,
                objectives_std=_spread(m, r, records),
                runs=m.runs,
                eliminated_by=m.eliminated_by,
                seed=r.evaluation.seed if r else None,
                worker=info.get("worker"),
                duration_s=info.get("duration_s"),
                error=r.evaluation.error if r else None,
                ground_truth=(r.outcome.ground_truth or None) if r else None,
            )
        )
    return GenerationPublic(
        generation=record.generation,
        ranking=record.ranking,
        score_name=record.score_name,
        current_objective=record.current_objective,
        members=members,
        fittest=record.fittest,
        best=record.best,
        worst=record.worst,
        front=record.front,
        hypervolume=record.hypervolume,
        hypervolume_reference=store.state(study).hv_reference,
        failed=record.failed,
        infeasible=record.infeasible,
        runs=record.runs,
        eliminated=record.eliminated,
        runs_saved=record.runs_saved,
    )


def _spread(
    member: PoolMember, behind: EvaluationRecord | None, records: dict[str, EvaluationRecord]
) -> dict[str, float] | None:
    """Each objective's standard deviation over the member's runs: a raced member's runs of the generation, or the
    repeats one evaluation made."""
    if member.runs < 2 or behind is None or member.objectives is None:
        return behind.outcome.metrics.get("objectives_std") if behind else None
    g = behind.evaluation.generation
    mine = [r.evaluation for r in records.values() if r.evaluation.candidate == member.candidate]
    runs = [e.objectives for e in mine if e.ok and e.generation == g and e.objectives]
    if len(runs) < 2:
        return behind.outcome.metrics.get("objectives_std")
    return {name: stdev(run[name] for run in runs) for name in member.objectives if all(name in r for r in runs)}


def _records_of(store: StudyStore, study: str, cid: int) -> list[EvaluationRecord]:
    """A candidate's evaluation records; candidate −1 is the defaults' baseline evaluation."""
    if cid == BASELINE_CANDIDATE:
        return store.baseline_records(study)
    candidate = store.candidate(study, cid)
    if candidate is None:
        return []
    return list(store.records_for(study, _evaluation_keys(store, study, candidate, None)).values())


def candidate_public(store: StudyStore, study: str, cid: int) -> CandidatePublic | None:
    if cid == BASELINE_CANDIDATE:
        candidate = Candidate(id=cid, params=store.spec(study).parameter_space().defaults(), parent=None, born=0)
    else:
        candidate = store.candidate(study, cid)
    if candidate is None:
        return None
    records = _records_of(store, study, cid)
    records.sort(key=lambda r: (r.evaluation.generation, r.evaluation.run, r.evaluation.attempt))
    base = f"/studies/{study}/candidates/{cid}"
    evaluations = [
        EvaluationPublic(
            key=key,
            generation=r.evaluation.generation,
            attempt=r.evaluation.attempt,
            run=r.evaluation.run,
            seed=r.evaluation.seed,
            objectives=r.evaluation.objectives,
            error=r.evaluation.error,
            worker=r.evaluation.info.get("worker"),
            duration_s=r.evaluation.info.get("duration_s"),
            metrics=r.outcome.metrics or None,
            ground_truth=r.outcome.ground_truth or None,
            stats=r.outcome.stats or None,
            links={
                "map.pgm": f"{base}/map.pgm?generation={r.evaluation.generation}",
                "map.png": f"{base}/map.png?generation={r.evaluation.generation}",
            }
            if r.evaluation.ok
            else {},
        )
        for r in records
        for key in [r.evaluation.key]
    ]
    return CandidatePublic(
        id=cid,
        params=candidate.params,
        parent=candidate.parent,
        born=candidate.born,
        evaluations=evaluations,
        links={"self": base, "map.pgm": f"{base}/map.pgm", "map.png": f"{base}/map.png"},
    )


def map_key(store: StudyStore, study: str, cid: int, generation: int | None) -> str | None:
    """The evaluation key of the map that placed the candidate in `generation`: its latest successful evaluation
    up to then (setup 3: the one in that generation; setups 1–2: its only one, however many generations it has
    survived since), or its latest of all."""
    ok = [r.evaluation for r in _records_of(store, study, cid) if r.evaluation.ok]
    if generation is not None:
        ok = [e for e in ok if e.generation <= generation]
    if not ok:
        return None
    latest = max(e.generation for e in ok)
    return min((e for e in ok if e.generation == latest), key=lambda e: (e.run, e.attempt)).key
