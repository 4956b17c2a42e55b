"""Study persistence in Redis, under keys the controller owns (worker/keys.py).

The engine's state is kept compact (the current pool only); every candidate, evaluation, map and finished
generation is archived in its own key, written once, in the same MULTI/EXEC as the state change that made
it. A controller commits against the state it read (WATCH), so two processes can never both advance a study.
"""

from __future__ import annotations

import time
import uuid
from dataclasses import dataclass, field
from functools import lru_cache

import redis
from pydantic import BaseModel, ConfigDict, model_validator

from api.schemas import StudyCreate, StudyStatus
from ga import (
    Candidate,
    Evaluation,
    EvaluationRequest,
    GenerationRecord,
    StudyState,
    compact,
    outstanding,
    race_progress,
    start,
)
from worker import keys
from worker.protocol import EvaluationOutcome


class EvaluationRecord(BaseModel):
    """An evaluation as the study archives it: the engine's record plus the run's figures."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    evaluation: Evaluation
    outcome: EvaluationOutcome
    recorded_at: float


class InFlight(BaseModel):
    """An evaluation enqueued and not yet recorded: its request and the rq job (a batch) that carries it."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    request: EvaluationRequest
    job: str | None = None
    """The rq job's id; None: the member's own id (a job of one)."""
    last: bool = True
    """Whether it is its batch's last member: once its outcome is in, the whole batch's is."""

    @model_validator(mode="before")
    @classmethod
    def _bare_request(cls, data: object) -> object:
        """A bare request (stored by an earlier version, or by a validation) is a job of one."""
        if isinstance(data, dict) and "request" not in data:
            return {"request": data}
        return data

    def job_of(self, member: str) -> str:
        return self.job or member


@dataclass
class Commit:
    """What one controller step writes, all or nothing."""

    state: StudyState
    records: dict[str, EvaluationRecord] = field(default_factory=dict)
    baseline: dict[str, EvaluationRecord] = field(default_factory=dict)
    maps: dict[str, str] = field(default_factory=dict)
    generations: list[GenerationRecord] = field(default_factory=list)
    candidates: list[Candidate] = field(default_factory=list)
    inflight_added: dict[str, str] = field(default_factory=dict)
    inflight_removed: list[str] = field(default_factory=list)
    status: StudyStatus | None = None
    reason: str | None = None
    """Why the study stopped early (with status `failed`)."""


def _glob_escape(text: str) -> str:
    return "".join(f"\\{c}" if c in "*?[]\\" else c for c in text)


def progress_fields(state: StudyState) -> dict[str, int]:
    """What `GET /studies/{id}` reports of the GA's state, written beside the state at every commit so that a
    read never parses the state (tens of KB of JSON) itself: the current generation, and how many of its pool's
    members that need an evaluation have one (racing: how many runs it has made, of the most it can come to)."""
    if state.finished:
        return {"progress_generation": state.generation, "progress_evaluated": 0, "progress_total": 0}
    g = state.generation
    if state.config.racing is not None:
        done, at_most = race_progress(state)
        return {"progress_generation": g, "progress_evaluated": done, "progress_total": at_most}
    needing = [c for c in state.pool if not any(e.ok and e.generation < g for e in state.evaluations_for(c, g))]
    return {
        "progress_generation": g,
        "progress_evaluated": len(needing) - outstanding(state),
        "progress_total": len(needing),
    }


@lru_cache(maxsize=256)
def parse_spec(raw: bytes) -> StudyCreate:
    """A study's spec never changes: each process parses each one once (an inline world makes it large)."""
    return StudyCreate.model_validate_json(raw)


class StudyStore:
    def __init__(self, connection: redis.Redis) -> None:
        self.redis = connection

    # --- creating and reading ----------------------------------------------------------------------------

    def create(self, spec: StudyCreate) -> str:
        study = uuid.uuid4().hex[:12]
        state = start(spec.moga_config())
        now = time.time()
        with self.redis.pipeline() as pipe:  # MULTI/EXEC: the study appears whole or not at all
            pipe.hset(
                keys.study_meta(study),
                mapping={
                    "spec": spec.model_dump_json(),
                    "status": "running",
                    "created_at": now,
                    "started_at": now,
                    **progress_fields(state),
                },
            )
            pipe.set(keys.study_state(study), compact(state).model_dump_json())
            pipe.hset(
                keys.study_candidates(study),
                mapping={str(c.id): c.model_dump_json() for c in state.candidates.values()},
            )
            pipe.zadd(keys.STUDIES, {study: now})
            keys.wake(pipe)  # generation 0 is enqueued now, not at the controller's next interval
            pipe.execute()
        return study

    def ids(self) -> list[str]:
        return [s.decode() for s in self.redis.zrange(keys.STUDIES, 0, -1)]

    def running(self) -> list[str]:
        """Ids of the studies still running, oldest first."""
        ids = self.ids()
        with self.redis.pipeline(transaction=False) as pipe:
            for study in ids:
                pipe.hget(keys.study_meta(study), "status")
            statuses = pipe.execute()
        return [s for s, status in zip(ids, statuses, strict=True) if status == b"running"]

    def exists(self, study: str) -> bool:
        return bool(self.redis.exists(keys.study_meta(study)))

    def meta(self, study: str) -> dict[str, str]:
        return {k.decode(): v.decode() for k, v in self.redis.hgetall(keys.study_meta(study)).items()}

    def spec(self, study: str) -> StudyCreate:
        return parse_spec(self.redis.hget(keys.study_meta(study), "spec"))

    def state(self, study: str) -> StudyState:
        return StudyState.model_validate_json(self.redis.get(keys.study_state(study)))

    def generation(self, study: str, generation: int) -> GenerationRecord | None:
        raw = self.redis.get(keys.study_generation(study, generation))
        return GenerationRecord.model_validate_json(raw) if raw else None

    def generations(self, study: str, count: int) -> list[GenerationRecord]:
        return self.generations_at(study, list(range(count)))

    def generations_at(self, study: str, numbers: list[int]) -> list[GenerationRecord]:
        if not numbers:
            return []
        raws = self.redis.mget([keys.study_generation(study, g) for g in numbers])
        return [GenerationRecord.model_validate_json(r) for r in raws if r]

    def generations_done(self, study: str) -> int | None:
        """Finished generations, or None if there is no such study (one round trip)."""
        status, done = self.redis.hmget(keys.study_meta(study), ["status", "generations_done"])
        return None if status is None else int(done or 0)

    def candidate(self, study: str, candidate: int) -> Candidate | None:
        raw = self.redis.hget(keys.study_candidates(study), str(candidate))
        return Candidate.model_validate_json(raw) if raw else None

    def candidates(self, study: str, ids: list[int]) -> dict[int, Candidate]:
        if not ids:
            return {}
        raws = self.redis.hmget(keys.study_candidates(study), [str(i) for i in ids])
        return {i: Candidate.model_validate_json(r) for i, r in zip(ids, raws, strict=True) if r}

    def records(self, study: str) -> dict[str, EvaluationRecord]:
        return {
            k.decode(): EvaluationRecord.model_validate_json(v)
            for k, v in self.redis.hgetall(keys.study_evaluations(study)).items()
        }

    def records_for(self, study: str, evaluation_keys: list[str]) -> dict[str, EvaluationRecord]:
        """The records among `evaluation_keys` that exist (one HMGET, however large the study)."""
        if not evaluation_keys:
            return {}
        raws = self.redis.hmget(keys.study_evaluations(study), evaluation_keys)
        return {k: EvaluationRecord.model_validate_json(r) for k, r in zip(evaluation_keys, raws, strict=True) if r}

    def baseline_records(self, study: str) -> list[EvaluationRecord]:
        """The attempts at evaluating the parameter space's defaults (the baseline, outside the GA)."""
        records = [EvaluationRecord.model_validate_json(v) for v in self.redis.hvals(keys.study_baseline(study))]
        return sorted(records, key=lambda r: r.evaluation.attempt)

    def delete(self, study: str) -> int:
        """Remove every key of the study (its state, records, maps, generations, validations, verifications and
        their leases); returns how many. Its jobs and their outcome keys: api.purge, first."""
        own = f"{keys.PREFIX}:study:{_glob_escape(study)}:*"
        leases = f"{keys.PREFIX}:study:*:{_glob_escape(study)}:*:lease"  # its validations' and verifications'
        doomed = [k for pattern in (own, leases) for k in self.redis.scan_iter(match=pattern, count=1000)]
        with self.redis.pipeline() as pipe:
            for first in range(0, len(doomed), 500):
                pipe.unlink(*doomed[first : first + 500])
            pipe.zrem(keys.STUDIES, study)
            for running in (keys.VALIDATIONS_RUNNING, keys.VERIFICATIONS_RUNNING):
                for member in self.redis.smembers(running):
                    if member.decode().startswith(f"{study}/"):
                        pipe.srem(running, member)
            pipe.execute()
        return len(doomed)

    def failures(self, study: str, limit: int) -> list[tuple[str, EvaluationRecord]]:
        """The study's failed attempts, newest first, at most `limit`."""
        raw = self.redis.hgetall(keys.study_failures(study))
        records = [(k.decode(), EvaluationRecord.model_validate_json(v)) for k, v in raw.items()]
        return sorted(records, key=lambda kr: kr[1].recorded_at, reverse=True)[:limit]

    def baseline_count(self, study: str) -> int:
        return int(self.redis.hlen(keys.study_baseline(study)))

    def baseline(self, study: str) -> EvaluationRecord | None:
        """The defaults' successful evaluation, if any."""
        ok = [r for r in self.baseline_records(study) if r.evaluation.ok]
        return ok[0] if ok else None

    def map_zlib(self, study: str, evaluation_key: str) -> str | None:
        raw = self.redis.hget(keys.study_maps(study), evaluation_key)
        return raw.decode() if raw else None

    def inflight(self, study: str) -> dict[str, str]:
        return {k.decode(): v.decode() for k, v in self.redis.hgetall(keys.study_inflight(study)).items()}

    def status_snapshot(self, study: str) -> tuple[dict[str, str], tuple[int, int, int]] | None:
        """The meta and (successful, failed, in flight) counts in one round trip; None if there is no such study."""
        with self.redis.pipeline(transaction=False) as pipe:
            pipe.hgetall(keys.study_meta(study))
            pipe.hlen(keys.study_evaluations(study))
            pipe.hlen(keys.study_inflight(study))
            raw, total, inflight = pipe.execute()
        if not raw:
            return None
        meta = {k.decode(): v.decode() for k, v in raw.items()}
        failed = int(meta.get("failed") or 0)
        return meta, (total - failed, failed, inflight)

    def request_cancel(self, study: str) -> None:
        with self.redis.pipeline() as pipe:
            pipe.hset(keys.study_meta(study), "cancel_requested", "1")
            keys.wake(pipe)
            pipe.execute()

    # --- the controller's atomic step ----------------------------------------------------------------------

    def commit(self, study: str, pipe: redis.client.Pipeline, change: Commit) -> str:
        """Queue `change` on a pipeline that WATCHes the study's state; the caller EXECs it. Returns the new
        state's version (written to the meta beside it), by which a controller knows its copy is current."""
        version = uuid.uuid4().hex
        pipe.multi()
        pipe.set(keys.study_state(study), compact(change.state).model_dump_json())
        pipe.hset(keys.study_meta(study), mapping={**progress_fields(change.state), "state_version": version})
        if change.records:
            pipe.hset(
                keys.study_evaluations(study), mapping={k: r.model_dump_json() for k, r in change.records.items()}
            )
            failed = sum(not r.evaluation.ok for r in change.records.values())
            if failed:
                pipe.hincrby(keys.study_meta(study), "failed", failed)
        if change.baseline:
            pipe.hset(keys.study_baseline(study), mapping={k: r.model_dump_json() for k, r in change.baseline.items()})
        failures = {k: r for k, r in [*change.records.items(), *change.baseline.items()] if not r.evaluation.ok}
        if failures:
            pipe.hset(keys.study_failures(study), mapping={k: r.model_dump_json() for k, r in failures.items()})
        if change.maps:
            pipe.hset(keys.study_maps(study), mapping=change.maps)
        for record in change.generations:
            pipe.set(keys.study_generation(study, record.generation), record.model_dump_json())
        if change.generations:
            pipe.hset(keys.study_meta(study), "generations_done", change.generations[-1].generation + 1)
        if change.candidates:
            pipe.hset(keys.study_candidates(study), mapping={str(c.id): c.model_dump_json() for c in change.candidates})
        if change.inflight_removed:
            pipe.hdel(keys.study_inflight(study), *change.inflight_removed)
        if change.inflight_added:
            pipe.hset(keys.study_inflight(study), mapping=change.inflight_added)
        if change.status is not None:
            ended = {"status": change.status, "finished_at": time.time()}
            pipe.hset(keys.study_meta(study), mapping={**ended, **({"reason": change.reason} if change.reason else {})})
        return version
