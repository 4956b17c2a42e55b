"""Noise-aware evaluation: one job runs its candidate k times with derived seeds and reports their aggregate.

Setup 3's runs are noisy (the thesis: CV of n_c 0.47 over three default runs), so one run per candidate ranks
partly on luck. With `repeats: k` a job runs k mapping runs — the first with the request's seed, so k = 1 is
exactly one ordinary run, the others with seeds derived from it — and returns each objective's aggregate (what
the GA ranks on: the study's `aggregate`, the mean by default) with the sample standard deviation beside it, so
readers can tell a real difference from noise.
One job, not k: a lost worker retries the whole evaluation, and the attempt accounting stays per candidate.
"""

from __future__ import annotations

from statistics import fmean, stdev

from ga.aggregate import Aggregate
from ga.seeds import repeat_seed
from worker.protocol import EvaluationJob, EvaluationOutcome
from worker.runners import Runner


def run_repeated(runner: Runner, job: EvaluationJob) -> EvaluationOutcome:
    """`job.repeats` runs of one candidate, combined; the first failure fails the evaluation, with its reason."""
    outcomes = []
    for repeat in range(job.repeats):
        request = job.request.model_copy(update={"seed": repeat_seed(job.request.seed, repeat)})
        outcome = runner.run(job.model_copy(update={"request": request}))
        if outcome.error is not None or outcome.objectives is None:
            reason = outcome.error or "no objectives returned"
            return outcome.model_copy(update={"error": f"repeat {repeat + 1} of {job.repeats}: {reason}"})
        outcomes.append(outcome)
    return _combined(outcomes, job.aggregate)


def _combined(outcomes: list[EvaluationOutcome], aggregate: Aggregate) -> EvaluationOutcome:
    """Objectives and truth measures combined by `aggregate`, numeric metrics and ground truth averaged over the
    runs; the first run's map and stats."""
    first = outcomes[0]
    names = list(first.objectives or {})
    runs = [o.objectives or {} for o in outcomes]
    std = {n: stdev(r[n] for r in runs) if len(runs) > 1 else 0.0 for n in names}
    metrics = {**_numeric_mean([o.metrics for o in outcomes]), "repeats": len(outcomes), "objectives_std": std}
    return first.model_copy(
        update={
            "objectives": aggregate.of_runs(runs),
            "metrics": {**first.metrics, **metrics, "objectives_runs": runs},
            "ground_truth": {**first.ground_truth, **_numeric_mean([o.ground_truth for o in outcomes])},
            "measures": aggregate.of_runs([o.measures for o in outcomes]),
        }
    )


def _numeric_mean(dicts: list[dict]) -> dict[str, float]:
    """The mean of every number all the dicts have (bools and nested values stay the first run's)."""
    keys = [k for k, v in dicts[0].items() if isinstance(v, int | float) and not isinstance(v, bool)]
    return {k: fmean(d[k] for d in dicts) for k in keys if all(isinstance(d.get(k), int | float) for d in dicts)}
