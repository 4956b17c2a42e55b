"""The thesis's programme (Table 12), measured: nine studies through the embedded stack on this machine.

    python bench/programme.py [--scale 1] [--workers 2] [--world roboticslab]

Setups 1, 2 and 3, each ranked by DC, DR and SF: population 50, 60/60/350 generations (`--scale 0.1`: a tenth of
the generations, at least one), simulated TurtleBot2 with Gazebo's odometry in the RoboticsLab, submitted at
once as a lab would, sharing `--workers` rq workers. Prints a progress line every 30 s, then per study its
evaluations, wall time and rate, the programme's wall time and evaluations per second, and the CPU each part of
the stack used (workers, API, controller, Valkey; from /proc, children included). With `--scale` < 1 it
also extrapolates the full programme's wall time from the measured rate, and says so.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import httpx
from proc_cpu import cpu_by_role, service_share

from api.schemas import StudyCreate
from mogaslam.embedded import Stack

THESIS_GENERATIONS = {1: 60, 2: 60, 3: 350}
RANKINGS = ("dc", "dr", "sf")


def programme(scale: float, world: str) -> list[dict]:
    return [
        {
            "name": f"setup {setup} {ranking.upper()}",
            "setup": setup,
            "ranking": ranking,
            "population": 50,
            "generations": max(1, round(THESIS_GENERATIONS[setup] * scale)),
            "seed": 1,
            "runner": {"name": "simulator", "simulator": {"world": world, "odometry": "gazebo"}},
        }
        for setup in (1, 2, 3)
        for ranking in RANKINGS
    ]


POLL_S = 10.0
"""How often the bench reads the nine studies (one kept-alive connection): its own CPU is taken from the workers'
cores, so it reads rarely (a fresh connection per read every 2 s took 13.6 % of a core, by ps)."""


def run(stack: Stack, specs: list[dict]) -> tuple[list[dict], float, dict[str, float]]:
    auth = {"Authorization": f"Bearer {stack.api_token}"}
    roles = stack.pids()
    cpu_before = cpu_by_role(roles)
    started = time.time()
    with httpx.Client(base_url=stack.api_url, headers=auth, timeout=60) as client:
        ids = [client.post("/studies", json=s).json()["id"] for s in specs]
        expected = sum(StudyCreate.model_validate(s).expected_evaluations() for s in specs)
        last_line = 0.0
        while True:
            statuses = [client.get(f"/studies/{i}").json() for i in ids]
            done = sum(s["evaluations"]["done"] for s in statuses)
            if all(s["status"] != "running" for s in statuses):
                break
            if time.time() - last_line >= 30:
                last_line, elapsed = time.time(), time.time() - started
                rate = done / elapsed if elapsed else 0.0
                eta = (expected - done) / rate if rate else float("nan")
                line = f"  {elapsed:7.0f} s: {done:,}/{expected:,} evaluations, {rate:.1f}/s, ETA {eta / 60:.0f} min"
                print(line, flush=True)
            time.sleep(POLL_S)
    wall_s = max(s["finished_at"] for s in statuses) - started
    cpu_after = cpu_by_role(roles)
    return statuses, wall_s, {role: cpu_after[role] - cpu_before[role] for role in roles}


def report(statuses: list[dict], wall_s: float, cpu: dict[str, float], scale: float, world: str) -> None:
    print(f"\n{'study':14s} {'generations':>11s} {'evaluations':>11s} {'wall s':>8s} {'eval/s':>7s}")
    for s in statuses:
        own = s["finished_at"] - s["created_at"]
        done = s["evaluations"]["done"]
        print(f"{s['name']:14s} {s['generations']:11d} {done:11,d} {own:8.0f} {done / own:7.1f}")
    done = sum(s["evaluations"]["done"] for s in statuses)
    failed = sum(s["evaluations"]["failed"] for s in statuses)
    print(
        f"\nprogramme (scale {scale:g}): {done:,} evaluations ({failed} failed attempts) in {wall_s:,.0f} s wall "
        f"({wall_s / 3600:.2f} h), {done / wall_s:.1f} evaluations/s"
    )
    total = sum(cpu.values())
    split = ", ".join(f"{role} {seconds:,.0f} s ({seconds / total:.1%})" for role, seconds in cpu.items())
    print(f"CPU: {split}; API + controller + Valkey = {service_share(cpu):.1%} of the workers' CPU")
    if scale < 1:
        full = sum(StudyCreate.model_validate(s).expected_evaluations() for s in programme(1.0, world))
        print(
            f"extrapolated (not measured): the full programme's {full:,} evaluations at this rate take "
            f"{full / (done / wall_s) / 3600:.1f} h"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scale", type=float, default=1.0, help="share of the thesis's generations (default 1)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--world", default="roboticslab")
    args = parser.parse_args()
    if not 0 < args.scale <= 1:
        parser.error("--scale must be in (0, 1]")
    specs = programme(args.scale, args.world)
    expected = sum(StudyCreate.model_validate(s).expected_evaluations() for s in specs)
    print(
        f"the thesis's programme at scale {args.scale:g}: 9 studies, {expected:,} evaluations, "
        f"{args.workers} workers on {os.cpu_count()} cores",
        flush=True,
    )
    with (
        tempfile.TemporaryDirectory(prefix="bench-programme-") as home,
        Stack(home=Path(home), api_port=0, workers=args.workers, redis_url=None) as stack,
    ):
        statuses, wall_s, cpu = run(stack, specs)
    report(statuses, wall_s, cpu, args.scale, args.world)


if __name__ == "__main__":
    main()
