"""The study controller: for each running study, ask the engine, enqueue rq jobs, collect, tell, advance.

It runs in its own process (`mogaslam controller`) or in a thread of an API process. Per study and tick it holds
a lease (so one process does the work) and commits against the state it read (WATCH, so a second process can
never advance a generation twice). A job carries a batch of candidates when evaluations are quick
(api.batching); each candidate is recorded in flight with its job. Enqueueing happens after the commit that
records the job as in flight; on any later tick a job recorded in flight but missing from rq is enqueued again
under its deterministic id, which reconciles a crash between the two. A job whose beat lapses (worker
SIGKILLed, machine gone) has its unfinished candidates recorded as failed attempts at once, and the engine asks
for their next attempts, which any live worker takes.
"""

from __future__ import annotations

import contextlib
import logging
import math
import threading
import time
import uuid

import redis
from rq import Queue, Worker
from rq.exceptions import InvalidJobOperation
from rq.job import Job, JobStatus
from rq.serializers import JSONSerializer

from api import batching, validation, verification
from api.baseline import BASELINE_CANDIDATE, baseline_request, bound_by_baseline
from api.batching import EvaluationTimes
from api.custody import Custody, attributed, contested
from api.dispatch import Collected, Settling
from api.outcome_check import checked, is_refusal, refused
from api.schemas import StudyCreate
from api.seal import broken_seal, seal, seal_key
from api.settings import Settings
from api.store import Commit, EvaluationRecord, InFlight, StudyStore
from ga import Evaluation, EvaluationRequest, StudyState, ask, compact, tell
from worker import keys
from worker.keys import BEAT_TTL_S
from worker.protocol import ERROR_CHARS, EVALUATE, BatchMember, EvaluationBatch, EvaluationOutcome, job_id

log = logging.getLogger("mogaslam.controller")

MAP_MEASURES = ("coverage_m2",)
"""The saved map's figures a study's constraints may bound; with the run's truth measures (EvaluationOutcome.measures)
they go to the engine with each evaluation, which takes its objectives and constrained measures from them."""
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
JOB_TIMEOUT_MARGIN_S = 10
"""rq's timeout for a whole job: its members' limits (each one's own, see EvaluationBatch) and this."""


def _reason(text: str | None, fallback: str) -> str:
    lines = [line for line in (text or "").strip().splitlines() if line.strip()]
    return (lines[-1] if lines else fallback)[-ERROR_CHARS:]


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
        self._states: dict[str, tuple[bytes, StudyState]] = {}  # study → (version, state) of our last commit
        self._times: dict[str, EvaluationTimes] = {}  # study → its evaluations' measured durations (batch sizes)
        self._lease_fresh_until: dict[str, float] = {}  # study → until when our lease needs no refresh
        self._idle: dict[str, tuple[float, float]] = {}  # study → (when to step it next, the backoff after that)
        self.clock = time.monotonic
        self.custody = Custody(connection)
        self._seal_key: bytes | None = None

    def seal_key(self) -> bytes:
        """The key this controller seals jobs with (api.seal), read from Valkey once."""
        if self._seal_key is None:
            self._seal_key = seal_key(self.redis)
        return self._seal_key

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
        """Until a job posts its last outcome (it pushes to the wake list) or the interval passes. No pause to
        gather more: a job already brings a batch of outcomes, and a pause would idle every worker at each
        generation's barrier."""
        try:
            if self.redis.blpop([keys.WAKE], timeout=self.settings.controller_interval_s):
                self.redis.delete(keys.WAKE)
        except redis.ConnectionError:
            self._stop.wait(self.settings.controller_interval_s)

    # --- one pass over the studies ---------------------------------------------------------------------------

    def tick(self) -> None:
        validation.drive(self, self.redis)
        verification.drive(self, self.redis)
        running = self.store.running()
        self._states = {study: self._states[study] for study in running if study in self._states}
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
                k.decode(): InFlight.model_validate_json(v) for k, v in pipe.hgetall(keys.study_inflight(study)).items()
            }
            if pipe.hget(keys.study_meta(study), "cancel_requested"):
                self._cancel(study, pipe, self._state(study, pipe), inflight)
                return
            collected = self.collect(study, spec.runner.name, inflight, tuple(spec.objectives))
            times = self._times.setdefault(study, EvaluationTimes())
            for record in collected.records.values():
                if record.evaluation.ok:
                    times.add(record.outcome.duration_s)
            serving = (workers or {}).get(keys.queue_name(spec.runner.name), 1)
            largest = batching.size_by_time(times.median_s(), self.settings.batch_target_s)
            share = self._budget(serving, active) * largest
            if not collected.records and not collected.missing and len(inflight) >= share:
                return  # its jobs run, its share of the queue is full, nothing arrived: nothing to decide, so
                # the state (tens of KB of JSON) is neither read nor written
            state = self._state(study, pipe)
            new_state = tell(state, [r.evaluation for r in collected.records.values()])
            accepted = self._accepted(new_state, collected)
            baseline = {k: r for k, r in collected.records.items() if r.evaluation.candidate == BASELINE_CANDIDATE}
            tries = [EvaluationRecord.model_validate_json(v) for v in pipe.hvals(keys.study_baseline(study))]
            tries += baseline.values()
            pending_baseline = baseline_request(spec, [r.evaluation.ok for r in tries], new_state.config.paired)
            if new_state.stopped:  # a failed study compares nothing: its baseline run is no longer wanted
                pending_baseline = None
            new_state, waiting = bound_by_baseline(spec, new_state, tries, pending_baseline)
            remaining = {j: e for j, e in inflight.items() if j not in collected.done_jobs}
            asked = [] if waiting else ask(new_state)
            wanted = {job_id(study, r): r for r in [*filter(None, [pending_baseline]), *asked]}
            stale = [j for j in remaining if j not in wanted]  # asked for no more (e.g. a past generation)
            budget = share - (len(remaining) - len(stale))
            unassigned = {j: r for j, r in wanted.items() if j not in remaining}
            fresh = self._within(budget, unassigned, batching.plan(unassigned, largest, serving))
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
                inflight_added={j: e.model_dump_json() for j, e in fresh.items()},
                inflight_removed=[*collected.done_jobs, *stale],
                status=("failed" if new_state.stopped else "finished") if finished else None,
                reason=new_state.stopped if finished else None,
            )
            version = self.store.commit(study, pipe, change)
            try:
                pipe.execute()
            except redis.WatchError:
                return  # another process moved the study first; its commit stands
            if finished:
                self._states.pop(study, None)
            else:
                self._states[study] = (version.encode(), compact(new_state))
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
        self.enqueue(study, spec, {**fresh, **reconcile}, maybe_enqueued={e.job_of(j) for j, e in reconcile.items()})
        self.discard([*collected.done_jobs, *stale], collected)

    @staticmethod
    def _within(budget: int, requests: dict[str, EvaluationRequest], batch_of: dict[str, str]) -> dict[str, InFlight]:
        """Whole batches, in the plan's order, while their members fit the study's share of the queue."""
        fresh: dict[str, InFlight] = {}
        for batch, members in batching.batches(batch_of).items():
            if len(fresh) + len(members) > budget:
                break
            for member in members:
                fresh[member] = InFlight(request=requests[member], job=batch, last=member == members[-1])
        return fresh

    def _state(self, study: str, pipe: redis.client.Pipeline) -> StudyState:
        """The study's state: what this process committed last if nobody has committed since (the version in
        the meta says so; the WATCH guards the rest), else read and parsed (tens of KB of JSON)."""
        version, state = self._states.get(study, (None, None))
        if state is not None and pipe.hget(keys.study_meta(study), "state_version") == version:
            return state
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

    def collect(
        self, scope: str, runner: str, inflight: dict[str, InFlight], objectives: tuple[str, ...] = ()
    ) -> Collected:
        """Outcomes of the batches whose last member its holder has posted (one round trip for the holders, one
        MGET for the last members, one for the rest); every SCAN_INTERVAL_S, rq's view of the other batches:
        failed, lost, or never enqueued. A batch that ended early keeps the outcomes its members posted; the
        others fail with its reason (or, never enqueued, are enqueued again). A batch two credentials claim to
        hold is recorded as failed, whatever either posted (api.custody)."""
        collected = Collected()
        if not inflight:
            return collected
        members: dict[str, list[str]] = {}  # rq job id → its members in flight
        for member, entry in inflight.items():
            members.setdefault(entry.job_of(member), []).append(member)
        queue = Queue(keys.queue_name(runner), connection=self.redis)
        holders = self.custody.holders(list(members), queue.key)
        holder = collected.job_holders = {j: hs[0] for j, hs in holders.items() if len(hs) == 1}
        collected.held_by = {m: holder[j] for j in holder for m in members[j]}
        lasts = {j: next((m for m in members[j] if inflight[m].last), members[j][-1]) for j in holder}
        posted = self.redis.mget([keys.job_outcome(holder[j], m) for j, m in lasts.items()]) if lasts else []
        done = {j for j, raw in zip(lasts, posted, strict=True) if raw is not None}
        ended = "its job ended without posting this candidate's outcome"
        settle = [Settling(m, ended) for j in done for m in members[j]]
        for j in (j for j, hs in holders.items() if len(hs) > 1):
            settle += [Settling(m, contested(holders[j]), read_outcome=False) for m in members[j]]
            collected.stale_keys += [keys.job_outcome(u, m) for u in holders[j] for m in members[j]]
            collected.stale_keys += [keys.job_beat(u, j) for u in holders[j]]
            if (job := Job.fetch_many([j], connection=self.redis, serializer=JSONSerializer)[0]) is not None:
                collected.leftovers.append(job)
        pending = {j: ms for j, ms in members.items() if j not in done and len(holders[j]) <= 1}
        now = time.time()
        if pending and time.monotonic() - self._scanned_at.get(scope, 0.0) >= SCAN_INTERVAL_S:
            self._scanned_at[scope] = time.monotonic()
            settle += self._scan(collected, queue, pending, holder, now)
        self._settle(collected, settle, inflight, now, objectives)
        for jid in collected.done_jobs:
            self._limbo_since.pop(inflight[jid].job_of(jid), None)
        return collected

    def _scan(
        self, collected: Collected, queue: Queue, pending: dict[str, list[str]], holder: dict[str, str], now: float
    ) -> list[Settling]:
        """How every member of the pending batches that ended settles (its reason if it posted nothing — None:
        enqueue it again —, the worker that held it); batches still queued or running are left."""
        jobs = Job.fetch_many(list(pending), connection=self.redis, serializer=JSONSerializer)
        held = [j for j in pending if j in holder]
        beats = self.redis.mget([keys.job_beat(holder[j], j) for j in held]) if held else []
        beating = {j for j, beat in zip(held, beats, strict=True) if beat is not None}
        waiting: set[str] | None = None  # the queue's job ids, read only if a job claims to be queued
        settle: list[Settling] = []
        for (jid, members), job in zip(pending.items(), jobs, strict=True):
            reason: str | None
            worker = holder.get(jid, "")
            if job is None:  # finished and posted since the MGET, or never enqueued (a crash after the commit)
                reason = None
            else:
                status = job.get_status(refresh=False)
                if worker and (job.worker_name or "").startswith(f"{worker}."):
                    worker = job.worker_name
                if status in (JobStatus.FAILED, JobStatus.STOPPED, JobStatus.CANCELED):
                    result = job.latest_result()
                    reason = _reason(result.exc_string if result else None, f"job {status.value}")
                elif status == JobStatus.STARTED:
                    started = job.started_at.timestamp() if job.started_at else now
                    if jid in beating or now - started <= LOST_AFTER_S:
                        continue  # running (or just finished: its outcomes are collected next step)
                    reason = f"worker lost: no beat from {worker or 'its worker'} for over {BEAT_TTL_S} s"
                elif status == JobStatus.QUEUED:
                    waiting = set(queue.get_job_ids()) if waiting is None else waiting
                    if jid in waiting:
                        continue
                    since = self._limbo_since.setdefault(jid, now)  # dequeued, never started: is its worker alive?
                    if now - since <= LOST_AFTER_S:
                        continue
                    reason = f"worker lost: the job left the queue and never started within {LOST_AFTER_S:.0f} s"
                    self.redis.lrem(f"{queue.key}:intermediate", 0, jid)
                else:
                    continue
                collected.leftovers.append(job)
            settle += [Settling(m, reason, worker) for m in members]
        return settle

    def _settle(
        self,
        collected: Collected,
        settle: list[Settling],
        inflight: dict[str, InFlight],
        now: float,
        objectives: tuple[str, ...],
    ) -> None:
        """Record each member's outcome as its holder posted it, or its batch's reason; a member with neither is
        missing. A posted outcome is data until checked: its values (api.outcome_check) and its seal (api.seal)."""
        if not settle:
            return
        held_by = collected.held_by
        readable = [s for s in settle if s.read_outcome and s.member in held_by]
        raws = self.redis.mget([keys.job_outcome(held_by[s.member], s.member) for s in readable]) if readable else []
        posted = {s.member: raw for s, raw in zip(readable, raws, strict=True) if raw is not None}
        for entry in settle:
            request = inflight[entry.member].request
            if entry.member in posted:
                outcome = self._checked(posted[entry.member], held_by[entry.member], entry.member, inflight)
                self._record(collected, entry.member, request, outcome, now, objectives)
            elif entry.reason is not None:
                outcome = EvaluationOutcome(error=entry.reason, worker=entry.worker)
                self._record(collected, entry.member, request, outcome, now, ())
            else:
                collected.missing.append(entry.member)

    def _checked(self, raw: bytes, holder: str, member: str, inflight: dict[str, InFlight]) -> EvaluationOutcome:
        """A posted outcome as it may be recorded: refused if its values or its seal fail, under its holder's name,
        without the job it echoed."""
        outcome = checked(raw, holder)
        if not is_refusal(outcome) and (problem := broken_seal(self.seal_key(), outcome, member, inflight[member])):
            outcome = refused(problem, outcome.worker)
        return attributed(outcome, holder).model_copy(update={"job": None, "seal": ""})

    @staticmethod
    def _record(
        collected: Collected,
        jid: str,
        request: EvaluationRequest,
        outcome: EvaluationOutcome,
        now: float,
        objectives: tuple[str, ...],
    ) -> None:
        """The evaluation as the engine (and the baseline) sees it: the study's truth objectives taken from the
        run's measures beside its proxies, and the measures constraints may bound."""
        info = {"worker": outcome.worker, "duration_s": round(outcome.duration_s, 4)}
        if outcome.objectives is not None and outcome.error is None:
            measures = {k: float(v) for k in MAP_MEASURES if isinstance(v := outcome.metrics.get(k), int | float)}
            measures |= outcome.measures
            evaluation = Evaluation.success(request, outcome.objectives, measures=measures, **info)
            evaluation = evaluation.with_objectives_from_measures(objectives)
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
        recorded = {e.key: e for evaluations in state.evaluations.values() for e in evaluations}
        return {
            k: r.model_copy(update={"evaluation": recorded[k]}) for k, r in collected.records.items() if k in recorded
        }

    def enqueue(self, study: str, spec: StudyCreate, entries: dict[str, InFlight], maybe_enqueued: set[str]) -> None:
        """One rq job per batch, in one pipeline; jobs in `maybe_enqueued` (reconciled after a crash) are skipped if
        rq has them."""
        if not entries:
            return
        queue = Queue(keys.queue_name(spec.runner.name), connection=self.redis, serializer=JSONSerializer)
        members = batching.batches({m: e.job_of(m) for m, e in entries.items()})
        data = [
            Queue.prepare_data(
                EVALUATE,
                args=(self._payload(study, spec, jid, [(m, entries[m].request) for m in ms]),),
                job_id=jid,
                timeout=math.ceil(spec.evaluation_timeout_s * spec.repeats * len(ms)) + JOB_TIMEOUT_MARGIN_S,
                result_ttl=0,
                failure_ttl=self.settings.result_ttl_s,
                description=f"{spec.name}: {entries[ms[0]].request.key}" + (f" +{len(ms) - 1}" if len(ms) > 1 else ""),
            )
            for jid, ms in members.items()
            if jid not in maybe_enqueued or not Job.exists(jid, connection=self.redis)
        ]
        if data:
            with self.redis.pipeline() as pipe:
                queue.enqueue_many(data, pipeline=pipe)
                pipe.execute()

    def _payload(self, study: str, spec: StudyCreate, jid: str, members: list[tuple[str, EvaluationRequest]]) -> dict:
        """The batch job's payload, each member sealed over the job its worker will run (api.seal)."""
        batch = EvaluationBatch(
            study=study,
            job_id=jid,
            members=[BatchMember(job_id=m, request=request) for m, request in members],
            setup=spec.setup,
            runner=spec.runner,
            repeats=spec.repeats,
            aggregate=spec.aggregate,
            member_timeout_s=math.ceil(spec.evaluation_timeout_s * spec.repeats),
        )
        key = self.seal_key()
        sealed = [m.model_copy(update={"seal": seal(key, j)}) for m, j in zip(batch.members, batch.jobs(), strict=True)]
        return batch.model_copy(update={"members": sealed}).model_dump(mode="json")

    def discard(self, job_ids: list[str], collected: Collected) -> None:
        """Drop what recorded members left behind: their holders' posted outcomes, the beats and rq jobs of batches
        that failed, were lost or contested (a batch that finished deleted its beat, and rq the job: result_ttl 0),
        and whatever both claimants of a contested batch posted."""
        if not job_ids:
            return
        held_by, holders, leftovers = collected.held_by, collected.job_holders, collected.leftovers
        outcomes = [keys.job_outcome(held_by[j], j) for j in job_ids if j in held_by]
        beats = [keys.job_beat(holders[job.id], job.id) for job in leftovers if job.id in holders]
        with self.redis.pipeline() as pipe:
            if outcomes or beats or collected.stale_keys:
                pipe.delete(*outcomes, *beats, *collected.stale_keys)
            for job in leftovers:
                with contextlib.suppress(InvalidJobOperation):  # rq deleted it meanwhile: nothing left to drop
                    job.delete(pipeline=pipe)
            pipe.execute()

    def _cancel(
        self, study: str, pipe: redis.client.Pipeline, state: StudyState, inflight: dict[str, InFlight]
    ) -> None:
        self.store.commit(study, pipe, Commit(state=state, inflight_removed=list(inflight), status="cancelled"))
        try:
            pipe.execute()
        except redis.WatchError:
            return
        for jid in {e.job_of(m) for m, e in inflight.items()}:
            try:
                job = Job.fetch(jid, connection=self.redis, serializer=JSONSerializer)
                if job.get_status(refresh=False) == JobStatus.QUEUED:
                    job.cancel()
                job.delete()
            except Exception:  # a job that already left is fine
                pass
        log.info("study %s cancelled", study)
