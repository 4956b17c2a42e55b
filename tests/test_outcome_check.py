"""Forged or broken outcomes, as anyone with the worker credential can write them, are refused before they are
recorded: the member fails with the reason, the study goes on, and every read of the study answers."""

from __future__ import annotations

import base64
import json
import time
import tracemalloc
import zlib

import httpx
import pytest
from conftest import post_as_worker, wait_until

from api.controller import Controller
from api.outcome_check import checked
from api.schemas import StudyCreate
from api.settings import Settings
from api.store import StudyStore
from slam_runner.maps.codec import MAX_PGM_BYTES, MapRefused, pgm_from_zlib, zlib_from_pgm
from worker import keys
from worker.protocol import EvaluationOutcome

GOOD = {"objectives": {"n_c": 40.0, "n_e": 20.0, "eta": 0.2}, "measures": {"ate": 0.02}, "worker": "w1"}


def _bomb(size: int = 64 * 2**20) -> str:
    """A PGM header and `size` zero bytes: 64 MB that zlib packs into ~65 kB."""
    return base64.b64encode(zlib.compress(b"P5\n8192 8192\n255\n" + bytes(size), 9)).decode()


@pytest.mark.parametrize(
    ("change", "says"),
    [
        ({"objectives": {"n_c": float("nan"), "n_e": 20.0, "eta": 0.2}}, "objectives.n_c is not finite"),
        ({"ground_truth": {"source_map": {"aligned": {"ate_m": float("inf")}}}}, "is not finite"),
        ({"objectives": {"n_c": 40.0, "n_e": 20.0, "eta": 5.0}}, "eta = 5 lies outside [0, 1]"),
        ({"objectives": {"n_c": -1.0, "n_e": 20.0, "eta": 0.2}}, "n_c = -1 lies outside"),
        ({"measures": {"ate": 1e9}}, "ate = 1e+09 lies outside [0, 1000]"),
        ({"measures": {"occupied_error": -0.5}}, "occupied_error = -0.5 lies outside [0, 1]"),
        ({"duration_s": -3.0}, "duration_s is negative"),
        ({"map_pgm_zlib": "not base64 at all!"}, "not base64 zlib"),
        ({"map_pgm_zlib": _bomb()}, "inflates beyond"),
    ],
)
def test_an_outcome_out_of_bounds_is_a_failure_saying_why(change, says):
    raw = json.dumps({**GOOD, **change})  # json writes NaN and Infinity as a forger would
    outcome = checked(raw)
    assert outcome.objectives is None and outcome.error.startswith("refused outcome: ") and says in outcome.error
    assert outcome.worker == "w1"


def test_a_good_outcome_passes_whole_and_garbage_is_unreadable():
    pgm = b"P5\n4 2\n255\n" + bytes([0, 254, 205, 0, 254, 254, 205, 0])
    good = checked(json.dumps({**GOOD, "map_pgm_zlib": zlib_from_pgm(pgm)}))
    assert good.error is None and good.objectives == GOOD["objectives"] and pgm_from_zlib(good.map_pgm_zlib) == pgm
    for garbage in (b"\x00\xff", b"[]", b'{"objectives": {"n_c": "many"}}', b'{"surprise": 1}'):
        assert checked(garbage, worker="claimed").error.startswith("refused outcome: unreadable")


def test_a_zlib_bomb_is_refused_without_inflating_it():
    bomb = _bomb()
    tracemalloc.start()
    with pytest.raises(MapRefused):
        pgm_from_zlib(bomb)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < 3 * MAX_PGM_BYTES  # the cap and zlib's window, never the 64 MB


def test_forged_outcomes_for_every_job_are_refused_and_every_read_answers(processes, clean_redis):
    _, url = processes.api(MOGASLAM_CONTROLLER="false")  # this test's controller alone steps the study
    store = StudyStore(clean_redis)
    study = store.create(StudyCreate(name="forged", population=2, generations=2, setup=3, retries=0))
    controller = Controller(clean_redis, Settings(controller=False))
    forged = [
        {"objectives": {"n_c": 0.0, "n_e": 0.0, "eta": float("nan")}, "worker": "FORGED-BY-WORKER-USER"},
        {"objectives": {"n_c": 0.0, "n_e": 0.0, "eta": 0.0}, "map_pgm_zlib": _bomb(), "worker": "FORGED"},
        {"objectives": {"n_c": 0.0, "n_e": 0.0, "eta": 0.0}, "ground_truth": {"ate_m": float("-inf")}},
    ]
    controller.step(study)
    for i, member in enumerate(sorted(m.decode() for m in clean_redis.hkeys(keys.study_inflight(study)))):
        post_as_worker(clean_redis, member, forged[i % len(forged)])  # the attack
    started = time.monotonic()
    wait_until(lambda: controller.step(study) or store.meta(study)["status"] != "running", 30, "the study to stop")
    assert time.monotonic() - started < 30
    status = httpx.get(f"{url}/studies/{study}").json()
    assert status["status"] == "failed" and "refused outcome" in status["reason"]  # nothing forged was ranked
    record = httpx.get(f"{url}/studies/{study}/generations/0")
    assert record.status_code == 200 and all(m["objectives"] is None for m in record.json()["members"])
    for path in ("/report", "/report?format=md", "/failures", "/plots/maps.png", "/plots/fittest.png"):
        assert httpx.get(f"{url}/studies/{study}{path}", timeout=60).status_code == 200, path
    failures = httpx.get(f"{url}/studies/{study}/failures").json()
    assert failures and all(f["error"].startswith("refused outcome: ") for f in failures)


def test_a_map_stored_before_outcomes_were_checked_is_a_409_not_a_500(processes, clean_redis):
    _, url = processes.api(MOGASLAM_CONTROLLER="false")
    store = StudyStore(clean_redis)
    study = store.create(StudyCreate(name="old bomb", population=2, generations=1, setup=2, retries=0))
    controller = Controller(clean_redis, Settings(controller=False))
    controller.step(study)
    pgm = b"P5\n2 1\n255\n" + bytes([0, 254])
    for member in clean_redis.hkeys(keys.study_inflight(study)):
        outcome = EvaluationOutcome(**GOOD, map_pgm_zlib=zlib_from_pgm(pgm))
        post_as_worker(clean_redis, member.decode(), outcome)
    wait_until(lambda: controller.step(study) or store.meta(study)["status"] != "running", 30, "the study to end")
    for field in clean_redis.hkeys(keys.study_maps(study)):  # as a bomb recorded by an older version would lie
        clean_redis.hset(keys.study_maps(study), field, _bomb())
    cid = httpx.get(f"{url}/studies/{study}/generations/0").json()["members"][0]["candidate"]
    for path in (f"/candidates/{cid}/map.png", f"/candidates/{cid}/map.pgm"):
        answer = httpx.get(f"{url}/studies/{study}{path}", timeout=60)
        assert answer.status_code == 409 and "inflates beyond" in answer.json()["detail"], path
    assert httpx.get(f"{url}/studies/{study}/plots/maps.png", timeout=60).status_code == 200
