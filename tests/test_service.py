"""The service end to end: a real Valkey, real rq workers as processes, the API over HTTP."""

from __future__ import annotations

import contextlib
import os
import signal
import time
from pathlib import Path

import httpx
import pytest
import redis
from conftest import AUTH, finish, post, wait_until

from api.schemas import StudyCreate
from api.store import InFlight
from ga import Evaluation, run_to_end, start
from worker import keys
from worker.protocol import EvaluationJob, job_id
from worker.runners import SimulatorRunner


def spec(**overrides) -> dict:
    base = {
        "name": "test",
        "setup": 2,
        "ranking": "dr",
        "population": 4,
        "generations": 2,
        "seed": 3,
        "runner": {"name": "simulator", "simulator": {"world": "roboticslab", "odometry": "kobuki"}},
        "evaluation_timeout_s": 60,
        "retries": 2,
    }
    return {**base, **overrides}


def reference(body: dict):
    """The same study run by the ga engine in this process."""
    study = StudyCreate.model_validate(body)
    runner = SimulatorRunner()

    def evaluate(request):
        job = EvaluationJob(study="ref", job_id="ref", request=request, setup=study.setup, runner=study.runner)
        return Evaluation.success(request, runner.run(job).objectives)

    return run_to_end(start(study.moga_config()), evaluate)


def last_generation(url: str, study: str) -> dict:
    status = httpx.get(f"{url}/studies/{study}").json()
    return httpx.get(f"{url}/studies/{study}/generations/{status['generations_done'] - 1}").json()


def submit(url: str, body: dict) -> str:
    response = post(f"{url}/studies", json=body)
    assert response.status_code == 201, response.text
    return response.json()["id"]


def test_every_setup_and_ranking_runs_to_the_end_sharing_two_workers(processes):
    _, url = processes.api()
    processes.workers(2, url)
    studies = {
        (setup, ranking): submit(url, spec(setup=setup, ranking=ranking, name=f"s{setup}-{ranking}"))
        for setup in (1, 2, 3)
        for ranking in ("dc", "dr", "sf", "nsga2")
    }
    workers_seen = set()
    for (setup, ranking), study in studies.items():
        status = finish(url, study, timeout_s=180)
        assert status["status"] == "finished" and status["generations_done"] == 2, (setup, ranking)
        assert status["evaluations"]["done"] == status["evaluations"]["expected"]
        assert status["evaluations"]["failed"] == 0 and status["evaluations"]["running"] == 0
        record = last_generation(url, study)
        assert record["ranking"] == ranking and len(record["members"]) == 8
        assert record["fittest"] is not None and record["front"] and record["hypervolume"] is not None
        workers_seen |= {m["worker"] for m in record["members"]}
    assert len(workers_seen) == 2  # both workers took evaluations
    listed = httpx.get(f"{url}/studies").json()
    assert {s["id"] for s in listed} == set(studies.values())


@pytest.mark.parametrize("strategy", ["ga", "random", "tpe"])
def test_setup_2_reaches_the_same_final_population_as_the_engine_in_one_process(processes, strategy):
    _, url = processes.api()
    processes.workers(2, url)
    body = spec(setup=2, population=5, generations=3, seed=11, strategy=strategy)
    study = submit(url, body)
    finish(url, study)
    expected = reference(body)
    record = last_generation(url, study)
    survivors = [m["candidate"] for m in record["members"] if m["survived"]]
    assert survivors == expected.population
    by_id = {m.candidate: m for m in expected.history[-1].members}
    for member in record["members"]:
        assert member["objectives"] == by_id[member["candidate"]].objectives
    candidate = httpx.get(f"{url}/studies/{study}/candidates/{survivors[0]}").json()
    assert candidate["params"] == expected.candidates[survivors[0]].params
    pgm = httpx.get(f"{url}/studies/{study}/candidates/{survivors[0]}/map.pgm")
    png = httpx.get(f"{url}/studies/{study}/candidates/{survivors[0]}/map.png")
    assert pgm.content.startswith(b"P5") and png.content[:4] == b"\x89PNG"


def _children(pid: int) -> list[int]:
    found = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        with contextlib.suppress(OSError):
            found += [int(c) for c in (task / "children").read_text().split()]
    return found


def _rq_names(connection: redis.Redis, pid: int) -> set[bytes]:
    """The rq names the worker process `pid` has registered (a new one after each restart of its worker)."""
    workers = connection.smembers("rq:workers")
    return {k.removeprefix(b"rq:worker:") for k in workers if int(connection.hget(k, "pid") or 0) == pid}


def _kill_mid_job(connection: redis.Redis, worker: object, timeout_s: float = 60) -> None:
    """SIGKILL the worker and its work horse while one of its jobs is running (the job's beat key exists)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        names = _rq_names(connection, worker.pid)
        for beat in connection.scan_iter(keys.job_beat("default", "*")):
            job = beat.decode().removeprefix(keys.job_beat("default", ""))
            if connection.hget(f"rq:job:{job}", "worker_name") in names:
                horses = _children(worker.pid)
                os.kill(worker.pid, signal.SIGKILL)
                for horse in horses:
                    os.kill(horse, signal.SIGKILL)
                return
        time.sleep(0.002)
    raise TimeoutError("the worker never started a job")


@pytest.mark.parametrize("worker_class", ["simple", "fork"])
def test_a_worker_killed_mid_job_loses_nothing(processes, clean_redis, worker_class):
    _, url = processes.api()
    victim, _survivor = processes.workers(2, url, "--worker-class", worker_class)
    body = spec(setup=3, population=6, generations=3, seed=5, retries=2)
    study = submit(url, body)
    _kill_mid_job(clean_redis, victim)
    started = time.monotonic()
    status = finish(url, study, timeout_s=120)
    assert status["status"] == "finished"
    records = [httpx.get(f"{url}/studies/{study}/generations/{g}").json() for g in range(3)]
    # every pool member of every generation evaluated, and counted once
    assert all(r["failed"] == 0 and len(r["members"]) == 12 for r in records)
    assert status["evaluations"]["done"] == status["evaluations"]["expected"] == 2 * 6 * 3
    lost = [e for cid in range(-1, 60) for e in _evaluations(url, study, cid) if e["error"]]  # −1: the defaults
    assert lost and all("worker lost" in e["error"] for e in lost)
    assert time.monotonic() - started < 60  # recovery well inside the documented bound
    # and the result is the one the engine computes without any crash
    expected = reference(body)
    assert [m["candidate"] for m in records[-1]["members"] if m["survived"]] == expected.population


def _kill_mid_batch(connection: redis.Redis, worker: object, study: str, timeout_s: float = 120) -> tuple[list, list]:
    """SIGKILL the worker while it runs a batch some of whose members have posted their outcomes and some not:
    (the posted members' requests, the others')."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        names = _rq_names(connection, worker.pid)
        inflight = [InFlight.model_validate_json(v) for v in connection.hvals(f"mogaslam:study:{study}:inflight")]
        for batch in {e.job for e in inflight if e.job and "-b" in e.job}:
            if connection.hget(f"rq:job:{batch}", "worker_name") not in names:
                continue
            members = [e.request for e in inflight if e.job == batch]
            posted = [r for r in members if connection.exists(keys.job_outcome("default", job_id(study, r)))]
            if 0 < len(posted) < len(members) and connection.exists(keys.job_beat("default", batch)):
                os.kill(worker.pid, signal.SIGKILL)
                return posted, [r for r in members if r not in posted]
        time.sleep(0.002)
    raise TimeoutError("the worker never ran a batch")


def test_a_worker_killed_mid_batch_keeps_what_its_members_posted(processes, clean_redis):
    _, url = processes.api(MOGASLAM_BATCH_TARGET_S="60")  # batches however slow the shared machine runs
    victim, _survivor = processes.workers(2, url)
    body = spec(setup=3, population=12, generations=4, seed=6, retries=2)
    study = submit(url, body)
    posted, unposted = _kill_mid_batch(clean_redis, victim, study)
    status = finish(url, study, timeout_s=180)
    assert status["status"] == "finished"
    assert status["evaluations"]["done"] == status["evaluations"]["expected"] == 2 * 12 * 4
    for request in posted:  # finished before the kill: recorded once, from its first attempt
        tries = sorted(
            (e for e in _evaluations(url, study, request.candidate) if e["generation"] == request.generation),
            key=lambda e: e["attempt"],
        )
        assert [(e["attempt"], e["error"]) for e in tries] == [(0, None)]
    retried = 0
    for request in unposted:  # lost with its worker, then retried (alone) by the survivor
        tries = sorted(
            (e for e in _evaluations(url, study, request.candidate) if e["generation"] == request.generation),
            key=lambda e: e["attempt"],
        )
        if [(e["attempt"], e["error"]) for e in tries] == [(0, None)]:
            continue  # it posted in the instant between the look and the kill: kept, as the posted ones
        assert tries[0]["error"] and "worker lost" in tries[0]["error"], tries
        assert tries[-1]["error"] is None and tries[-1]["attempt"] > 0, tries
        retried += 1
    assert retried > 0  # the kill did lose members, and they were retried
    expected = reference(body)
    records = [httpx.get(f"{url}/studies/{study}/generations/{g}").json() for g in range(4)]
    assert [m["candidate"] for m in records[-1]["members"] if m["survived"]] == expected.population


def _evaluations(url: str, study: str, cid: int) -> list[dict]:
    response = httpx.get(f"{url}/studies/{study}/candidates/{cid}")
    return response.json()["evaluations"] if response.status_code == 200 else []


def test_the_api_killed_and_restarted_mid_study_completes_identically(processes):
    api, url = processes.api()
    processes.workers(2, url)
    body = spec(setup=3, population=5, generations=5, seed=9)
    study = submit(url, body)
    wait_until(lambda: httpx.get(f"{url}/studies/{study}").json()["generations_done"] >= 2, 60, "two generations")
    os.killpg(api.pid, signal.SIGKILL)
    api.wait()
    time.sleep(0.5)
    port = int(url.rsplit(":", 1)[1])
    _, url = processes.api(port)
    status = finish(url, study)
    assert status["status"] == "finished" and status["generations_done"] == 5
    assert status["evaluations"]["done"] == 2 * 5 * 5
    expected = reference(body)
    record = last_generation(url, study)
    assert [m["candidate"] for m in record["members"] if m["survived"]] == expected.population
    by_id = {m.candidate: m for m in expected.history[-1].members}
    assert all(m["objectives"] == by_id[m["candidate"]].objectives for m in record["members"])


def test_two_api_processes_never_advance_a_generation_twice(processes, clean_redis):
    _, url = processes.api()
    processes.api()  # a second controller on the same Redis
    processes.workers(2, url)
    study = submit(url, spec(setup=2, population=6, generations=4, seed=2))
    status = finish(url, study)
    assert status["evaluations"]["done"] == status["evaluations"]["expected"] == 12 + 6 * 3
    assert clean_redis.hlen(f"mogaslam:study:{study}:evaluations") == 30


def test_cancel_stops_a_study(processes):
    _, url = processes.api()
    processes.workers(1, url)
    study = submit(url, spec(setup=3, population=10, generations=50))
    response = post(f"{url}/studies/{study}/cancel")
    assert response.status_code == 202
    status = finish(url, study, timeout_s=30)
    assert status["status"] == "cancelled"
    assert post(f"{url}/studies/{study}/cancel").status_code == 409


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"population": 1}, "population"),
        ({"ranking": "best"}, "ranking"),
        ({"setup": 4}, "setup"),
        ({"objectives": ["n_c", "corners"]}, "objectives.1"),
        ({"surprise": 1}, "surprise"),
        ({"runner": {"name": "simulator", "simulator": {"world": "/etc/passwd"}}}, "runner.simulator.world"),
        ({"runner": {"name": "x; rm -rf /"}}, "runner.name"),
        ({"space": {"genes": [{"name": "a", "low": 0, "high": 1, "default": 2}]}}, "space"),
        ({"space": {"genes": [{"name": "-help", "low": 0, "high": 1, "default": 0}]}}, "space"),  # never an option
        ({"evaluation_timeout_s": -1}, "evaluation_timeout_s"),
    ],
)
def test_invalid_specs_get_a_422_naming_the_field(spec_checking_api, change, field):
    response = post(f"{spec_checking_api}/studies", json=spec(**change))
    assert response.status_code == 422
    assert response.headers["content-type"].startswith("application/problem+json")
    problem = response.json()
    assert any(e["field"].startswith(field) for e in problem["errors"]), problem
    assert "Traceback" not in response.text


def test_unknown_things_are_404_problems_and_the_schema_documents_status_codes(processes):
    _, url = processes.api()
    for path in ("/studies/nope", "/studies/nope/generations/0", "/studies/nope/candidates/1/map.png"):
        response = httpx.get(f"{url}{path}")
        assert response.status_code == 404 and response.json()["title"] == "Not found"
    schema = httpx.get(f"{url}/openapi.json").json()
    assert {"201", "422", "503"} <= set(schema["paths"]["/studies"]["post"]["responses"])
    assert {"200", "404"} <= set(schema["paths"]["/studies/{study}/generations/{generation}"]["get"]["responses"])
    assert httpx.get(f"{url}/workers").json() == []
    assert httpx.get(f"{url}/healthz").json()["status"] == "ok"


def test_a_finished_study_can_be_deleted_with_the_token_only(processes, clean_redis):
    _, url = processes.api()
    processes.workers(1, url)
    study = post(f"{url}/studies", json=spec(population=2, generations=1)).json()["id"]
    running = post(f"{url}/studies", json=spec(population=4, generations=50)).json()["id"]
    assert httpx.delete(f"{url}/studies/{running}", headers=AUTH).status_code == 409  # cancel first
    assert finish(url, study)["status"] == "finished"
    assert clean_redis.keys(f"mogaslam:study:{study}:*")
    assert httpx.delete(f"{url}/studies/{study}").status_code == 401  # anonymous: refused, nothing lost
    assert httpx.get(f"{url}/studies/{study}").status_code == 200
    assert httpx.delete(f"{url}/studies/{study}", headers=AUTH).status_code == 204
    assert httpx.get(f"{url}/studies/{study}").status_code == 404
    assert study not in [s["id"] for s in httpx.get(f"{url}/studies").json()]
    assert clean_redis.keys(f"mogaslam:study:{study}:*") == []
    assert httpx.delete(f"{url}/studies/{study}", headers=AUTH).status_code == 404
    assert httpx.get(f"{url}/studies/{running}").status_code == 200  # the other study is untouched


def test_a_coverage_constraint_reaches_the_engine_and_the_report(processes):
    _, url = processes.api()
    processes.workers(1, url)
    impossible = submit(url, spec(population=4, generations=2, min_coverage_m2=1e6))  # no map knows 1 km²
    assert finish(url, impossible)["status"] == "finished"
    for g in range(2):
        record = httpx.get(f"{url}/studies/{impossible}/generations/{g}").json()
        assert record["failed"] == 0 and record["infeasible"] == len(record["members"]) == 8
        violations = [m["violation"] for m in record["members"]]
        assert violations == sorted(violations) and all(0.99 < v < 1 for v in violations)  # least short first
    assert httpx.get(f"{url}/studies/{impossible}/generations").json()[-1]["infeasible"] == 8
    report = httpx.get(f"{url}/studies/{impossible}/report?format=md").text
    assert "at least 1e+06 m²; 8 member(s)" in report
    refused = post(f"{url}/studies", json=spec(min_coverage_m2=-1))
    assert refused.status_code == 422 and refused.json()["errors"][0]["field"] == "min_coverage_m2"


def test_repeats_rank_on_the_mean_and_show_the_spread(processes):
    _, url = processes.api()
    processes.workers(2, url)
    study = submit(url, spec(setup=3, population=4, generations=2, seed=6, repeats=2))
    assert finish(url, study, timeout_s=180)["status"] == "finished"
    record = httpx.get(f"{url}/studies/{study}/generations/1").json()
    assert all(set(m["objectives_std"]) >= {"n_c", "n_e", "eta"} for m in record["members"])
    evaluation = httpx.get(f"{url}/studies/{study}/candidates/{record['fittest']}").json()["evaluations"][-1]
    runs = evaluation["metrics"]["objectives_runs"]
    assert len(runs) == 2 and evaluation["objectives"]["n_c"] == (runs[0]["n_c"] + runs[1]["n_c"]) / 2
    report = httpx.get(f"{url}/studies/{study}/report?format=md").text
    assert "the mean of 2 runs" in report and " ± " in report


@pytest.mark.parametrize("elitist", [False, True], ids=["every-generation", "elitist"])
def test_a_racing_study_matches_the_engine_and_reports_the_runs_it_saved(processes, elitist):
    _, url = processes.api()
    processes.workers(2, url)
    racing = {"min_runs": 2, "max_runs": 4, "alpha": 0.1, "elitist": elitist}
    body = spec(setup=3, population=4, generations=2, seed=2, racing=racing, aggregate={"how": "worst"})
    study = submit(url, body)
    status = finish(url, study, timeout_s=240)
    expected = reference(body)
    assert status["status"] == "finished" and status["evaluations"]["failed"] == 0
    assert status["evaluations"]["done"] == sum(g.runs for g in expected.history) < 2 * 8 * 4
    record, engine = last_generation(url, study), expected.history[-1]
    assert [m["candidate"] for m in record["members"] if m["survived"]] == expected.population
    assert (record["runs"], record["eliminated"], record["runs_saved"]) == (
        engine.runs, engine.eliminated, engine.runs_saved,
    )  # fmt: skip
    by_id = {m.candidate: m for m in engine.members}
    for member in record["members"]:
        mine = by_id[member["candidate"]]
        assert (member["objectives"], member["runs"], member["eliminated_by"]) == (
            mine.objectives, mine.runs, mine.eliminated_by,
        )  # fmt: skip
    raced = next(m for m in record["members"] if m["runs"] == 4)
    evaluations = httpx.get(f"{url}/studies/{study}/candidates/{raced['candidate']}").json()["evaluations"]
    last = [e for e in evaluations if elitist or e["generation"] == record["generation"]]  # elitist: runs kept
    assert [e["run"] for e in last] == [0, 1, 2, 3] and len({e["seed"] for e in last}) == 4
    assert raced["objectives"]["n_c"] == max(e["objectives"]["n_c"] for e in last)  # aggregate: worst
    report = httpx.get(f"{url}/studies/{study}/report?format=md").text
    assert "Racing: every member ran 2 times" in report and "ranked on the worst of its runs" in report
    assert ("keeping its runs" in report) is elitist


def test_a_coverage_share_of_the_default_is_bound_once_the_baseline_is_in(processes, clean_redis):
    from api.store import EvaluationRecord
    from ga import StudyState
    from worker import keys

    _, url = processes.api()
    processes.workers(2, url)
    study = submit(url, spec(population=4, generations=2, min_coverage_fraction=0.97))
    assert finish(url, study)["status"] == "finished"
    (baseline,) = [EvaluationRecord.model_validate_json(v) for v in clean_redis.hvals(keys.study_baseline(study))]
    records = [EvaluationRecord.model_validate_json(v) for v in clean_redis.hvals(keys.study_evaluations(study))]
    assert min(r.recorded_at for r in records) >= baseline.recorded_at  # generation 0 waited for the defaults
    (bound,) = StudyState.model_validate_json(clean_redis.get(keys.study_state(study))).config.constraints
    assert bound.min == pytest.approx(0.97 * baseline.outcome.metrics["coverage_m2"])
    # setup 2 evaluates each candidate once: its one map decides its feasibility in every generation
    coverage = {r.evaluation.candidate: r.outcome.metrics["coverage_m2"] for r in records if r.evaluation.ok}
    for g in range(2):
        for member in httpx.get(f"{url}/studies/{study}/generations/{g}").json()["members"]:
            own = coverage[member["candidate"]]
            assert member["violation"] == pytest.approx(max(0.0, (bound.min - own) / bound.min))
    report = httpx.get(f"{url}/studies/{study}/report?format=md").text
    assert f"at least {bound.min:.3g} m² (97% of the default run's coverage)" in report
    both = post(f"{url}/studies", json=spec(min_coverage_m2=10, min_coverage_fraction=0.5))
    assert both.status_code == 422 and "not both" in both.text
