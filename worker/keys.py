"""Every Redis key and queue name mogaslam uses, in one place (rq's own keys aside).

The controller owns the study keys; rq job hashes are transient (their TTLs expire), so nothing the study
needs lives only there. A worker writes only under its own name — the Valkey user it connects as
(worker.identity) — the jobs it took, their liveness beats and their members' outcomes, plus the shared wake
list. The stack's ACL lets each user write its own namespace alone, so a key's place says who wrote it
(api.custody), and no worker can write for another.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from redis.client import Pipeline

PREFIX = "mogaslam"

STUDIES = f"{PREFIX}:studies"
"""Sorted set: study id → creation time."""


def study_meta(study: str) -> str:
    """Hash: spec, status, timestamps, version of the study's state."""
    return f"{PREFIX}:study:{study}:meta"


def study_state(study: str) -> str:
    """String: the engine's compact StudyState as JSON (current generation's pool only)."""
    return f"{PREFIX}:study:{study}:state"


def study_candidates(study: str) -> str:
    """Hash: candidate id → Candidate JSON, every candidate ever bred."""
    return f"{PREFIX}:study:{study}:candidates"


def study_evaluations(study: str) -> str:
    """Hash: evaluation key (g{gen}-c{cid}-a{attempt}) → the recorded evaluation with its run summary."""
    return f"{PREFIX}:study:{study}:evaluations"


def study_baseline(study: str) -> str:
    """Hash: evaluation key → the recorded evaluation of the parameter space's defaults (outside the GA)."""
    return f"{PREFIX}:study:{study}:baseline"


def study_failures(study: str) -> str:
    """Hash: evaluation key → a failed attempt's record (GA and baseline), so failures are listed without reading
    every evaluation."""
    return f"{PREFIX}:study:{study}:failures"


def study_maps(study: str) -> str:
    """Hash: evaluation key → the map's PGM, zlib-compressed and base64-encoded."""
    return f"{PREFIX}:study:{study}:maps"


def study_generation(study: str, generation: int) -> str:
    """String: a finished generation's GenerationRecord JSON, written once."""
    return f"{PREFIX}:study:{study}:generation:{generation}"


def study_inflight(study: str) -> str:
    """Hash: rq job id → evaluation request JSON, for jobs enqueued and not yet recorded."""
    return f"{PREFIX}:study:{study}:inflight"


def study_lease(study: str) -> str:
    """String with a TTL: which controller process drives the study."""
    return f"{PREFIX}:study:{study}:lease"


WAKE = f"{PREFIX}:wake"
"""List: a job pushes a token after posting its outcome, and the API after creating or cancelling a study, so a
controller wakes at once instead of at its next interval."""

WAKE_TOKENS_KEPT = 64


def wake(pipe: Pipeline) -> None:
    """Queue a wake-up for the controllers on a pipeline (the list is trimmed: nobody may be listening)."""
    pipe.lpush(WAKE, 1)
    pipe.ltrim(WAKE, 0, WAKE_TOKENS_KEPT - 1)


OUTCOME_TTL_S = 7 * 86_400


def worker_namespace(user: str) -> str:
    """The prefix of every key the Valkey user `user` may write (its ACL's key pattern is this and `*`)."""
    return f"{PREFIX}:w:{user}:"


TAKEN_KEPT = 512
"""Job ids a worker's taken list keeps (the newest): far more than a worker has in flight at once."""


def worker_taken(user: str) -> str:
    """List: the rq jobs `user` took, each moved here from its queue in one atomic LMOVE (worker.rqworker), so the
    controller finds a job's holder by its place and nobody can take a job in another's name."""
    return f"{worker_namespace(user)}taken"


def job_outcome(user: str, job_id: str) -> str:
    """String: a finished member's EvaluationOutcome JSON, posted by the worker `user` that holds its batch, for
    the controller to collect (rq keeps no result: result_ttl 0). Kept OUTCOME_TTL_S, so a controller that was
    down for days still finds it."""
    return f"{worker_namespace(user)}outcome:{job_id}"


BEAT_TTL_S = 6
"""A job whose beat is missing for this long is declared lost by the controller (worker SIGKILLed, partitioned)."""


def job_beat(user: str, job_id: str) -> str:
    """String with a short TTL, refreshed by the job's holder `user` while it runs: its absence means the worker
    died."""
    return f"{worker_namespace(user)}beat:{job_id}"


SEAL_KEY = f"{PREFIX}:seal-key"
"""String: the controllers' secret that seals each job they enqueue (api.seal); no worker user may read it."""


def queue_name(runner: str) -> str:
    """The rq queue of a runner: only workers offering the runner listen on it."""
    return f"{PREFIX}-{runner}"


VALIDATIONS_RUNNING = f"{PREFIX}:validations:running"
"""Set of "study/validation" members the controller drives (api.validation)."""


def study_validations(study: str) -> str:
    """Hash: validation number → its ValidationMeta JSON (the spec, the candidates it repeats, its status)."""
    return f"{PREFIX}:study:{study}:validations"


def study_validation_inflight(study: str, validation: str) -> str:
    """Hash: run job id → InFlight JSON, the validation's runs enqueued and not yet recorded."""
    return f"{PREFIX}:study:{study}:validation:{validation}:inflight"


def study_validation_results(study: str, validation: str) -> str:
    """Hash: run job id → the recorded run (EvaluationRecord JSON)."""
    return f"{PREFIX}:study:{study}:validation:{validation}:results"


VERIFICATIONS_RUNNING = f"{PREFIX}:verifications:running"
"""Set of "study/verification" members the controller drives (api.verification)."""


def study_verifications(study: str) -> str:
    """Hash: verification number → its VerificationMeta JSON (what it compares, on which seeds and worlds)."""
    return f"{PREFIX}:study:{study}:verifications"


def study_verification_runs(study: str, verification: str) -> str:
    """Hash: run job id → the recorded run (EvaluationRecord JSON), one per attempt."""
    return f"{PREFIX}:study:{study}:verification:{verification}:runs"


def study_verification_inflight(study: str, verification: str) -> str:
    """Hash: run job id → InFlight JSON, the runs enqueued and not yet recorded."""
    return f"{PREFIX}:study:{study}:verification:{verification}:inflight"
