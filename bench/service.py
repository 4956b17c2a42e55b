"""End-to-end evaluations per second through the service against the same study in an in-process loop.

    python bench/service.py [--workers 2] [--population 20] [--generations 10]

Both sides run the same setup-3 study (every pool member evaluated every generation, the simulator on the
RoboticsLab with Kobuki odometry) with the same number of processes: the baseline is the ga engine driving a
multiprocessing pool, generation by generation; the service is the embedded stack (Valkey, API controller,
rq workers) from submit to finish. Target: the service reaches ≥ 95 % of the baseline's rate.
"""

from __future__ import annotations

import argparse
import multiprocessing
import tempfile
import time
from pathlib import Path

import httpx

from api.schemas import StudyCreate
from ga import Evaluation, EvaluationRequest, ask, start, tell
from mogaslam.embedded import Stack
from worker.protocol import EvaluationJob
from worker.runners import SimulatorRunner

_runner: SimulatorRunner | None = None
_spec: StudyCreate | None = None


def _init(spec_json: str) -> None:
    global _runner, _spec
    from slam_runner.kernels import warm_up

    warm_up()
    _runner, _spec = SimulatorRunner(), StudyCreate.model_validate_json(spec_json)


def _evaluate(request: EvaluationRequest) -> Evaluation:
    assert _runner is not None and _spec is not None
    job = EvaluationJob(study="bench", job_id="bench", request=request, setup=_spec.setup, runner=_spec.runner)
    return Evaluation.success(request, _runner.run(job).objectives)


def in_process(spec: StudyCreate, workers: int) -> tuple[int, float]:
    with multiprocessing.get_context("fork").Pool(workers, _init, (spec.model_dump_json(),)) as pool:
        pool.map(_evaluate, ask(start(spec.moga_config()))[:workers])  # warm every process once
        state, count, started = start(spec.moga_config()), 0, time.perf_counter()
        while not state.finished:
            requests = ask(state)
            count += len(requests)
            state = tell(state, pool.map(_evaluate, requests, chunksize=1))
        return count, time.perf_counter() - started


def through_service(spec: StudyCreate, workers: int) -> tuple[int, float]:
    home = Path(tempfile.mkdtemp(prefix="bench-service-"))
    with Stack(home=home, api_port=8765, workers=workers, redis_url=None) as stack:
        warm = spec.model_copy(update={"generations": 1, "population": workers, "name": "warm-up"})
        for body in (warm, spec):
            auth = {"Authorization": f"Bearer {stack.api_token}"}
            study = httpx.post(f"{stack.api_url}/studies", json=body.model_dump(mode="json"), headers=auth).json()["id"]
            while (status := httpx.get(f"{stack.api_url}/studies/{study}").json())["status"] == "running":
                time.sleep(0.5)  # the timing below is the server's own, so polling adds nothing to it
        return status["evaluations"]["done"], status["finished_at"] - status["created_at"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--population", type=int, default=20)
    parser.add_argument("--generations", type=int, default=10)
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
    base_n, base_s = in_process(spec, args.workers)
    svc_n, svc_s = through_service(spec, args.workers)
    base_rate, svc_rate = base_n / base_s, svc_n / svc_s
    print(f"setup 3, population {args.population}, {args.generations} generations, {args.workers} processes")
    print(f"{'':22}{'evaluations':>12}{'seconds':>10}{'eval/s':>10}")
    print(f"{'in-process pool':22}{base_n:>12}{base_s:>10.2f}{base_rate:>10.2f}")
    print(f"{'service (rq + API)':22}{svc_n:>12}{svc_s:>10.2f}{svc_rate:>10.2f}")
    print(f"service / in-process: {svc_rate / base_rate:.1%}")
    print(
        f"service overhead per evaluation: {(svc_s / svc_n - base_s / base_n) * 1e3 * args.workers:.1f} ms "
        f"(per process)"
    )


if __name__ == "__main__":
    main()
