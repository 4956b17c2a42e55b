"""Parameters that beat the defaults, shown on runs the search never saw: truth objectives, paired seeds within a
generation, held-out verification seeds, and the verdict's statistics (a real Valkey, real workers and API)."""

from __future__ import annotations

import httpx
import pytest
from conftest import API_TOKEN, finish, post, post_as_worker, wait_until
from rq import Queue
from rq.serializers import JSONSerializer

from api.baseline import BASELINE_CANDIDATE
from api.comparison import compare_paired, compare_unpaired
from api.controller import Controller
from api.schemas import StudyCreate, TruthMeasure
from api.settings import Settings
from api.store import StudyStore
from api.verification import VerificationStore
from ga import Evaluation, MogaConfig, ParameterSpace, ask, start, tell
from ga.seeds import held_out_seeds
from mogaslam.cli import main
from slam_runner.truth.measures import TRUTH_MEASURES
from worker import keys
from worker.protocol import EvaluationBatch, EvaluationOutcome


def _queued_seeds(connection, runner: str = "simulator") -> dict[int, int]:
    """candidate → seed of every evaluation waiting in the runner's queue (read from the jobs' payloads)."""
    queue = Queue(keys.queue_name(runner), connection=connection, serializer=JSONSerializer)
    seeds = {}
    for job in queue.get_jobs():
        for member in EvaluationBatch.model_validate(job.args[0]).members:
            seeds[member.request.candidate] = member.request.seed
    return seeds


def _post_outcomes(connection, study: str) -> None:
    """Every in-flight member's outcome, as a worker posts it (so the controller can advance the generation)."""
    outcome = EvaluationOutcome(objectives={"n_c": 40.0, "n_e": 20.0, "eta": 0.2}, measures={"ate": 0.02})
    for member in connection.hkeys(keys.study_inflight(study)):
        post_as_worker(connection, member.decode(), outcome)


def test_a_paired_generations_jobs_share_one_seed_and_the_next_generation_gets_another(clean_redis):
    store = StudyStore(clean_redis)
    study = store.create(StudyCreate(name="paired", population=2, generations=3, setup=3))
    controller = Controller(clean_redis, Settings(controller=False))
    controller.step(study)
    first = _queued_seeds(clean_redis)
    assert len(first) == 5 and BASELINE_CANDIDATE in first  # 2 parents, 2 children, and the defaults' baseline
    assert len(set(first.values())) == 1  # everyone of generation 0, the baseline too, on one seed

    clean_redis.delete(Queue(keys.queue_name("simulator"), connection=clean_redis).key)
    _post_outcomes(clean_redis, study)
    controller.step(study)
    assert store.state(study).generation == 1
    second = _queued_seeds(clean_redis)
    assert len(second) == 4 and len(set(second.values())) == 1
    assert set(second.values()).isdisjoint(first.values())  # new noise for the new generation


def test_an_unpaired_study_keeps_a_seed_per_candidate(clean_redis):
    store = StudyStore(clean_redis)
    study = store.create(StudyCreate(name="thesis", population=2, generations=2, setup=3, paired=False))
    Controller(clean_redis, Settings(controller=False)).step(study)
    seeds = _queued_seeds(clean_redis)
    assert len(seeds) == 5 and len(set(seeds.values())) == 5


def test_a_truth_objective_joins_the_objectives_from_the_runs_measures():
    config = MogaConfig(space=ParameterSpace.preset("rtabmap"), objectives=["ate", "n_c"], population_size=2, seed=1)
    state = start(config)
    requests = ask(state)
    results = [
        Evaluation.success(r, {"n_c": 30.0 + r.candidate}, measures={"ate": 0.01 * (r.candidate + 1)}) for r in requests
    ]
    state = tell(state, results)
    ranked = state.history[0]
    assert {m.candidate: m.objectives["ate"] for m in ranked.members} == {i: 0.01 * (i + 1) for i in range(4)}
    missing = tell(start(config), [Evaluation.success(r, {"n_c": 30.0}) for r in ask(start(config))])
    assert all("missing objectives ['ate']" in e.error for es in missing.evaluations.values() for e in es)


def test_the_schemas_truth_measures_are_slam_runners():
    assert set(TruthMeasure.__args__) == set(TRUTH_MEASURES)


@pytest.mark.parametrize(
    ("change", "field", "says"),
    [
        ({"objectives": ["ate", "n_c"], "runner": {"name": "my_robot"}}, "objectives", "needs a run that knows"),
        ({"constraints": [{"measure": "wrong_closures", "max": 0}], "runner": {"name": "x"}}, "constraints", "truth"),
        ({"objectives": ["source_error"]}, "objectives", "world 'roboticslab' has none"),
        ({"constraints": [{"measure": "ate"}]}, "constraints.0", "needs a min or a max"),
        ({"constraints": [{"measure": "volume", "max": 1}]}, "constraints.0.measure", "should be 'n_c'"),
    ],
)
def test_a_measure_the_runner_cannot_give_is_a_422_naming_the_field(spec_checking_api, change, field, says):
    response = post(f"{spec_checking_api}/studies", json={"name": "x", **change})
    assert response.status_code == 422, response.text
    errors = response.json()["errors"]
    assert any(e["field"] == field and says in e["message"] for e in errors), errors


def test_held_out_seeds_skip_every_seed_the_study_used():
    natural = held_out_seeds(7, 1, 20, set())
    used = set(natural[:5]) | {natural[10]}
    drawn = held_out_seeds(7, 1, 20, used)
    assert len(drawn) == len(set(drawn)) == 20 and used.isdisjoint(drawn)
    assert held_out_seeds(7, 1, 20, used) == drawn  # a function of its inputs
    assert set(held_out_seeds(7, 2, 20, set())).isdisjoint(natural)  # the next verification draws anew


def test_the_verdict_needs_the_signed_rank_test_and_tells_the_direction():
    defaults = [0.02, 0.03, 0.025, 0.04, 0.022, 0.031, 0.027, 0.035, 0.029, 0.024]
    better = compare_paired("ate", [d * 0.5 for d in defaults], defaults)
    assert better.verdict == "better" and better.p_value < 0.01 and better.ci_high < 0
    worse = compare_paired("ate", [d * 1.5 for d in defaults], defaults)
    assert worse.verdict == "worse" and worse.ci_low > 0
    mixed = compare_paired("ate", [d + (0.001 if i % 2 else -0.001) for i, d in enumerate(defaults)], defaults)
    assert mixed.verdict == "not distinguishable from the defaults"
    tied = compare_paired("wrong_closures", [0.0] * 10, [0.0] * 10)
    assert tied.p_value == 1.0 and tied.verdict == "not distinguishable from the defaults"
    few = compare_paired("ate", [0.01] * 4, [0.02] * 4)  # 4 pairs cannot reach p < 0.05 two-sided (min 0.125)
    assert few.verdict == "not distinguishable from the defaults"


def test_a_validation_says_whether_best_and_default_differ_by_more_than_their_noise():
    apart = compare_unpaired("n_c", [40.0, 41.0, 39.0, 40.5], [60.0, 61.0, 59.0, 62.0])
    assert apart.more_than_noise and apart.p_value < 0.001
    assert "more than noise" in apart.sentence("best", "default") and "-34%" in apart.sentence("best", "default")
    overlapping = compare_unpaired("n_c", [40.0, 55.0, 47.0], [45.0, 52.0, 41.0])
    assert not overlapping.more_than_noise and "within noise" in overlapping.sentence("best", "default")
    assert compare_unpaired("n_c", [40.0], [60.0]).p_value is None  # one run a side: no noise to compare with
    assert compare_unpaired("n_c", [3.0, 3.0], [3.0, 3.0]).p_value == 1.0


def test_a_running_study_is_not_verified_yet(processes):
    _, url = processes.api()  # no worker: the study stays running
    study = post(f"{url}/studies", json={"name": "running", "population": 2, "generations": 1}).json()["id"]
    refused = post(f"{url}/studies/{study}/verifications", json={})
    assert refused.status_code == 409 and "still running" in refused.json()["detail"]


def test_a_verification_runs_on_held_out_seeds_and_leads_the_report(processes, clean_redis, capsys):
    _, url = processes.api()
    processes.workers(2, url)
    spec = {
        "name": "verified",
        "population": 2,
        "generations": 1,
        "objectives": ["ate", "occupied_error"],
        "retries": 1,
    }
    spec |= {"runner": {"name": "simulator", "simulator": {"world": "roboticslab", "odometry": "kobuki"}}}
    study = post(f"{url}/studies", json=spec).json()["id"]
    finish(url, study)
    before = httpx.get(f"{url}/studies/{study}/report?format=md").text
    assert "**Not verified.**" in before

    created = post(f"{url}/studies/{study}/verifications", json={"seeds": 3})
    assert created.status_code == 202, created.text
    vid = created.json()["id"]
    final = wait_until(
        lambda: (v := httpx.get(f"{url}/studies/{study}/verifications/{vid}").json())["status"] == "finished" and v,
        180,
        "the verification to finish",
    )
    used = VerificationStore(clean_redis).used_seeds(study)
    recorded = {r.evaluation.seed for r in StudyStore(clean_redis).records(study).values()}
    assert recorded and recorded <= used and used.isdisjoint(final["seeds"])
    assert final["runs_done"] == final["runs_total"] == 6
    assert {(r["seed"], r["role"]) for r in final["runs"]} == {
        (s, r) for s in final["seeds"] for r in ("candidate", "default")
    }
    verdict = final["verdicts"][0]
    assert verdict["pairs"] == 3 and [c["measure"] for c in verdict["comparisons"]][:2] == ["ate", "occupied_error"]
    assert all(c["verdict"] == "not distinguishable from the defaults" for c in verdict["comparisons"])  # n = 3

    report = httpx.get(f"{url}/studies/{study}/report?format=md").text
    lead = report.split("## Recommended parameters", 1)[1]
    assert lead.lstrip().startswith(f"**Verified** (verification {vid}") and "3 held-out seeds" in lead
    assert "Wilcoxon" in lead.split("| parameter |")[0]
    missing = post(f"{url}/studies/{study}/verifications", json={"candidate": 999})  # a valid body naming nothing
    assert missing.status_code == 404 and "has no candidate 999" in missing.json()["detail"]

    # a world no worker has: its runs fail with the reason, each tried retries + 1 times, and it gets no verdict;
    # the command line prints the failures and exits 1
    capsys.readouterr()
    cli = ["--api", url, "--token", API_TOKEN]
    assert main(["verify", study, "--seeds", "2", "--world", "nosuch", *cli]) == 1
    said = capsys.readouterr()
    assert "verdict: roboticslab, 2 held-out seeds" in said.out and "nosuch: no verdict" in said.out
    assert "failed: nosuch seed" in said.err
    second = str(int(vid) + 1)
    failed = httpx.get(f"{url}/studies/{study}/verifications/{second}").json()
    assert set(failed["seeds"]).isdisjoint(final["seeds"])  # verification 2 draws from its own stream
    here, nowhere = failed["verdicts"]
    assert (here["world"], here["pairs"]) == ("roboticslab", 2)
    assert (nowhere["world"], nowhere["pairs"], nowhere["failed_runs"]) == ("nosuch", 0, 4)
    lost = [r for r in failed["runs"] if r["world"] == "nosuch"]
    assert len(lost) == 4 and all(r["attempt"] == 1 and "nosuch" in r["error"] for r in lost)
    assert "no verdict" in nowhere["headline"]
    assert main(["validate", study, "--world", "nosuch", "--repeats", "1", "--wait", *cli]) == 1
    assert "failed: default #-1 run 1: " in capsys.readouterr().err
