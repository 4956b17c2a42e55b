"""What validations and verifications ask of the controller, typed: a lease per run set, the outcomes of its
runs, enqueueing the runs it still needs, discarding what recorded runs left behind. The controller implements
it; api.validation and api.verification depend on this seam only, never on the controller."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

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
    """rq jobs that ended early (failed, lost): deleted once their members are recorded."""


class Dispatcher(Protocol):
    def hold_lease(self, study: str) -> bool:
        """Take or keep the lease on `study` (a study id or a run set's name): only its holder drives it."""

    def collect(
        self, scope: str, runner: str, inflight: dict[str, InFlight], objectives: tuple[str, ...] = ()
    ) -> Collected:
        """The outcomes posted for `inflight` runs, recorded; the runs that were lost; the rq jobs left over."""

    def enqueue(self, study: str, spec: StudyCreate, entries: dict[str, InFlight], maybe_enqueued: set[str]) -> None:
        """Enqueue `entries` for `spec`'s runner (those in `maybe_enqueued` only if rq does not have them)."""

    def discard(self, job_ids: list[str], leftovers: list[Job]) -> None:
        """Drop recorded runs' outcomes and the beats and rq jobs of batches that failed or were lost."""
