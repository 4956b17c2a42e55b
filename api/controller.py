"""The study controller: for each running study, ask the engine, enqueue rq jobs, collect, tell, advance.

It runs in a thread of every API process. Per study and tick it holds a lease (so one process does the work)
and commits against the state it read (WATCH, so a second process can never advance a generation twice).
Enqueueing happens after the commit that records the job as in flight; on any later tick a job recorded in
flight but missing from rq is enqueued again under its deterministic id, which reconciles a crash between
the two. A job whose beat lapses (worker SIGKILLed, machine gone) is recorded as a failed attempt at once,
and the engine asks for the next attempt, which any live worker takes.
"""

from __future__ import annotations

import contextlib
import logging
import math
import threading
import time
import uuid
from dataclasses import dataclass, field

import redis
from rq import Queue, Worker
from rq.exceptions import InvalidJobOperation
from rq.job import Job, JobStatus
from rq.serializers import JSONSerializer

from api import validation
from api.baseline import BASELINE_CANDIDATE, baseline_request, bound_by_baseline
from api.schemas import StudyCreate
from api.settings import Settings
from api.store import Commit, EvaluationRecord, StudyStore
from ga import Evaluation, EvaluationRequest, StudyState, ask, tell
from worker import keys
from worker.jobs import BEAT_TTL_S
from worker.protocol import EVALUATE, EvaluationJob, EvaluationOutcome, job_id

log = logging.getLogger("mogaslam.controller")

BATCH_WINDOW_S = 0.08
MEASURES = ("coverage_m2",)
"""What a study's constraints may bound, passed to the engine with each evaluation (it keeps those it needs)."""
SCAN_INTERVAL_S = 1.0
"""How often a study's unfinished jobs are checked in rq (failed, lost, never enqueued); finished jobs post
their outcomes and are collected on every step."""
WORKERS_TTL_S = 2.0
IDLE_BACKOFF_S = (1.0, 10.0)
"""A study no live worker can run is stepped after 1, 2, 4, 8, then every 10 s instead of every tick (so a stack
holding many stalled studies costs next to nothing), and at every tick again once a worker serves its runner."""
LOST_GRACE_S = 2.0
LOST_AFTER_S = BEAT_TTL_S + LOST_GRACE_S
"""A job is declared lost this long after its beat lapsed, or after it left the queue without starting
(its worker died between dequeue and start; rq's own intermediate-queue cleanup takes over a minute)."""
ERROR_TAIL_CHARS = 500


@dataclass
class Collected:
    records: dict[str, EvaluationRecord] = field(default_factory=dict)
    maps: dict[str, str] = field(default_factory=dict)
    done_jobs: list[str] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)
    leftovers: list[Job] = field(default_factory=list)
    """rq jobs that ended without posting an outcome (failed, lost): deleted once recorded."""
    running: int = 0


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
        self._limbo_since: dict[str, float] = {}  # job id → when it was first seen dequeued but not started
        self._specs: dict[str, StudyCreate] = {}
        self._scanned_at: dict[str, float] = {}
        self._workers: tuple[float, dict[str, int]] = (0.0, {})
        self._lease_fresh_until: dict[str, float] = {}  # study → until when our lease needs no refresh
        self._idle: dict[str, tuple[float, float]] = {}  # study → (when to step it next, the backoff after that)
        self.clock = time.monotonic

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
            self._wait()

    def _wait(self) -> None:
        """Until a job posts an outcome (it pushes to the wake list) or the interval passes; after a wake-up,
        a short batching pause lets outcomes finishing together share one step."""
        try:
            if self.redis.blpop([keys.WAKE], timeout=self.settings.controller_interval_s):
                self._stop.wait(BATCH_WINDOW_S)
                self.redis.delete(keys.WAKE)
        except redis.ConnectionError:
            self._stop.wait(self.settings.controller_interval_s)

    # --- one pass over the studies ---------------------------------------------------------------------------

    def tick(self) -> None:
        validation.drive(self, self.redis)
        running = self.store.running()
        if not running:
            return
        self._round += 1
        offset = self._round % len(running)  # rotate who enqueues first: fair shares of the queue
        workers = self._workers_per_queue()
        for study in running[offset:] + running[:offset]:
            if self._stalled(study, workers):
                continue
            if self.hold_lease(study):
                self.step(study, active=len(running), workers=workers)

    def _stalled(self, study: str, workers: dict[str, int]) -> bool:
        """Whether to skip the study this tick: no live worker serves its runner and its backoff has not passed."""
        if workers.get(keys.queue_name(self._spec(study, self.redis).runner.name), 0) > 0:
            self._idle.pop(study, None)
            return False
        now = self.clock()
        due, backoff = self._idle.get(study, (now, IDLE_BACKOFF_S[0]))
        if now < due:
            return True
        self._idle[study] = (now + backoff, min(2 * backoff, IDLE_BACKOFF_S[1]))
        return False

    def _workers_per_queue(self) -> dict[str, int]:
        """Live workers per queue, re-read every WORKERS_TTL_S."""
        read_at, counts = self._workers
        if time.monotonic() - read_at < WORKERS_TTL_S:
            return counts
        counts = {}
        for w in Worker.all(connection=self.redis):
            for name in w.queue_names():
                counts[name] = counts.get(name, 0) + 1
        self._workers = (time.monotonic(), counts)
        return counts

    def hold_lease(self, study: str) -> bool:
        """Take or keep the study's lease. A lease refreshed less than a third of its TTL ago is still ours
        (only its expiry could hand it on), so most ticks spend no round trip on it; the commit's WATCH guards
        correctness either way, the lease only keeps two controllers from doing the same work."""
        if time.monotonic() < self._lease_fresh_until.get(study, -math.inf):  # real time, as Valkey's TTL runs
            return True
        key, ttl_ms = keys.study_lease(study), int(self.settings.lease_ttl_s * 1000)
        held = bool(self.redis.set(key, self.token, nx=True, px=ttl_ms))
        if not held and self.redis.get(key) == self.token.encode():
            held = bool(self.redis.pexpire(key, ttl_ms))
        if held:
            self._lease_fresh_until[study] = time.monotonic() + self.settings.lease_ttl_s / 3
        else:
            self._lease_fresh_until.pop(study, None)
        return held

    def release_leases(self) -> None:
        self._lease_fresh_until.clear()
        for study in self.store.ids():
            key = keys.study_lease(study)
            if self.redis.get(key) == self.token.encode():
                self.redis.delete(key)

    # --- one study -------------------------------------------------------------------------------------------

    def step(self, study: str, active: int = 1, workers: dict[str, int] | None = None) -> None:
        """Collect finished jobs, tell the engine, enqueue what it asks for, in one atomic commit."""
        with self.redis.pipeline() as pipe:
            pipe.watch(keys.study_state(study), keys.study_inflight(study), keys.study_meta(study))
            spec = self._spec(study, pipe)
            inflight = {
                k.decode(): EvaluationRequest.model_validate_json(v)
                for k, v in pipe.hgetall(keys.study_inflight(study)).items()
            }
            if pipe.hget(keys.study_meta(study), "cancel_requested"):
                self._cancel(study, pipe, self._state(study, pipe), inflight)
                return
            collected = self.collect(study, spec.runner.name, inflight)
            share = self._budget((workers or {}).get(keys.queue_name(spec.runner.name), 1), active)
            if not collected.records and not collected.missing and len(inflight) >= share:
                return  # its jobs run, its share of the queue is full, nothing arrived: nothing to decide, so
                # the state (tens of KB of JSON) is neither read nor written
            state = self._state(study, pipe)
            new_state = tell(state, [r.evaluation for r in collected.records.values()])
            accepted = self._accepted(new_state, collected)
            baseline = {k: r for k, r in collected.records.items() if r.evaluation.candidate == BASELINE_CANDIDATE}
            tries = [EvaluationRecord.model_validate_json(v) for v in pipe.hvals(keys.study_baseline(study))]
            tries += baseline.values()
            pending_baseline = baseline_request(spec, [r.evaluation.ok for r in tries])
            new_state, waiting = bound_by_baseline(spec, new_state, tries, pending_baseline)
            remaining = {j: r for j, r in inflight.items() if j not in collected.done_jobs}
            asked = [] if waiting else ask(new_state)
            wanted = {job_id(study, r): r for r in [*filter(None, [pending_baseline]), *asked]}
            stale = [j for j in remaining if j not in wanted]  # asked for no more (e.g. a past generation)
            budget = share - (len(remaining) - len(stale))
            fresh = {j: r for j, r in wanted.items() if j not in remaining}
            fresh = dict(list(fresh.items())[: max(budget, 0)])
            finished = new_state.finished and pending_baseline is None
            if new_state is state and not (collected.records or collected.missing or fresh or stale or finished):
                return  # waiting for the generation's last jobs: nothing to write
            change = Commit(
                state=new_state,
                records=accepted,
                baseline=baseline,
                maps={k: v for k, v in collected.maps.items() if k in accepted or k in baseline},
                generations=list(new_state.history),
                candidates=[c for cid, c in new_state.candidates.items() if cid not in state.candidates],
                inflight_added={j: r.model_dump_json() for j, r in fresh.items()},
                inflight_removed=[*collected.done_jobs, *stale],
                status="finished" if finished else None,
            )
            self.store.commit(study, pipe, change)
            try:
                pipe.execute()
            except redis.WatchError:
                return  # another process moved the study first; its commit stands
        for record in change.generations:
            best = record.fittest
            log.info(
                "study %s: generation %d done (fittest %s, hypervolume %s)",
                study,
                record.generation,
                best,
                record.hypervolume,
            )
        reconcile = {j: remaining[j] for j in collected.missing if j in wanted}
        self.enqueue(study, spec, {**fresh, **reconcile}, maybe_enqueued=set(reconcile))
        self.discard([*collected.done_jobs, *stale], collected.leftovers)

    @staticmethod
    def _state(study: str, pipe: redis.client.Pipeline) -> StudyState:
        return StudyState.model_validate_json(pipe.get(keys.study_state(study)))

    def _spec(self, study: str, connection: redis.Redis | redis.client.Pipeline) -> StudyCreate:
        """A study's spec never changes: parse it once per process."""
        if study not in self._specs:
            self._specs[study] = StudyCreate.model_validate_json(connection.hget(keys.study_meta(study), "spec"))
        return self._specs[study]

    @staticmethod
    def _budget(workers: int, active: int) -> int:
        """Jobs one study may have in flight: enough to keep its share of the workers busy between ticks,
        few enough that studies sharing a queue interleave (fair shares)."""
        return max(4, math.ceil(6 * max(workers, 1) / active))

    def collect(self, scope: str, runner: str, inflight: dict[str, EvaluationRequest]) -> Collected:
        """Outcomes posted by finished jobs (one MGET); every SCAN_INTERVAL_S, rq's view of the rest: failed,
        lost, or never enqueued."""
        collected = Collected()
        if not inflight:
            return collected
        ids = list(inflight)
        now = time.time()
        outcomes = self.redis.mget([keys.job_outcome(j) for j in ids])
        pending = []
        for jid, raw in zip(ids, outcomes, strict=True):
            if raw is not None:
                self._record(collected, jid, inflight[jid], EvaluationOutcome.model_validate_json(raw), now)
            else:
                pending.append(jid)
        if not pending or time.monotonic() - self._scanned_at.get(scope, 0.0) < SCAN_INTERVAL_S:
            collected.running = len(pending)
            return collected
        self._scanned_at[scope] = time.monotonic()
        jobs = Job.fetch_many(pending, connection=self.redis, serializer=JSONSerializer)
        beats = self.redis.mget([keys.job_beat(j) for j in pending])
        queue = Queue(keys.queue_name(runner), connection=self.redis)
        waiting: set[str] | None = None  # the queue's job ids, read only if a job claims to be queued
        for jid, job, beat in zip(pending, jobs, beats, strict=True):
            request = inflight[jid]
            if job is None:  # finished and posted since the MGET, or never enqueued (a crash after the commit)
                raw = self.redis.get(keys.job_outcome(jid))
                if raw is not None:
                    self._record(collected, jid, request, EvaluationOutcome.model_validate_json(raw), now)
                else:
                    collected.missing.append(jid)
                continue
            status = job.get_status(refresh=False)
            worker = job.worker_name or ""
            if status in (JobStatus.FAILED, JobStatus.STOPPED, JobStatus.CANCELED):
                result = job.latest_result()
                reason = _reason(result.exc_string if result else None, f"job {status.value}")
                self._record(collected, jid, request, EvaluationOutcome(error=reason, worker=worker), now)
                collected.leftovers.append(job)
            elif status == JobStatus.STARTED:
                started = job.started_at.timestamp() if job.started_at else now
                raw = self.redis.get(keys.job_outcome(jid)) if beat is None else None
                if raw is not None:  # it finished between the outcome MGET and now
                    self._record(collected, jid, request, EvaluationOutcome.model_validate_json(raw), now)
                elif beat is None and now - started > LOST_AFTER_S:
                    reason = f"worker lost: no beat from {worker or 'its worker'} for over {BEAT_TTL_S} s"
                    self._record(collected, jid, request, EvaluationOutcome(error=reason, worker=worker), now)
                    collected.leftovers.append(job)
                else:
                    collected.running += 1
            elif status == JobStatus.QUEUED:
                waiting = set(queue.get_job_ids()) if waiting is None else waiting
                if jid in waiting:
                    continue
                since = self._limbo_since.setdefault(jid, now)  # dequeued, never started: is its worker alive?
                if now - since > LOST_AFTER_S:
                    reason = f"worker lost: the job left the queue and never started within {LOST_AFTER_S:.0f} s"
                    self._record(collected, jid, request, EvaluationOutcome(error=reason), now)
                    self.redis.lrem(f"{queue.key}:intermediate", 0, jid)
                    collected.leftovers.append(job)
        for jid in collected.done_jobs:
            self._limbo_since.pop(jid, None)
        return collected

    @staticmethod
    def _record(
        collected: Collected, jid: str, request: EvaluationRequest, outcome: EvaluationOutcome, now: float
    ) -> None:
        info = {"worker": outcome.worker, "duration_s": round(outcome.duration_s, 4)}
        if outcome.objectives is not None and outcome.error is None:
            measures = {k: float(v) for k in MEASURES if isinstance(v := outcome.metrics.get(k), int | float)}
            evaluation = Evaluation.success(request, outcome.objectives, measures=measures, **info)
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
        recorded = {
            f"g{e.generation}-c{e.candidate}-a{e.attempt}": e
            for evaluations in state.evaluations.values()
            for e in evaluations
        }
        return {
            k: r.model_copy(update={"evaluation": recorded[k]}) for k, r in collected.records.items() if k in recorded
        }

    def enqueue(
        self, study: str, spec: StudyCreate, requests: dict[str, EvaluationRequest], maybe_enqueued: set[str]
    ) -> None:
        """Enqueue in one pipeline; ids in `maybe_enqueued` (reconciled after a crash) are skipped if rq has them."""
        if not requests:
            return
        queue = Queue(keys.queue_name(spec.runner.name), connection=self.redis, serializer=JSONSerializer)
        data = [
            Queue.prepare_data(
                EVALUATE,
                args=(
                    EvaluationJob(
                        study=study, job_id=jid, request=r, setup=spec.setup, runner=spec.runner, repeats=spec.repeats
                    ).model_dump(mode="json"),
                ),
                job_id=jid,
                timeout=math.ceil(spec.evaluation_timeout_s * spec.repeats),  # the timeout is per run
                result_ttl=0,
                failure_ttl=self.settings.result_ttl_s,
                description=f"{spec.name}: {r.key}",
            )
            for jid, r in requests.items()
            if jid not in maybe_enqueued or not Job.exists(jid, connection=self.redis)
        ]
        if data:
            with self.redis.pipeline() as pipe:
                queue.enqueue_many(data, pipeline=pipe)
                pipe.execute()

    def discard(self, job_ids: list[str], leftovers: list[Job]) -> None:
        """Drop what recorded jobs left behind: posted outcomes, beats, and rq jobs that failed or were lost
        (rq deletes a successful job itself: result_ttl 0)."""
        if not job_ids:
            return
        with self.redis.pipeline() as pipe:
            pipe.delete(*[keys.job_outcome(j) for j in job_ids], *[keys.job_beat(j) for j in job_ids])
            for job in leftovers:
                with contextlib.suppress(InvalidJobOperation):  # rq deleted it meanwhile: nothing left to drop
                    job.delete(pipeline=pipe)
            pipe.execute()

    def _cancel(
        self, study: str, pipe: redis.client.Pipeline, state: StudyState, inflight: dict[str, EvaluationRequest]
    ) -> None:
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
            except Exception:  # a job that already left is fine
                pass
        log.info("study %s cancelled", study)
