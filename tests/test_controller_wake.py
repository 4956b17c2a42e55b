"""A new or cancelled study wakes the controllers: generation 0 is enqueued, and a cancel carried out, at once
rather than at the controller's next interval (a real Valkey; nothing here waits on a clock)."""

from __future__ import annotations

from api.controller import Controller
from api.schemas import StudyCreate
from api.settings import Settings
from api.store import StudyStore
from worker import keys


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
