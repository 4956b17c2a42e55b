"""Noise-aware evaluation (worker.repeats): k runs with derived seeds, ranked on their mean, std beside it."""

from __future__ import annotations

from statistics import fmean, stdev

from ga import Aggregate, EvaluationRequest
from ga.seeds import repeat_seed
from worker.protocol import EvaluationJob, EvaluationOutcome, RunnerChoice
from worker.repeats import run_repeated


class SeedEcho:
    """A runner whose objectives are its seed: which seeds ran, and how they were averaged, is visible."""

    def __init__(self, fail_on: int | None = None) -> None:
        self.seeds: list[int] = []
        self.fail_on = fail_on

    def run(self, job: EvaluationJob) -> EvaluationOutcome:
        self.seeds.append(job.request.seed)
        if len(self.seeds) == self.fail_on:
            return EvaluationOutcome(error="the robot fell over")
        seed = float(job.request.seed % 1000)
        return EvaluationOutcome(
            objectives={"n_c": seed, "n_e": 2 * seed},
            metrics={"coverage_m2": seed / 10, "n_c": seed, "resolution_m": 0.05, "closed": True},
            ground_truth={"ate_m": seed / 1000},
            measures={"ate": seed / 1000, "broken_runs": float(seed > 500)},
            map_pgm_zlib=f"map of {seed}",
        )


def _job(repeats: int, seed: int = 1234, aggregate: Aggregate | None = None) -> EvaluationJob:
    request = EvaluationRequest(candidate=3, generation=2, attempt=0, seed=seed, params={"Vis/MinInliers": 15})
    return EvaluationJob(
        study="s",
        job_id="s-g2-c3-a0",
        request=request,
        setup=3,
        runner=RunnerChoice(),
        repeats=repeats,
        aggregate=aggregate or Aggregate(),
    )


def test_k_runs_with_derived_seeds_are_averaged_and_their_spread_kept():
    runner = SeedEcho()
    outcome = run_repeated(runner, _job(3))
    assert runner.seeds == [1234, repeat_seed(1234, 1), repeat_seed(1234, 2)] and len(set(runner.seeds)) == 3
    n_c = [s % 1000 for s in runner.seeds]
    assert outcome.objectives == {"n_c": fmean(n_c), "n_e": fmean(2 * v for v in n_c)}
    assert outcome.metrics["objectives_std"]["n_c"] == stdev(n_c) and outcome.metrics["repeats"] == 3
    assert outcome.metrics["coverage_m2"] == fmean(v / 10 for v in n_c)  # what a constraint bounds: the mean too
    assert outcome.metrics["closed"] is True and outcome.ground_truth["ate_m"] == fmean(v / 1000 for v in n_c)
    assert outcome.map_pgm_zlib == f"map of {float(n_c[0])}"  # the first run's map
    assert run_repeated(SeedEcho(), _job(3)).model_dump() == outcome.model_dump()  # derived seeds are fixed


def test_the_studys_aggregate_combines_the_repeats_and_a_rate_stays_a_mean():
    runner = SeedEcho()
    outcome = run_repeated(runner, _job(4, aggregate=Aggregate(how="worst")))
    n_c = [s % 1000 for s in runner.seeds]
    assert outcome.objectives == {"n_c": max(n_c), "n_e": 2 * max(n_c)}
    assert outcome.measures == {"ate": max(n_c) / 1000, "broken_runs": fmean(float(v > 500) for v in n_c)}


def test_one_failed_run_fails_the_evaluation_with_its_reason():
    runner = SeedEcho(fail_on=2)
    outcome = run_repeated(runner, _job(3))
    assert outcome.error == "repeat 2 of 3: the robot fell over" and len(runner.seeds) == 2


def test_repeat_zero_is_the_requests_own_seed():
    assert repeat_seed(99, 0) == 99 and repeat_seed(99, 1) != repeat_seed(99, 2) != 99
