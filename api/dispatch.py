"""What validations and verifications ask of the controller, typed: a lease per run set, the outcomes of its
runs, enqueueing the runs it still needs, discarding what recorded runs left behind. The controller implements
it; api.validation and api.verification depend on this seam only, never on the controller."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple, Protocol

from rq.job import Job

from api.schemas import StudyCreate
from api.store import EvaluationRecord, InFlight


@dataclass
class Collected:
    records: dict[str, EvaluationRecord] = field(default_factory=dict)
    maps: dict[str, str] = field(default_factory=dict)
    done_jobs: list[str] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)
    leftovers: list[Job] = field(default_factory=list)
    """rq jobs that ended early (failed, lost, contested): deleted once their members are recorded."""
    job_holders: dict[str, str] = field(default_factory=dict)
    """rq job id → the Valkey user that holds it (api.custody), for the jobs one worker holds."""
    held_by: dict[str, str] = field(default_factory=dict)
    """Member id → the Valkey user holding its job: where its outcome is posted."""
    stale_keys: list[str] = field(default_factory=list)
    """Outcome and beat keys nobody will read (those of a contested batch's claimants): deleted with the rest."""


class Settling(NamedTuple):
    """How a member of a batch that ended settles: its posted outcome if it has one (and may be read), else
    `reason` as its failure; neither: it is missing (enqueued again)."""

    member: str
    reason: str | None
    worker: str = ""
    read_outcome: bool = True


class Dispatcher(Protocol):
    def hold_lease(self, study: str) -> bool:
        """Take or keep the lease on `study` (a study id or a run set's name): only its holder drives it."""

    def collect(
        self, scope: str, runner: str, inflight: dict[str, InFlight], objectives: tuple[str, ...] = ()
    ) -> Collected:
        """The outcomes posted for `inflight` runs, recorded; the runs that were lost; the rq jobs left over."""

    def enqueue(self, study: str, spec: StudyCreate, entries: dict[str, InFlight], maybe_enqueued: set[str]) -> None:
        """Enqueue `entries` for `spec`'s runner (those in `maybe_enqueued` only if rq does not have them)."""

    def discard(self, job_ids: list[str], collected: Collected) -> None:
        """Drop recorded runs' outcomes and the beats and rq jobs of batches that failed or were lost."""
