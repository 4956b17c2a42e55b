"""A controller keeps the state it committed last and uses it only while nobody else has committed since (a real
Valkey; two controllers driven by hand, as two processes would be)."""

from __future__ import annotations

from conftest import post_as_worker

from api.controller import Controller
from api.schemas import StudyCreate
from api.settings import Settings
from api.store import StudyStore
from ga import StudyState
from worker import keys
from worker.protocol import EvaluationOutcome


def test_the_state_kept_from_a_commit_is_used_only_while_it_is_the_stored_one(clean_redis):
    store = StudyStore(clean_redis)
    study = store.create(StudyCreate(name="kept", population=2, generations=2))
    first, second = (Controller(clean_redis, Settings(controller=False)) for _ in range(2))
    first.step(study)  # generation 0 asked for and committed

    kept = first._state(study, clean_redis)
    assert kept is first._states[study][1]  # no read: its own commit is the stored state
    assert kept == StudyState.model_validate_json(clean_redis.get(keys.study_state(study)))  # and equals it

    member = next(iter(clean_redis.hkeys(keys.study_inflight(study)))).decode()
    outcome = EvaluationOutcome(objectives={"n_c": 40.0, "n_e": 20.0, "eta": 0.2}, duration_s=0.1)
    post_as_worker(clean_redis, member, outcome)
    second.step(study)  # another process records that outcome and commits

    current = first._state(study, clean_redis)
    assert current is not kept and current == store.state(study)  # read again: the other commit's state
    assert clean_redis.hget(keys.study_meta(study), "state_version") != first._states[study][0]
