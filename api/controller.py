"""The study controller: for each running study, ask the engine, enqueue rq jobs, collect, tell, advance.

It runs in a thread of every API process. Per study and tick it holds a lease (so one process does the work)
and commits against the state it read (WATCH, so a second process can never advance a generation twice).
Enqueueing happens after the commit that records the job as in flight; on any later tick a job recorded in
flight but missing from rq is enqueued again under its deterministic id, which reconciles a crash between
the two. A job whose beat lapses (worker SIGKILLed, machine gone) is recorded as a failed attempt at once,
and the engine asks for the next attempt, which any live worker takes.
"""

from __future__ import annotations

import logging
import math
import threading
import time
import uuid
from dataclasses import dataclass

import redis
from rq import Queue, Worker
from rq.job import Job, JobStatus
from rq.serializers import JSONSerializer

from api.schemas import StudyCreate
from api.settings import Settings
from api.store import Commit, EvaluationRecord, StudyStore
from ga import Evaluation, EvaluationRequest, StudyState, ask, tell
from worker import keys
from worker.jobs import BEAT_TTL_S
from worker.protocol import EVALUATE, EvaluationJob, EvaluationOutcome, job_id

log = logging.getLogger("mogaslam.controller")

LOST_GRACE_S = 2.0
ERROR_TAIL_CHARS = 500


@dataclass
class Collected:
    records: dict[str, EvaluationRecord]
    maps: dict[str, str]
    done_jobs: list[str]
    missing: list[str]
    running: int


def _reason(text: str | None, fallback: str) -> str:
    lines = [line for line in (text or "").strip().splitlines() if line.strip()]
    return (lines[-1] if lines else fallback)[-ERROR_TAIL_CHARS:]


class Controller:
    def __init__(self, connection: redis.Redis, settings: Settings) -> None:
        self.redis = connection
        self.store = StudyStore(connection)
        self.settings = settings
        self.token = uuid.uuid4().hex
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._round = 0

    # --- lifecycle -----------------------------------------------------------------------------------------

    def start(self) -> None:
        self._thread = threading.Thread(target=self._loop, name="mogaslam-controller", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=10)

    def _loop(self) -> None:
        while not self._stop.is_set():
            try:
                self.tick()
            except redis.ConnectionError as exc:
                log.warning("redis unavailable: %s", exc)
                self._stop.wait(1.0)
            except Exception:  # a bug must not stop every study: log it and carry on
                log.exception("controller tick failed")
            self._stop.wait(self.settings.controller_interval_s)

    # --- one pass over the studies ---------------------------------------------------------------------------

    def tick(self) -> None:
        running = [s for s in self.store.ids() if self.store.meta(s).get("status") == "running"]
        if not running:
            return
        self._round += 1
        offset = self._round % len(running)  # rotate who enqueues first: fair shares of the queue
        for study in running[offset:] + running[:offset]:
            if self._hold_lease(study):
                self.step(study, active=len(running))

    def _hold_lease(self, study: str) -> bool:
        key, ttl_ms = keys.study_lease(study), int(self.settings.lease_ttl_s * 1000)
        if self.redis.set(key, self.token, nx=True, px=ttl_ms):
            return True
        if self.redis.get(key) == self.token.encode():
            self.redis.pexpire(key, ttl_ms)
            return True
        return False

    def release_leases(self) -> None:
        for study in self.store.ids():
            key = keys.study_lease(study)
            if self.redis.get(key) == self.token.encode():
                self.redis.delete(key)

    # --- one study -------------------------------------------------------------------------------------------

    def step(self, study: str, active: int = 1) -> None:
        """Collect finished jobs, tell the engine, enqueue what it asks for, in one atomic commit."""
        with self.redis.pipeline() as pipe:
            pipe.watch(keys.study_state(study), keys.study_inflight(study), keys.study_meta(study))
            spec = StudyCreate.model_validate_json(pipe.hget(keys.study_meta(study), "spec"))
            state = StudyState.model_validate_json(pipe.get(keys.study_state(study)))
            inflight = {k.decode(): EvaluationRequest.model_validate_json(v)
                        for k, v in pipe.hgetall(keys.study_inflight(study)).items()}
            if pipe.hget(keys.study_meta(study), "cancel_requested"):
                self._cancel(study, pipe, state, inflight)
                return
            collected = self._collect(inflight)
            new_state = tell(state, [r.evaluation for r in collected.records.values()])
            accepted = self._accepted(new_state, collected)
            remaining = {j: r for j, r in inflight.items() if j not in collected.done_jobs}
            wanted = {job_id(study, r): r for r in ask(new_state)}
            stale = [j for j in remaining if j not in wanted]  # asked for no more (e.g. a past generation)
            budget = self._budget(spec, active) - (len(remaining) - len(stale))
            fresh = {j: r for j, r in wanted.items() if j not in remaining}
            fresh = dict(list(fresh.items())[: max(budget, 0)])
            change = Commit(
                state=new_state,
                records=accepted,
                maps={k: v for k, v in collected.maps.items() if k in accepted},
                generations=list(new_state.history),
                candidates=[c for cid, c in new_state.candidates.items() if cid not in state.candidates],
                inflight_added={j: r.model_dump_json() for j, r in fresh.items()},
                inflight_removed=[*collected.done_jobs, *stale],
                status="finished" if new_state.finished else None,
            )
            self.store.commit(study, pipe, change)
            try:
                pipe.execute()
            except redis.WatchError:
                return  # another process moved the study first; its commit stands
        for record in change.generations:
            best = record.fittest
            log.info("study %s: generation %d done (fittest %s, hypervolume %s)", study, record.generation, best,
                     record.hypervolume)
        self._enqueue(study, spec, {**fresh, **{j: remaining[j] for j in collected.missing if j in wanted}})
        self._discard([*collected.done_jobs, *stale])

    def _budget(self, spec: StudyCreate, active: int) -> int:
        """Jobs one study may have in flight: enough to keep its share of the workers busy between ticks."""
        queue = Queue(keys.queue_name(spec.runner.name), connection=self.redis)
        workers = Worker.count(connection=self.redis, queue=queue)
        return max(4, math.ceil(6 * max(workers, 1) / active))

    def _collect(self, inflight: dict[str, EvaluationRequest]) -> Collected:
        ids = list(inflight)
        jobs = Job.fetch_many(ids, connection=self.redis, serializer=JSONSerializer) if ids else []
        beats = self.redis.mget([keys.job_beat(j) for j in ids]) if ids else []
        collected = Collected({}, {}, [], [], 0)
        now = time.time()
        for jid, job, beat in zip(ids, jobs, beats, strict=True):
            request = inflight[jid]
            if job is None:
                collected.missing.append(jid)
                continue
            status = job.get_status(refresh=False)
            if status == JobStatus.FINISHED:
                outcome = EvaluationOutcome.model_validate(job.return_value())
                self._record(collected, jid, request, outcome, now)
            elif status in (JobStatus.FAILED, JobStatus.STOPPED, JobStatus.CANCELED):
                result = job.latest_result()
                reason = _reason(result.exc_string if result else None, f"job {status.value}")
                self._record(collected, jid, request, EvaluationOutcome(error=reason, worker=job.worker_name or ""), now)
            elif status == JobStatus.STARTED:
                started = job.started_at.timestamp() if job.started_at else now
                if beat is None and now - started > BEAT_TTL_S + LOST_GRACE_S:
                    reason = f"worker lost: no beat from {job.worker_name or 'its worker'} for over {BEAT_TTL_S} s"
                    self._record(collected, jid, request, EvaluationOutcome(error=reason, worker=job.worker_name or ""),
                                 now)
                else:
                    collected.running += 1
        return collected

    @staticmethod
    def _record(collected: Collected, jid: str, request: EvaluationRequest, outcome: EvaluationOutcome,
                now: float) -> None:
        info = {"worker": outcome.worker, "duration_s": round(outcome.duration_s, 4)}
        if outcome.objectives is not None and outcome.error is None:
            evaluation = Evaluation.success(request, outcome.objectives, **info)
        else:
            evaluation = Evaluation.failure(request, outcome.error or "no objectives returned", **info)
        collected.records[request.key] = EvaluationRecord(
            evaluation=evaluation, outcome=outcome.model_copy(update={"map_pgm_zlib": None}), recorded_at=now
        )
        if outcome.map_pgm_zlib:
            collected.maps[request.key] = outcome.map_pgm_zlib
        collected.done_jobs.append(jid)

    @staticmethod
    def _accepted(state: StudyState, collected: Collected) -> dict[str, EvaluationRecord]:
        """The records the engine kept (as it recorded them): duplicates and stale results are dropped."""
        recorded = {f"g{e.generation}-c{e.candidate}-a{e.attempt}": e
                    for evaluations in state.evaluations.values() for e in evaluations}
        return {k: r.model_copy(update={"evaluation": recorded[k]})
                for k, r in collected.records.items() if k in recorded}

    def _enqueue(self, study: str, spec: StudyCreate, requests: dict[str, EvaluationRequest]) -> None:
        if not requests:
            return
        queue = Queue(keys.queue_name(spec.runner.name), connection=self.redis, serializer=JSONSerializer)
        for jid, request in requests.items():
            if Job.exists(jid, connection=self.redis):
                continue
            payload = EvaluationJob(study=study, job_id=jid, request=request, setup=spec.setup, runner=spec.runner)
            queue.enqueue(
                EVALUATE, args=(payload.model_dump(mode="json"),), job_id=jid,
                job_timeout=int(math.ceil(spec.evaluation_timeout_s)), result_ttl=self.settings.result_ttl_s,
                failure_ttl=self.settings.result_ttl_s, description=f"{spec.name}: {request.key}",
            )

    def _discard(self, job_ids: list[str]) -> None:
        """Drop finished rq jobs once their results are ours."""
        for jid in job_ids:
            try:
                Job.fetch(jid, connection=self.redis, serializer=JSONSerializer).delete()
            except Exception:  # noqa: BLE001 - already gone, or never created
                pass
            self.redis.delete(keys.job_beat(jid))

    def _cancel(self, study: str, pipe: redis.client.Pipeline, state: StudyState,
                inflight: dict[str, EvaluationRequest]) -> None:
        self.store.commit(study, pipe, Commit(state=state, inflight_removed=list(inflight), status="cancelled"))
        try:
            pipe.execute()
        except redis.WatchError:
            return
        for jid in inflight:
            try:
                job = Job.fetch(jid, connection=self.redis, serializer=JSONSerializer)
                if job.get_status(refresh=False) == JobStatus.QUEUED:
                    job.cancel()
                job.delete()
            except Exception:  # noqa: BLE001 - a job that already left is fine
                pass
        log.info("study %s cancelled", study)
