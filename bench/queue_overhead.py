"""Per-job queue overhead of the two worker classes: fork (a work horse per job) against simple (no fork).

    python bench/queue_overhead.py [--jobs 200]

One worker of each class takes the same N setup-1 jobs (a replay, ~0.05 s each) straight from rq; the overhead
per job is (wall time − the jobs' own run time) / N: dequeue, fork, JSON (de)serialisation, result write.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import redis
from rq import Queue
from rq.job import Job
from rq.serializers import JSONSerializer

from ga import RTABMAP, EvaluationRequest
from mogaslam.embedded import start_valkey
from worker import keys
from worker.protocol import EVALUATE, EvaluationBatch, EvaluationJob, EvaluationOutcome, RunnerChoice


def jobs(n: int) -> list[dict]:
    out = []
    for i in range(n):
        request = EvaluationRequest(candidate=i, generation=0, attempt=0, seed=i, params=RTABMAP.defaults())
        job = EvaluationJob(study="bench", job_id=f"bench-{i}", request=request, setup=1, runner=RunnerChoice())
        out.append(EvaluationBatch.of([job]).model_dump(mode="json"))
    return out


def _runs_s(connection: redis.Redis, payloads: list[dict]) -> float:
    """The members' own run time, from the outcomes they posted (a job returns only how many it evaluated)."""
    members = [m for p in payloads for m in EvaluationBatch.model_validate(p).jobs()]
    posted = connection.mget([keys.job_outcome("default", m.job_id) for m in members])
    return sum(EvaluationOutcome.model_validate_json(raw).duration_s for raw in posted)


def measure(url: str, worker_class: str, payloads: list[dict]) -> tuple[float, float]:
    """(overhead per job in ms, jobs per second)."""
    connection = redis.Redis.from_url(url)
    connection.flushdb()
    env = {**os.environ, "REDIS_URL": url}
    worker = subprocess.Popen(
        [sys.executable, "-m", "mogaslam.cli", "worker", "--worker-class", worker_class],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    queue = Queue(keys.queue_name("simulator"), connection=connection, serializer=JSONSerializer)
    try:
        while not connection.smembers("rq:workers"):
            time.sleep(0.1)
        # one warm-up job builds the recording and loads the kernels, as a long-running worker has done
        queue.enqueue(EVALUATE, args=(payloads[0],), job_id="warm-up")
        while Job.fetch("warm-up", connection=connection, serializer=JSONSerializer).get_status() != "finished":
            time.sleep(0.05)
        started = time.perf_counter()
        for p in payloads:
            queue.enqueue(EVALUATE, args=(p,), job_id=p["job_id"], result_ttl=600)
        ids = [p["job_id"] for p in payloads]
        while True:
            done = [
                j
                for j in Job.fetch_many(ids, connection=connection, serializer=JSONSerializer)
                if j is not None and j.get_status(refresh=False) == "finished"
            ]
            if len(done) == len(ids):
                break
            time.sleep(0.02)
        wall = time.perf_counter() - started
        busy = _runs_s(connection, payloads)
        return (wall - busy) / len(ids) * 1e3, len(ids) / wall
    finally:
        worker.terminate()
        worker.wait()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--jobs", type=int, default=200)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-valkey-") as home:
        server = start_valkey(Path(home))
        try:
            payloads = jobs(args.jobs)
            results = {cls: measure(server.connection_url, cls, payloads) for cls in ("fork", "simple")}
        finally:
            server.stop()
    print(f"{args.jobs} setup-1 jobs on one worker")
    print(f"{'worker class':14}{'overhead/job':>14}{'jobs/s':>10}")
    for cls, (overhead, rate) in results.items():
        print(f"{cls:14}{overhead:>11.1f} ms{rate:>10.1f}")
    print(f"fork / simple overhead: {results['fork'][0] / max(results['simple'][0], 1e-9):.1f}x")


if __name__ == "__main__":
    main()
