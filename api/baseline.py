"""The baseline: one evaluation of the parameter space's defaults per study, outside the GA.

The thesis's result tables compare the best and worst candidates with the default parameters (Tables 13–21,
23); the controller evaluates the defaults once, alongside generation 0, with the study's runner and setup.
"""

from __future__ import annotations

from api.schemas import StudyCreate
from ga import EvaluationRequest, evaluation_seed

BASELINE_CANDIDATE = -1
"""The candidate id the defaults' evaluation carries (the GA's ids start at 0)."""
_SEED_KEY = 2**31 - 1


def baseline_request(spec: StudyCreate, attempts: list[bool]) -> EvaluationRequest | None:
    """The next attempt at evaluating the defaults, given the outcomes so far (True = success), or None."""
    if any(attempts) or len(attempts) > spec.retries:
        return None
    return EvaluationRequest(
        candidate=BASELINE_CANDIDATE,
        generation=0,
        attempt=len(attempts),
        seed=evaluation_seed(spec.seed, 0, _SEED_KEY),
        params=spec.parameter_space().defaults(),
    )
