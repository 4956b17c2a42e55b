"""What moves a study wakes the controllers: a new or cancelled study (generation 0 is enqueued, and a cancel
carried out, at once), a validation started, a job that fails as a whole — rather than the controller's next
interval (a real Valkey and real rq workers in burst mode; nothing here waits on a clock)."""

from __future__ import annotations

import pytest
from rq import Queue
from rq.job import Job, JobStatus
from rq.serializers import JSONSerializer

from api.controller import Controller
from api.schemas import StudyCreate
from api.settings import Settings
from api.store import StudyStore
from api.validation import ValidationCreate, ValidationStore
from ga import EvaluationRequest
from worker import jobs, keys
from worker.protocol import EVALUATE, EvaluationBatch, EvaluationJob, RunnerChoice, job_id
from worker.rqworker import make_worker
from worker.runners import SimulatorRunner


def test_creating_and_cancelling_a_study_wake_the_controller(clean_redis):
    store = StudyStore(clean_redis)
    controller = Controller(clean_redis, Settings(controller=False, controller_interval_s=60))
    study = store.create(StudyCreate(name="woken", population=2, generations=1))
    assert clean_redis.llen(keys.WAKE) == 1
    controller._wait()  # returns on the token, not after 60 s, and takes it
    assert clean_redis.llen(keys.WAKE) == 0
    store.request_cancel(study)
    assert clean_redis.llen(keys.WAKE) == 1
    for _ in range(2 * keys.WAKE_TOKENS_KEPT):  # nobody listening: the list stays short
        store.request_cancel(study)
    assert clean_redis.llen(keys.WAKE) == keys.WAKE_TOKENS_KEPT


def test_starting_a_validation_wakes_the_controller(clean_redis):
    study = StudyStore(clean_redis).create(StudyCreate(name="validated", population=2, generations=1))
    clean_redis.delete(keys.WAKE)
    ValidationStore(clean_redis).create(study, ValidationCreate(), generation=0, candidates={"default": -1})
    assert clean_redis.llen(keys.WAKE) == 1


def _one_member_batch(study: str, runner: str = "simulator") -> dict:
    request = EvaluationRequest(candidate=0, generation=0, attempt=0, seed=1, params={"Vis/MinInliers": 15})
    job = EvaluationJob(study=study, job_id=job_id(study, request), request=request, setup=2, runner=RunnerChoice())
    batch = EvaluationBatch.of([job]).model_dump(mode="json")
    batch["runner"]["name"] = runner
    return batch


@pytest.mark.parametrize("worker_class", ["simple", "fork"])
@pytest.mark.parametrize(
    ("enqueue", "reason"),
    [
        (lambda q: q.enqueue(EVALUATE, _one_member_batch("lacking", "robot")), "does not offer runner 'robot'"),
        (lambda q: q.enqueue("os.getcwd"), "refused"),
    ],
    ids=["runner-lacking", "refused"],
)
def test_a_job_that_fails_as_a_whole_wakes_the_controller(clean_redis, worker_class, enqueue, reason):
    """It posts no outcome, so without its own wake the controller would see it only at its next interval."""
    jobs.configure({"simulator": SimulatorRunner()})
    queue = Queue(keys.queue_name("simulator"), connection=clean_redis, serializer=JSONSerializer)
    failing = enqueue(queue)
    assert clean_redis.llen(keys.WAKE) == 0
    make_worker(clean_redis, ["simulator"], worker_class).work(burst=True)
    job = Job.fetch(failing.id, connection=clean_redis, serializer=JSONSerializer)
    assert job.get_status() == JobStatus.FAILED and reason in job.latest_result().exc_string
    assert clean_redis.llen(keys.WAKE) == 1
    controller = Controller(clean_redis, Settings(controller=False, controller_interval_s=60))
    controller._wait()  # returns on the token, not after 60 s
    assert clean_redis.llen(keys.WAKE) == 0
