"""The baseline: one evaluation of the parameter space's defaults per study, outside the GA.

The thesis's result tables compare the best and worst candidates with the default parameters (Tables 13–21,
23); the controller evaluates the defaults once, alongside generation 0, with the study's runner and setup — in
a paired study on generation 0's shared seed, so it meets the same noise as that generation's candidates.
"""

from __future__ import annotations

from api.schemas import StudyCreate
from api.store import EvaluationRecord
from ga import EvaluationRequest, StudyState, evaluation_seed, generation_seed
from ga.constraints import Constraint

BASELINE_CANDIDATE = -1
"""The candidate id the defaults' evaluation carries (the GA's ids start at 0)."""
_SEED_KEY = 2**31 - 1


def baseline_request(spec: StudyCreate, attempts: list[bool], paired: bool) -> EvaluationRequest | None:
    """The next attempt at evaluating the defaults, given the outcomes so far (True = success), or None. `paired`:
    the study's state says (a state saved before pairing existed is not)."""
    if any(attempts) or len(attempts) > spec.retries:
        return None
    return EvaluationRequest(
        candidate=BASELINE_CANDIDATE,
        generation=0,
        attempt=len(attempts),
        seed=generation_seed(spec.seed, 0) if paired else evaluation_seed(spec.seed, 0, _SEED_KEY),
        params=spec.parameter_space().defaults(),
    )


def bound_by_baseline(
    spec: StudyCreate, state: StudyState, records: list[EvaluationRecord], pending: EvaluationRequest | None
) -> tuple[StudyState, bool]:
    """`min_coverage_fraction` made absolute: (the state with its coverage constraint, whether the GA must wait).

    The bound is a share of the defaults' coverage, so no candidate can be ranked before the baseline is in:
    until it succeeds the GA waits (its generation 0 is not asked for); then the state carries
    `coverage_m2 ≥ fraction × baseline coverage` from that commit on (a restart reads it back). A baseline that
    failed for good, or measured no coverage, leaves the study unconstrained: nothing is assumed that was not
    measured, and the report says the constraint was not applied."""
    if spec.min_coverage_fraction is None or state.config.constraints:
        return state, False
    for record in records:
        coverage = record.outcome.metrics.get("coverage_m2") if record.evaluation.ok else None
        if isinstance(coverage, int | float) and coverage >= 0:
            bound = Constraint(measure="coverage_m2", min=spec.min_coverage_fraction * float(coverage))
            return state.model_copy(update={"config": state.config.model_copy(update={"constraints": [bound]})}), False
    return state, pending is not None
