"""Held-out verification: is a study's recommendation better than the defaults on runs the search never saw?

A verification runs one candidate (by default the recommended one: the last finished generation's best) and the
defaults on `seeds` fresh seeds, in noisy closed-loop runs (setup 3: a fresh seed is fresh odometry and sensor
noise), on the study's world and any others named; each seed runs both, so every seed gives one paired
difference (api.comparison). The seeds are the study's held-out stream with every seed any run of the study
recorded skipped (ga.seeds.held_out_seeds): no verification run replays noise the search has seen. Hence a
study is verified once it has stopped (finished or cancelled): a running one would still draw seeds that could
not be excluded.

Runs go through the workers like evaluations: each is one job, a failed one is recorded with its reason and
tried again up to the study's retries, and the verification finishes when every run has succeeded or used its
attempts.
"""

from __future__ import annotations

import json
import time
from typing import Literal

import redis
from pydantic import BaseModel, ConfigDict, Field, computed_field

from api.baseline import BASELINE_CANDIDATE
from api.comparison import ALPHA, PairedComparison, compare_paired
from api.dispatch import Dispatcher
from api.schemas import StudyCreate
from api.store import EvaluationRecord, InFlight, StudyStore
from api.validation import ValidationStore
from ga import EvaluationRequest
from ga.numbers import JsonInt, json_int
from ga.seeds import held_out_seeds, repeat_seed
from slam_runner import DETERMINISTIC_PHYSICAL_SEED, TRUTH_MEASURES
from worker import keys
from worker.protocol import RunnerChoice, WorldName

Role = Literal["candidate", "default"]
HEADLINE = ("ate", "occupied_error")
"""What every verdict line shows, after the study's own truth objectives: the robot's path and the walls' truth."""
LABELS = {
    "ate": ("ATE", 100.0, " cm"),
    "ate_aligned": ("aligned ATE", 100.0, " cm"),
    "occupied_error": ("occupied error (1 − precision)", 1.0, ""),
    "source_error": ("your map: 1 − aligned precision", 1.0, ""),
    "source_missed": ("your map: 1 − aligned recall", 1.0, ""),
}
"""measure → (label, scale, unit) in verdict lines."""
RUNNER_PATTERN = r"^[A-Za-z0-9_\-]{1,64}$"


class VerificationCreate(BaseModel):
    """Verify a candidate against the defaults on held-out seeds."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    candidate: json_int(ge=0) | None = Field(default=None, examples=[None])  # type: ignore[valid-type]
    """The candidate to verify; default: the recommended one (the last finished generation's best)."""
    seeds: JsonInt = Field(default=20, ge=2, le=200, examples=[20])
    """Held-out seeds: each runs the candidate and the defaults once (2 × seeds runs per world)."""
    worlds: list[WorldName] = Field(default=[], max_length=8, examples=[["qbot2_room"]])
    """Worlds besides the study's own to verify on (by name: built in, or in the workers' worlds directory)."""
    runner: str | None = Field(default=None, pattern=RUNNER_PATTERN, examples=["rtabmap_sim"])
    """The runner the verification's runs use; default: the study's (e.g. rtabmap_sim to verify a search made on
    the mimic with real RTAB-Map)."""


class VerificationMeta(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    spec: VerificationCreate
    candidate: int
    params: dict[str, float | int]
    defaults: dict[str, float | int]
    seeds: list[int]
    runners: list[RunnerChoice]
    """One per world: the study's world first."""
    max_attempts: int
    status: Literal["running", "finished"]
    created_at: float
    leading: list[str] = list(HEADLINE)
    """The measures the verdict line shows: the study's truth objectives, then ATE and occupied error."""


class VerificationRun(BaseModel):
    world: str
    seed: int
    role: Role
    attempt: int
    values: dict[str, float] | None
    """Objectives and truth measures of a successful run."""
    error: str | None


class WorldVerdict(BaseModel):
    world: str
    pairs: int
    """Seeds on which both the candidate and the defaults succeeded."""
    failed_runs: int
    """Runs that failed after every attempt."""
    comparisons: list[PairedComparison]
    leading: list[str] = list(HEADLINE)

    @computed_field  # type: ignore[prop-decorator]
    @property
    def headline(self) -> str:
        """One line: the verdict on the leading measures with their numbers (or why there is none)."""
        if self.pairs == 0:
            return f"{self.world}: no verdict — no seed on which both the candidate and the defaults succeeded"
        by_name = {c.measure: c for c in self.comparisons}
        parts = [by_name[n].sentence(*LABELS.get(n, (n, 1.0, ""))) for n in self.leading if n in by_name]
        if not parts:
            parts = [c.sentence() for c in self.comparisons]
        return f"{self.world}, {self.pairs} held-out seeds: " + "; ".join(parts)


class VerificationPublic(BaseModel):
    id: str
    study: str
    status: Literal["running", "finished"]
    candidate: int
    params: dict[str, float | int]
    defaults: dict[str, float | int]
    seeds: list[int]
    runner: str
    runs_done: int
    runs_total: int
    verdicts: list[WorldVerdict]
    runs: list[VerificationRun]

    def verdict_line(self) -> str:
        if self.status == "running":
            return f"verification {self.id}: running, {self.runs_done}/{self.runs_total} runs"
        return "verdict: " + " | ".join(v.headline for v in self.verdicts)

    def markdown(self) -> str:
        lines = [
            f"## Verification {self.id}: candidate #{self.candidate} against the defaults",
            "",
            f"{len(self.seeds)} held-out seeds (no run of the study used them), each running both parameter sets "
            f"(noisy closed loop, runner {self.runner}); difference = candidate − defaults, every measure minimised, "
            f"95 % t-interval, Wilcoxon signed-rank two-sided, verdict at α = {ALPHA:g}. "
            f"{self.runs_done}/{self.runs_total} runs done.",
        ]
        for verdict in self.verdicts:
            lines += ["", f"### {verdict.world}: {verdict.pairs} pairs, {verdict.failed_runs} failed runs", ""]
            lines += [
                "| measure | candidate | defaults | difference (95 % CI) | p | verdict |",
                "|---|---|---|---|---|---|",
            ]
            for c in verdict.comparisons:
                ci = f" [{c.ci_low:+.3g}, {c.ci_high:+.3g}]" if c.ci_low is not None else ""
                p = f"{c.p_value:.2g}" if c.p_value is not None else "–"
                lines.append(
                    f"| {c.measure} | {c.candidate_mean:.4g} | {c.default_mean:.4g} | {c.difference_mean:+.3g}{ci} | "
                    f"{p} | {c.verdict} |"
                )
        return "\n".join(lines) + "\n"


def run_job_id(study: str, vid: str, world: int, seed: int, role: Role, attempt: int) -> str:
    return f"{study}-f{vid}-w{world}-s{seed}-{role[0]}-a{attempt}"


class VerificationStore:
    def __init__(self, connection: redis.Redis) -> None:
        self.redis = connection
        self.studies = StudyStore(connection)

    def create(self, study: str, spec: VerificationCreate, candidate: int, params: dict) -> str:
        """A new verification, numbered 1, 2, … per study (its number picks its held-out stream)."""
        study_spec = self.studies.spec(study)
        vid = str(self.redis.hlen(keys.study_verifications(study)) + 1)
        while not self.redis.hsetnx(keys.study_verifications(study), vid, "{}"):  # taken by a concurrent create
            vid = str(int(vid) + 1)
        runner = study_spec.runner.model_copy(update={"name": spec.runner or study_spec.runner.name})
        others = [w for w in spec.worlds if w != study_spec.runner.simulator.world]
        meta = VerificationMeta(
            spec=spec,
            candidate=candidate,
            params=params,
            defaults=study_spec.parameter_space().defaults(),
            seeds=held_out_seeds(study_spec.seed, int(vid), spec.seeds, self.used_seeds(study)),
            runners=[runner, *(_on_world(runner, w) for w in others)],
            max_attempts=study_spec.retries + 1,
            status="running",
            created_at=time.time(),
            leading=list(dict.fromkeys([*(o for o in study_spec.objectives if o in TRUTH_MEASURES), *HEADLINE])),
        )
        with self.redis.pipeline() as pipe:
            pipe.hset(keys.study_verifications(study), vid, meta.model_dump_json())
            pipe.sadd(keys.VERIFICATIONS_RUNNING, f"{study}/{vid}")
            keys.wake(pipe)
            pipe.execute()
        return vid

    def used_seeds(self, study: str) -> set[int]:
        """Every seed a run of the study drew its noise from: its evaluations' (with their repeats' seeds), its
        baseline's, its failed attempts', its validations', and the fixed noise of setup 2 and setup 1's
        recording. Read from what the study recorded, so whatever produced a seed, it is excluded."""
        spec = self.studies.spec(study)
        recorded: set[int] = set()
        for key in (keys.study_evaluations(study), keys.study_failures(study), keys.study_baseline(study)):
            recorded |= {json.loads(raw)["evaluation"]["seed"] for raw in self.redis.hvals(key)}
        validations = ValidationStore(self.redis)
        for vid in validations.ids(study):
            recorded |= {r.seed for _, r in validations.requests(study, vid).values()}
        used = {repeat_seed(seed, k) for seed in recorded for k in range(spec.repeats)}
        return used | {DETERMINISTIC_PHYSICAL_SEED, spec.runner.simulator.recording_seed}

    def meta(self, study: str, vid: str) -> VerificationMeta | None:
        raw = self.redis.hget(keys.study_verifications(study), vid)
        return VerificationMeta.model_validate_json(raw) if raw and raw != b"{}" else None

    def ids(self, study: str) -> list[str]:
        return sorted((k.decode() for k in self.redis.hkeys(keys.study_verifications(study))), key=int)

    def runs(self, study: str, vid: str) -> dict[str, EvaluationRecord]:
        raw = self.redis.hgetall(keys.study_verification_runs(study, vid))
        return {k.decode(): EvaluationRecord.model_validate_json(v) for k, v in raw.items()}

    def latest(self, study: str, candidate: int | None = None) -> VerificationPublic | None:
        """The newest finished verification (of `candidate`, if given)."""
        vid = self.latest_id(study, candidate)
        return self.public(study, vid) if vid is not None else None

    def latest_id(self, study: str, candidate: int | None = None) -> str | None:
        """The newest finished verification's id, read from the metas alone (a figure's cache key needs no runs)."""
        for vid in reversed(self.ids(study)):
            meta = self.meta(study, vid)
            if meta and meta.status == "finished" and candidate in (None, meta.candidate):
                return vid
        return None

    def public(self, study: str, vid: str) -> VerificationPublic | None:
        meta = self.meta(study, vid)
        if meta is None:
            return None
        records = self.runs(study, vid)
        runs, verdicts = [], []
        for w, runner in enumerate(meta.runners):
            world = runner.simulator.world_name
            mine = {role: [_outcome(study, vid, w, i, role, meta, records) for i in range(len(meta.seeds))]
                    for role in ("candidate", "default")}  # fmt: skip
            for role, outcomes in mine.items():
                for seed, (record, attempts) in zip(meta.seeds, outcomes, strict=True):
                    if record is not None:
                        runs.append(_run(world, seed, role, record, attempts))
            verdicts.append(_verdict(world, mine, meta.max_attempts, meta.leading))
        total = 2 * len(meta.seeds) * len(meta.runners)
        return VerificationPublic(
            id=vid,
            study=study,
            status=meta.status,
            candidate=meta.candidate,
            params=meta.params,
            defaults=meta.defaults,
            seeds=meta.seeds,
            runner=meta.runners[0].name,
            runs_done=_done(records, meta),
            runs_total=total,
            verdicts=verdicts,
            runs=runs,
        )

    def requests(self, study: str, vid: str, meta: VerificationMeta) -> dict[str, tuple[int, EvaluationRequest]]:
        """job id → (world index, request) of every run still wanted: the next attempt of each run with neither a
        success nor every attempt used. A run's request carries its index (world × seeds + seed) as `generation`,
        so each run has its own evaluation key."""
        records = self.runs(study, vid)
        wanted = {}
        for w in range(len(meta.runners)):
            for i, seed in enumerate(meta.seeds):
                for role in ("candidate", "default"):
                    record, attempts = _outcome(study, vid, w, i, role, meta, records)
                    if (record is not None and record.evaluation.ok) or attempts >= meta.max_attempts:
                        continue
                    candidate = meta.candidate if role == "candidate" else BASELINE_CANDIDATE
                    params = meta.params if role == "candidate" else meta.defaults
                    request = EvaluationRequest(
                        candidate=candidate, generation=w * len(meta.seeds) + i, attempt=attempts, seed=seed,
                        params=params,
                    )  # fmt: skip
                    wanted[run_job_id(study, vid, w, i, role, attempts)] = (w, request)
        return wanted


def _on_world(runner: RunnerChoice, world: str) -> RunnerChoice:
    return runner.model_copy(update={"simulator": runner.simulator.model_copy(update={"world": world})})


def _outcome(study, vid, w, i, role, meta, records) -> tuple[EvaluationRecord | None, int]:
    """(the run's deciding record — its success, else its last failure —, attempts made)."""
    tries = [records.get(run_job_id(study, vid, w, i, role, a)) for a in range(meta.max_attempts)]
    tries = [t for t in tries if t is not None]
    ok = [t for t in tries if t.evaluation.ok]
    return (ok[0] if ok else (tries[-1] if tries else None)), len(tries)


def _done(records: dict[str, EvaluationRecord], meta: VerificationMeta) -> int:
    """Runs settled: succeeded, or failed on their last attempt."""
    return sum(1 for r in records.values() if r.evaluation.ok or r.evaluation.attempt + 1 >= meta.max_attempts)


def _values(record: EvaluationRecord) -> dict[str, float]:
    return {**(record.outcome.objectives or {}), **record.outcome.measures}


def _run(world: str, seed: int, role: Role, record: EvaluationRecord, attempts: int) -> VerificationRun:
    ok = record.evaluation.ok
    return VerificationRun(
        world=world,
        seed=seed,
        role=role,
        attempt=attempts - 1,
        values=_values(record) if ok else None,
        error=None if ok else record.evaluation.error,
    )


def _verdict(world: str, outcomes: dict[str, list], max_attempts: int, leading: list[str]) -> WorldVerdict:
    pairs = [
        (_values(a), _values(b))
        for (a, _), (b, _) in zip(outcomes["candidate"], outcomes["default"], strict=True)
        if a is not None and b is not None and a.evaluation.ok and b.evaluation.ok
    ]
    failed = sum(
        1 for runs in outcomes.values() for r, n in runs if r is not None and not r.evaluation.ok and n >= max_attempts
    )
    names = [n for n in pairs[0][0] if all(n in a and n in b for a, b in pairs)] if pairs else []
    order = [n for n in leading if n in names] + sorted(n for n in names if n not in leading)
    comparisons = [compare_paired(n, [a[n] for a, _ in pairs], [b[n] for _, b in pairs]) for n in order]
    return WorldVerdict(world=world, pairs=len(pairs), failed_runs=failed, comparisons=comparisons, leading=leading)


def drive(controller: Dispatcher, connection: redis.Redis) -> None:
    """One pass over the running verifications: collect their runs, enqueue what is still wanted, finish when
    every run is settled."""
    store = VerificationStore(connection)
    for member in connection.smembers(keys.VERIFICATIONS_RUNNING):
        study, vid = member.decode().split("/")
        if not controller.hold_lease(f"verification:{study}:{vid}"):
            continue
        meta = store.meta(study, vid)
        if meta is None or not store.studies.exists(study):
            connection.srem(keys.VERIFICATIONS_RUNNING, member)
            continue
        _step(controller, connection, store, study, vid, meta, member)


def _step(
    controller: Dispatcher,
    connection: redis.Redis,
    store: VerificationStore,
    study,
    vid,
    meta: VerificationMeta,
    member,
) -> None:
    spec: StudyCreate = store.studies.spec(study)
    inflight_key = keys.study_verification_inflight(study, vid)
    inflight = {k.decode(): InFlight.model_validate_json(v) for k, v in connection.hgetall(inflight_key).items()}
    collected = controller.collect(f"verification:{study}:{vid}", meta.runners[0].name, inflight)
    by_request = {e.request.key: j for j, e in inflight.items()}
    recorded = {by_request[k]: r for k, r in collected.records.items() if k in by_request}
    if recorded:
        with connection.pipeline() as pipe:
            pipe.hset(
                keys.study_verification_runs(study, vid), mapping={j: r.model_dump_json() for j, r in recorded.items()}
            )
            pipe.hdel(inflight_key, *recorded)
            pipe.execute()
    wanted = store.requests(study, vid, meta)
    fresh = {j: wr for j, wr in wanted.items() if j not in inflight}
    if not wanted:
        with connection.pipeline() as pipe:
            pipe.hset(
                keys.study_verifications(study), vid, meta.model_copy(update={"status": "finished"}).model_dump_json()
            )
            pipe.srem(keys.VERIFICATIONS_RUNNING, member)
            pipe.delete(inflight_key)
            pipe.execute()
    elif fresh:
        connection.hset(inflight_key, mapping={j: InFlight(request=r).model_dump_json() for j, (_, r) in fresh.items()})
    reconcile = {j: inflight[j] for j in collected.missing}
    for w, runner in enumerate(meta.runners):
        run_spec = spec.model_copy(
            update={"runner": runner, "setup": 3, "repeats": 1, "name": f"{spec.name} verification"}
        )
        entries = {j: InFlight(request=r) for j, (world, r) in fresh.items() if world == w}
        entries |= {j: e for j, e in reconcile.items() if e.request.generation // len(meta.seeds) == w}
        controller.enqueue(study, run_spec, entries, maybe_enqueued=set(reconcile))
    controller.discard(list(recorded), collected)
