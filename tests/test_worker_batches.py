"""A batch through a real rq worker and Valkey: every member posts its own outcome; one that raises or overruns
its time limit fails alone and the batch goes on."""

from __future__ import annotations

import time

from rq import Queue
from rq.job import Job, JobStatus
from rq.serializers import JSONSerializer

from ga import EvaluationRequest
from worker import jobs, keys
from worker.protocol import EVALUATE, EvaluationBatch, EvaluationJob, EvaluationOutcome, RunnerChoice, job_id
from worker.rqworker import make_worker
from worker.runners import Runner


class ByCandidate(Runner):
    """Candidate 1 raises, candidate 2 never returns, the others succeed at once."""

    name = "simulator"

    def run(self, job: EvaluationJob) -> EvaluationOutcome:
        if job.request.candidate == 1:
            raise ValueError("no map was saved")
        if job.request.candidate == 2:
            time.sleep(3600)
        return EvaluationOutcome(objectives={"n_c": float(job.request.candidate)})


def _batch(candidates: list[int], member_timeout_s: int | None) -> EvaluationBatch:
    members = []
    for c in candidates:
        request = EvaluationRequest(candidate=c, generation=0, attempt=0, seed=c, params={"Vis/MinInliers": 15})
        members.append(
            EvaluationJob(study="s1", job_id=job_id("s1", request), request=request, setup=2, runner=RunnerChoice())
        )
    batch = EvaluationBatch.of(members)
    return batch.model_copy(update={"member_timeout_s": member_timeout_s})


def _outcome(connection, member: str) -> EvaluationOutcome:
    return EvaluationOutcome.model_validate_json(connection.get(keys.job_outcome("default", member)))


def test_each_member_posts_its_outcome_and_a_failing_one_fails_alone(clean_redis):
    jobs.configure({"simulator": ByCandidate()})
    batch = _batch([0, 1, 2, 3], member_timeout_s=1)
    queue = Queue(keys.queue_name("simulator"), connection=clean_redis, serializer=JSONSerializer)
    queue.enqueue(EVALUATE, batch.model_dump(mode="json"), job_id=batch.job_id, result_ttl=600, job_timeout=120)
    assert batch.job_id == "s1-g0-c0-a0-b4"

    make_worker(clean_redis, ["simulator"], "simple").work(burst=True)

    ok0, raised, hung, ok3 = (_outcome(clean_redis, m.job_id) for m in batch.members)
    assert ok0.objectives == {"n_c": 0.0} and ok3.objectives == {"n_c": 3.0} and ok0.error is None
    assert raised.error == "ValueError: no map was saved" and raised.objectives is None
    assert hung.error == "timed out after 1 s (the study's evaluation_timeout_s)" and hung.duration_s >= 1
    assert Job.fetch(batch.job_id, connection=clean_redis, serializer=JSONSerializer).get_status() == JobStatus.FINISHED
    assert clean_redis.llen(keys.WAKE) == 1  # the controller is woken once, by the last member
    assert clean_redis.get(keys.job_beat("default", batch.job_id)) is None


class DeclaredLostAfterFirst(Runner):
    """After candidate 0's run, the controller declares the batch lost (as after a partition) and deletes its rq
    job, as it does before retrying the members elsewhere; the worker, unaware, runs on."""

    name = "simulator"

    def __init__(self, connection, batch_job_id: str) -> None:
        self.connection, self.batch_job_id = connection, batch_job_id

    def run(self, job: EvaluationJob) -> EvaluationOutcome:
        if job.request.candidate == 1:
            Job.fetch(self.batch_job_id, connection=self.connection, serializer=JSONSerializer).delete()
        return EvaluationOutcome(objectives={"n_c": float(job.request.candidate)})


def test_a_batch_declared_lost_posts_nothing_more(clean_redis):
    """A late outcome of a retried member would never be collected and would stay for OUTCOME_TTL_S."""
    batch = _batch([0, 1, 2], member_timeout_s=None)
    jobs.configure({"simulator": DeclaredLostAfterFirst(clean_redis, batch.job_id)})
    queue = Queue(keys.queue_name("simulator"), connection=clean_redis, serializer=JSONSerializer)
    queue.enqueue(EVALUATE, batch.model_dump(mode="json"), job_id=batch.job_id, result_ttl=0, job_timeout=120)

    make_worker(clean_redis, ["simulator"], "simple").work(burst=True)

    posted = [clean_redis.get(keys.job_outcome("default", m.job_id)) is not None for m in batch.members]
    assert posted == [True, False, False]
