"""Batch sizes: from measured evaluation times, shrinking to single candidates at a generation's end."""

from __future__ import annotations

from api import batching
from api.store import InFlight
from ga import EvaluationRequest
from worker.protocol import MAX_BATCH


def _requests(n: int, attempt: int = 0, first: int = 0) -> dict[str, EvaluationRequest]:
    return {
        f"s-g0-c{c}-a{attempt}": EvaluationRequest(candidate=c, generation=0, attempt=attempt, seed=c, params={})
        for c in range(first, first + n)
    }


def test_a_batch_is_sized_from_the_median_evaluation_time():
    assert batching.size_by_time(None, 1.0) == 1  # nothing measured yet (a fresh controller): one per job
    assert batching.size_by_time(0.24, 1.0) == 4
    assert batching.size_by_time(0.001, 1.0) == MAX_BATCH
    assert batching.size_by_time(5.0, 1.0) == 1  # a real RTAB-Map run or a robot: one per job, as before
    assert batching.size_by_time(0.24, 0.0) == 1  # batching switched off
    times = batching.EvaluationTimes()
    for seconds in (0.2, 0.3, 9.0, 0.25, 0.0):  # a zero (nothing ran) is not a measurement
        times.add(seconds)
    assert times.median_s() == 0.275


def test_batches_shrink_to_single_candidates_as_the_generation_runs_out():
    requests = _requests(50)
    batch_of = batching.plan(requests, largest=4, workers=2)
    groups = batching.batches(batch_of)
    sizes = [len(members) for members in groups.values()]
    assert sizes == sorted(sizes, reverse=True) and sizes[0] == 4 and sizes[-2:] == [1, 1]  # one each to end on
    assert [m for members in groups.values() for m in members] == list(requests)  # each once, in order
    for batch, members in groups.items():
        assert batch == (members[0] if len(members) == 1 else f"{members[0]}-b{len(members)}")
    assert len(groups) < len(requests) / 2


def test_a_generation_of_quick_runs_takes_few_jobs():
    """Setup 3, population 50 on 2 workers, 0.09 s runs: rq's ~10 ms between jobs is paid 13 times, not 100."""
    groups = batching.batches(batching.plan(_requests(100), batching.size_by_time(0.09, 1.0), workers=2))
    assert [len(m) for m in groups.values()] == [11] * 8 + [6, 3, 1, 1, 1]


def test_retries_run_alone_and_nothing_measured_means_one_per_job():
    requests = {**_requests(6), **_requests(3, attempt=1, first=6)}
    batch_of = batching.plan(requests, largest=8, workers=1)
    assert all(batch_of[j] == j for j, r in requests.items() if r.attempt == 1)
    assert list(batching.batches(batch_of))[:3] == [j for j, r in requests.items() if r.attempt == 1]  # first
    assert all(batch == member for member, batch in batching.plan(_requests(9), 1, 2).items())


def test_an_in_flight_entry_from_before_batches_is_a_job_of_one():
    request = EvaluationRequest(candidate=3, generation=1, attempt=0, seed=7, params={"Vis/MinInliers": 12})
    legacy = InFlight.model_validate_json(request.model_dump_json())
    assert legacy.request == request and legacy.last and legacy.job_of("s-g1-c3-a0") == "s-g1-c3-a0"
    entry = InFlight(request=request, job="s-g1-c2-a0-b2", last=True)
    assert InFlight.model_validate_json(entry.model_dump_json()) == entry
