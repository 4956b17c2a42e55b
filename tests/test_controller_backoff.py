"""A study no live worker can run costs the controller next to nothing: it is stepped on a backoff, not every
tick, and at every tick again once a worker serves its runner (a real Valkey, the controller driven by hand with
a clock of its own: nothing here depends on timing)."""

from __future__ import annotations

from collections import Counter

from rq import Queue, Worker

from api.controller import Controller
from api.schemas import StudyCreate
from api.settings import Settings
from api.store import StudyStore
from worker import keys


def test_stalled_studies_back_off_and_resume_at_once(clean_redis):
    store = StudyStore(clean_redis)
    studies = [store.create(StudyCreate(name=f"stalled {i}", population=2, generations=1)) for i in range(3)]
    controller = Controller(clean_redis, Settings(controller=False))
    steps: Counter[str] = Counter()
    real_step = controller.step
    controller.step = lambda study, **kw: (steps.update([study]), real_step(study, **kw))  # type: ignore[method-assign]
    now = [0.0]
    controller.clock = lambda: now[0]
    for tick in range(100):  # 20 s of 0.2 s ticks with no worker at all
        now[0] = tick * 0.2
        controller.tick()
    assert all(steps[s] == 5 for s in studies), steps  # at 0, 1, 3, 7, 15 s: not 100 times each

    worker = Worker([Queue(keys.queue_name("simulator"), connection=clean_redis)], connection=clean_redis)
    worker.register_birth()
    controller._workers = (0.0, {})  # the next tick re-reads the fleet (it does every 2 s)
    steps.clear()
    for tick in range(10):
        now[0] = 20 + tick * 0.2
        controller.tick()
    assert all(steps[s] == 10 for s in studies), steps  # served: every tick again
    worker.register_death()
