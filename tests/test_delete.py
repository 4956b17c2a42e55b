"""DELETE leaves no work behind: the study's queued validation and verification jobs, the outcome and beat keys
of its jobs and its own keys all go; a worker started afterwards finds nothing of it to run."""

from __future__ import annotations

import httpx
from conftest import AUTH, post_as_worker, wait_until
from rq import Queue

from api.controller import Controller
from api.schemas import StudyCreate
from api.settings import Settings
from api.store import StudyStore
from api.validation import ValidationCreate, ValidationStore
from api.verification import VerificationCreate, VerificationStore
from worker import keys
from worker.protocol import EvaluationOutcome


def _keys_naming(connection, study: str) -> list[str]:
    return sorted(k.decode() for k in connection.scan_iter(count=1000) if study in k.decode())


def test_delete_removes_queued_validations_verifications_and_every_key(processes, clean_redis):
    _, url = processes.api(MOGASLAM_CONTROLLER="false")  # no controller, no worker: every job stays queued
    store = StudyStore(clean_redis)
    study = store.create(StudyCreate(name="to delete", population=2, generations=1, setup=2, retries=0))
    controller = Controller(clean_redis, Settings(controller=False))
    controller.step(study)
    outcome = EvaluationOutcome(objectives={"n_c": 40.0, "n_e": 20.0, "eta": 0.2}, worker="w")
    for member in clean_redis.hkeys(keys.study_inflight(study)):
        post_as_worker(clean_redis, member.decode(), outcome)
    wait_until(lambda: controller.step(study) or store.meta(study)["status"] == "finished", 30, "the study")
    best = store.generation(study, 0).best
    VerificationStore(clean_redis).create(study, VerificationCreate(seeds=3), best, store.candidate(study, best).params)
    ValidationStore(clean_redis).create(study, ValidationCreate(repeats=2), 0, {"default": -1, "best": best})
    controller.tick()  # enqueues the validation's and the verification's runs
    queue = Queue(keys.queue_name("simulator"), connection=clean_redis)
    queued = [j for j in queue.get_job_ids() if j.startswith(f"{study}-")]
    assert len(queued) >= 2 * 3 + 2 * 2  # verification: 3 seeds × 2 roles; validation: 2 roles × 2 repeats
    post_as_worker(clean_redis, queued[0], outcome)  # as if a worker had taken it and posted
    clean_redis.set(keys.job_beat("default", queued[1]), "1", ex=60)
    assert len(_keys_naming(clean_redis, study)) > 20

    assert httpx.delete(f"{url}/studies/{study}", headers=AUTH).status_code == 204
    assert _keys_naming(clean_redis, study) == []
    assert not [j for j in queue.get_job_ids() if j.startswith(f"{study}-")]
    assert httpx.get(f"{url}/studies/{study}").status_code == 404
