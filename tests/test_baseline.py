"""min_coverage_fraction: the coverage bound taken from the defaults' run, or none when that run never succeeds."""

from __future__ import annotations

from api.baseline import baseline_request, bound_by_baseline
from api.report import Report, constraint_lines
from api.schemas import StudyCreate
from api.store import EvaluationRecord
from ga import Evaluation, start
from worker.protocol import EvaluationOutcome

SPEC = StudyCreate(name="t", setup=2, population=4, generations=2, retries=1, min_coverage_fraction=0.5)


def attempt(ok: bool, number: int, coverage_m2: float | None = 30.0) -> EvaluationRecord:
    request = baseline_request(SPEC, [False] * number, paired=True)
    assert request is not None
    if not ok:
        return EvaluationRecord(
            evaluation=Evaluation.failure(request, "crashed"), outcome=EvaluationOutcome(error="x"), recorded_at=1
        )
    metrics = {} if coverage_m2 is None else {"coverage_m2": coverage_m2}
    outcome = EvaluationOutcome(objectives={"n_c": 1, "n_e": 1, "eta": 0.1}, metrics=metrics)
    return EvaluationRecord(evaluation=Evaluation.success(request, outcome.objectives), outcome=outcome, recorded_at=1)


def test_the_ga_waits_for_the_baseline_then_carries_half_its_coverage():
    state = start(SPEC.moga_config())
    assert state.config.constraints == []
    assert bound_by_baseline(SPEC, state, [], baseline_request(SPEC, [], paired=True)) == (state, True)
    failed_once = [attempt(False, 0)]
    assert (
        bound_by_baseline(SPEC, state, failed_once, baseline_request(SPEC, [False], paired=True))[1] is True
    )  # a retry left
    bound, waiting = bound_by_baseline(SPEC, state, [*failed_once, attempt(True, 1)], None)
    assert not waiting and [(c.measure, c.min) for c in bound.config.constraints] == [("coverage_m2", 15.0)]
    assert bound_by_baseline(SPEC, bound, [], None) == (bound, False)  # resolved once, kept


def test_a_baseline_that_never_succeeds_leaves_the_study_unconstrained_and_the_report_says_so():
    state = start(SPEC.moga_config())
    for tries in ([attempt(False, 0), attempt(False, 1)], [attempt(True, 0, coverage_m2=None)]):
        assert bound_by_baseline(SPEC, state, tries, None) == (state, False)
    report = Report.model_construct(min_coverage_m2=None, min_coverage_fraction=0.5)
    assert "Constraint not applied: min_coverage_fraction 0.5" in "".join(constraint_lines(report))
