"""How many candidates one rq job evaluates: sized from measured evaluation times, shrinking as a generation's
work runs out.

rq costs a worker ~10 ms between two jobs on a loaded 2-core machine (some 55 Valkey commands: registries,
heartbeats, status) and the controller spends a step (tell, a commit) per finished job, which is most of the
service's overhead when a simulated run takes a tenth of a second. A job of several quick candidates spreads
both; a job of one slow candidate (a real RTAB-Map run, a robot) changes nothing. Large batches at a
generation's end would leave workers idle at its barrier, so sizes follow guided self-scheduling: never more than
the unassigned work divided among the workers. Measured (population 50, setup 3, 2 workers, 0.1 s runs):
dividing among twice the workers and a 1 s target made 132 jobs for 600 runs, whose gaps took 1.9 % of the
workers' time; among the workers with a 2 s target, 78 jobs and 1.1 %, with the same idle time at the
generations' barriers (0.6 %).

Batching never changes a result: each candidate keeps its own request, seed, outcome and attempt. A retry
(attempt > 0) runs alone, so a candidate that hangs or crashes its worker cannot take innocent ones down twice.
"""

from __future__ import annotations

import math
import statistics
from collections import deque

from ga import EvaluationRequest
from worker.protocol import MAX_BATCH, batch_job_id

DURATIONS_KEPT = 32


class EvaluationTimes:
    """The latest successful evaluations' durations of one study (the controller keeps one per study; after a
    restart it measures again, batches of one meanwhile)."""

    def __init__(self) -> None:
        self._seconds: deque[float] = deque(maxlen=DURATIONS_KEPT)

    def add(self, seconds: float) -> None:
        if seconds > 0:
            self._seconds.append(seconds)

    def median_s(self) -> float | None:
        return statistics.median(self._seconds) if self._seconds else None


def size_by_time(median_s: float | None, target_s: float) -> int:
    """Candidates per job from the median evaluation time and the time a job should carry (Settings'
    batch_target_s, 2 s: rq's gap between jobs, ~10 ms, and one controller step become < 1 % of it), at most
    MAX_BATCH: 1 until something is measured."""
    if median_s is None:
        return 1
    return max(1, min(MAX_BATCH, math.floor(target_s / median_s)))


def plan(requests: dict[str, EvaluationRequest], largest: int, workers: int) -> dict[str, str]:
    """Member job id → its batch's rq job id, for requests in the order given (the queue keeps it).

    Batch sizes fall from `largest` as the unassigned requests run out (guided self-scheduling), so the
    generation's last jobs are single candidates and workers finish it together; retries run alone."""
    batch_of: dict[str, str] = {}
    first_tries = [j for j, r in requests.items() if r.attempt == 0]
    for jid in requests:
        if requests[jid].attempt > 0:
            batch_of[jid] = jid
    start = 0
    while start < len(first_tries):
        unassigned = len(first_tries) - start
        size = max(1, min(largest, unassigned // max(workers, 1)))
        members = first_tries[start : start + size]
        for jid in members:
            batch_of[jid] = batch_job_id(members)
        start += size
    return batch_of


def batches(batch_of: dict[str, str]) -> dict[str, list[str]]:
    """rq job id → its members' ids, in order."""
    grouped: dict[str, list[str]] = {}
    for member, batch in batch_of.items():
        grouped.setdefault(batch, []).append(member)
    return grouped
