"""End-to-end evaluations per second through the service against the same study in an in-process loop.

    python bench/service.py [--workers 1 2] [--population 50] [--generations 6]

Both sides run the same setup-3 study (every pool member evaluated every generation, the simulator on the
RoboticsLab with Kobuki odometry) with the same number of processes: the baseline is the ga engine driving a
multiprocessing pool, generation by generation; the service is the embedded stack (Valkey, API, controller,
rq workers) from submit to finish. Targets: the service reaches ≥ 95 % of the baseline's rate, and two
workers ≥ 1.9× one.

This machine's speed drifts by tens of per cent within minutes, so the runs go in-process 1, service 1,
in-process 2, service 2 and back again (`--rounds` times; every pair centred on the same moment, see
drift_cancelling_order) and each side's figures are the sum of its runs. Each side also
reports its utilisation — the evaluations' own run time over processes × wall time — which compares what the
two lose beside the runs (queueing, barriers, the controller) even when the machine's speed changed between them.
"""

from __future__ import annotations

import argparse
import itertools
import multiprocessing
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import httpx
import redis
from proc_cpu import cpu_by_role, service_share

from api.schemas import StudyCreate
from api.store import EvaluationRecord
from ga import Evaluation, EvaluationRequest, ask, start, tell
from mogaslam.embedded import Stack
from worker import keys
from worker.protocol import EvaluationJob
from worker.runners import SimulatorRunner

IN_PROCESS, SERVICE = "in-process pool", "service (rq + API)"

_runner: SimulatorRunner | None = None
_spec: StudyCreate | None = None


@dataclass
class Run:
    evaluations: int = 0
    seconds: float = 0.0
    busy_s: float = 0.0
    """The evaluations' own run time, summed (what the runner took, measured where it ran)."""
    cpu_s: dict[str, float] = field(default_factory=dict)
    idle_s: dict[str, float] = field(default_factory=dict)
    """The service's workers' time beside the runs, by where it fell (see idle_by_place)."""

    def __add__(self, other: Run) -> Run:
        return Run(
            self.evaluations + other.evaluations,
            self.seconds + other.seconds,
            self.busy_s + other.busy_s,
            _summed(self.cpu_s, other.cpu_s),
            _summed(self.idle_s, other.idle_s),
        )

    def rate(self) -> float:
        return self.evaluations / self.seconds

    def utilisation(self, processes: int) -> float:
        return self.busy_s / (self.seconds * processes)


def _summed(a: dict[str, float], b: dict[str, float]) -> dict[str, float]:
    return {key: a.get(key, 0.0) + b.get(key, 0.0) for key in {**a, **b}}


def _init(spec_json: str) -> None:
    global _runner, _spec
    from slam_runner.sensors.kernels import warm_up

    warm_up()
    _runner, _spec = SimulatorRunner(), StudyCreate.model_validate_json(spec_json)


def _evaluate(request: EvaluationRequest) -> tuple[Evaluation, float]:
    assert _runner is not None and _spec is not None
    job = EvaluationJob(study="bench", job_id="bench", request=request, setup=_spec.setup, runner=_spec.runner)
    started = time.perf_counter()
    objectives = _runner.run(job).objectives
    return Evaluation.success(request, objectives), time.perf_counter() - started


def in_process(spec: StudyCreate, workers: int) -> Run:
    with multiprocessing.get_context("fork").Pool(workers, _init, (spec.model_dump_json(),)) as pool:
        pool.map(_evaluate, ask(start(spec.moga_config()))[: max(workers, 2)])  # warm every process once
        state, run, started = start(spec.moga_config()), Run(), time.perf_counter()
        while not state.finished:
            results = pool.map(_evaluate, ask(state), chunksize=1)
            run.evaluations += len(results)
            run.busy_s += sum(seconds for _, seconds in results)
            state = tell(state, [evaluation for evaluation, _ in results])
        run.seconds = time.perf_counter() - started
        return run


def through_service(spec: StudyCreate, workers: int) -> Run:
    with (
        tempfile.TemporaryDirectory(prefix="bench-service-") as home,
        Stack(home=Path(home), api_port=8765, workers=workers, redis_url=None) as stack,
    ):
        warm = spec.model_copy(update={"generations": 1, "population": max(workers, 2), "name": "warm-up"})
        roles = stack.pids()
        for body in (warm, spec):
            cpu_before = cpu_by_role(roles)
            auth = {"Authorization": f"Bearer {stack.api_token}"}
            study = httpx.post(f"{stack.api_url}/studies", json=body.model_dump(mode="json"), headers=auth).json()["id"]
            with httpx.Client(base_url=stack.api_url) as client:  # one connection: a new client per read costs CPU
                while (status := client.get(f"/studies/{study}").json())["status"] == "running":
                    time.sleep(2.0)  # the timing below is the server's own, so the wait adds nothing to it
        cpu = {role: seconds - cpu_before[role] for role, seconds in cpu_by_role(roles).items()}
        connection = redis.Redis.from_url(stack.redis_url)
        raw = connection.hvals(keys.study_evaluations(study))
        records = [EvaluationRecord.model_validate_json(r) for r in raw]
        busy_s = sum(r.outcome.duration_s for r in records)
        baseline = [EvaluationRecord.model_validate_json(r) for r in connection.hvals(keys.study_baseline(study))]
        created, finished = status["created_at"], status["finished_at"]
        idle = idle_by_place(records + baseline, created, finished)  # the defaults' run occupies a worker too
        return Run(status["evaluations"]["done"], finished - created, busy_s, cpu, idle)


def idle_by_place(records: list[EvaluationRecord], created_at: float, finished_at: float) -> dict[str, float]:
    """Each worker's time from the study's start to its end that no run used, by where it fell: before its first
    run, between two runs of one generation (rq's gap between jobs, posting an outcome), between generations (the
    barrier: the last runs elsewhere, ranking, the commit, the next enqueue), after its last run. From each
    outcome's start on its worker's clock and its duration (one machine here, so one clock)."""
    idle = dict.fromkeys(("start", "within a generation", "between generations", "end"), 0.0)
    timelines: dict[str, list[EvaluationRecord]] = {}
    for record in records:
        timelines.setdefault(record.outcome.worker, []).append(record)
    for runs in timelines.values():
        runs.sort(key=lambda r: r.outcome.started_at)
        idle["start"] += runs[0].outcome.started_at - created_at
        for before, after in itertools.pairwise(runs):
            gap = after.outcome.started_at - (before.outcome.started_at + before.outcome.duration_s)
            same = before.evaluation.generation == after.evaluation.generation
            idle["within a generation" if same else "between generations"] += gap
        idle["end"] += finished_at - (runs[-1].outcome.started_at + runs[-1].outcome.duration_s)
    return idle


def drift_cancelling_order(process_counts: list[int], rounds: int) -> list[tuple[str, int]]:
    """Every (side, process count) pair in one palindrome per round — in-process 1, service 1, in-process 2,
    service 2, then the same backwards — so that every pair's runs are centred on the same moment and a steady
    drift of the machine's speed cancels from both comparisons: service against pool, and 2 processes against 1
    (run count by count, the 2 / 1 ratio read the drift between them as scaling: 2.15x for the pool once)."""
    forward = [(side, count) for count in process_counts for side in (IN_PROCESS, SERVICE)]
    return (forward + forward[::-1]) * rounds


def _row(name: str, run: Run, processes: int) -> str:
    per_run_ms = run.busy_s / run.evaluations * 1e3
    return (
        f"{name:30}{run.evaluations:>12}{run.seconds:>10.1f}{run.rate():>10.2f}{per_run_ms:>12.0f}"
        f"{run.utilisation(processes):>13.1%}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="process counts to compare")
    parser.add_argument("--population", type=int, default=50)
    parser.add_argument("--generations", type=int, default=6)
    parser.add_argument("--rounds", type=int, default=1, help="ABBA rounds per process count (more: less drift)")
    args = parser.parse_args()
    spec = StudyCreate.model_validate(
        {
            "name": "bench",
            "setup": 3,
            "ranking": "dr",
            "population": args.population,
            "generations": args.generations,
            "seed": 1,
            "runner": {"name": "simulator", "simulator": {"world": "roboticslab", "odometry": "kobuki"}},
        }
    )
    print(
        f"setup 3, population {args.population}, {args.generations} generations; "
        f"each side {2 * args.rounds} times (there and back × {args.rounds})"
    )
    print(f"{'':30}{'evaluations':>12}{'seconds':>10}{'eval/s':>10}{'ms per run':>12}{'utilisation':>13}")
    runs: dict[tuple[str, int], Run] = {}
    for side, workers in drift_cancelling_order(args.workers, args.rounds):
        run = in_process(spec, workers) if side == IN_PROCESS else through_service(spec, workers)
        runs[side, workers] = runs.get((side, workers), Run()) + run
        print(_row(f"{side}, {workers} proc", run, workers), flush=True)
    for workers in args.workers:
        service = runs[SERVICE, workers]
        print(f"{workers} process(es), the service's {2 * args.rounds} runs:")
        split = ", ".join(f"{role} {s:.1f} s" for role, s in service.cpu_s.items())
        print(f"  service CPU: {split}; API + controller + Valkey = {service_share(service.cpu_s):.1%} of the workers'")
        capacity_s = service.seconds * workers
        places = ", ".join(f"{place} {s / capacity_s:.2%}" for place, s in service.idle_s.items())
        print(f"  service workers' time beside the runs: {places}")
    print()
    for workers in args.workers:
        service, pool = runs[SERVICE, workers], runs[IN_PROCESS, workers]
        print(
            f"{workers} process(es): service / in-process {service.rate() / pool.rate():.1%} of the rate, "
            f"{service.utilisation(workers) / pool.utilisation(workers):.1%} of the utilisation"
        )
    if len(args.workers) > 1:
        low, high = min(args.workers), max(args.workers)
        scaling = {side: runs[side, high].rate() / runs[side, low].rate() for side in (IN_PROCESS, SERVICE)}
        for side, ratio in scaling.items():
            print(f"{side}: {high} processes / {low}: {ratio:.2f}x")
        print(f"the service's scaling / the pool's: {scaling[SERVICE] / scaling[IN_PROCESS]:.1%}")


if __name__ == "__main__":
    main()
