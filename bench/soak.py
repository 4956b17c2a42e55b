"""A soak: the embedded stack under a long study, a reader polling, and a worker killed every few minutes.

    python bench/soak.py [--minutes 60] [--kill-every-min 5] [--workers 2]

The stack runs supervised, as `mogaslam up` runs it (a killed worker is restarted). Studies are submitted one
after another (the demo's spec, setup 3 on the simulator) so the workers never idle; a reader thread polls what a
dashboard and a user read (study, generations, failures, report, plots) and counts its answers by status. Every
minute the API's and the controller's resident memory is sampled; the end prints the samples, the answers, the
evaluations recorded and failed, and the supervisor's reports.
"""

from __future__ import annotations

import argparse
import collections
import os
import signal
import tempfile
import threading
import time
from pathlib import Path

import httpx
import yaml

from mogaslam.client import Client
from mogaslam.embedded import Stack

SPEC = Path(__file__).resolve().parents[1] / "examples" / "demo.yaml"
READS = ("", "/generations", "/failures", "/report", "/plots/pareto.png", "/plots/maps.png")


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def read_forever(api: str, studies: list[str], answers: collections.Counter, stop: threading.Event) -> None:
    """What a dashboard and a user read, round after round, counted by status (or by exception type)."""
    with httpx.Client(base_url=api, timeout=60) as http:
        while not stop.is_set():
            for study in list(studies[-2:]):
                for path in READS:
                    try:
                        answers[http.get(f"/studies/{study}{path}").status_code] += 1
                    except httpx.HTTPError as exc:
                        answers[type(exc).__name__] += 1
            answers[http.get("/studies").status_code] += 1
            stop.wait(0.5)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=60)
    parser.add_argument("--kill-every-min", type=float, default=5)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    spec = yaml.safe_load(SPEC.read_text())
    reports: list[str] = []
    answers: collections.Counter = collections.Counter()
    studies: list[str] = []
    stop = threading.Event()
    home = Path(tempfile.mkdtemp(prefix="soak-")) / "home"
    with Stack(home=home, api_port=0, workers=args.workers) as stack:
        threading.Thread(target=stack.supervise, args=(stop, reports.append), daemon=True).start()
        client = Client(stack.api_url, token=stack.api_token)
        studies.append(client.submit({**spec, "name": "soak 0"}))
        reader = threading.Thread(target=read_forever, args=(stack.api_url, studies, answers, stop), daemon=True)
        reader.start()
        started = time.monotonic()
        samples, kills, next_kill = [], 0, args.kill_every_min * 60
        while (elapsed := time.monotonic() - started) < args.minutes * 60:
            pids = stack.pids()
            samples.append((elapsed / 60, rss_mb(pids["API"][0]), rss_mb(pids["controller"][0])))
            print(f"{elapsed / 60:6.1f} min  API {samples[-1][1]:7.1f} MB  controller {samples[-1][2]:7.1f} MB  "
                  f"answers {dict(answers)}", flush=True)  # fmt: skip
            if client.study(studies[-1])["status"] != "running":
                studies.append(client.submit({**spec, "name": f"soak {len(studies)}"}))
            if elapsed >= next_kill and pids["workers"]:
                victim = pids["workers"][kills % len(pids["workers"])]
                os.kill(victim, signal.SIGKILL)
                kills, next_kill = kills + 1, next_kill + args.kill_every_min * 60
                print(f"         killed worker pid {victim}", flush=True)
            time.sleep(60 - (time.monotonic() - started) % 60)
        pids = stack.pids()
        samples.append((args.minutes, rss_mb(pids["API"][0]), rss_mb(pids["controller"][0])))
        stop.set()
        reader.join(70)
        summary = [client.study(s) for s in studies]
    ok = sum(s["evaluations"]["done"] for s in summary)
    failed = sum(s["evaluations"]["failed"] for s in summary)
    print(f"\n{args.minutes:g} min, {args.workers} workers, {kills} workers killed, {len(studies)} studies")
    print(f"API RSS: start {samples[0][1]:.1f} MB, end {samples[-1][1]:.1f} MB, peak {max(s[1] for s in samples):.1f}")
    print(f"controller RSS: start {samples[0][2]:.1f} MB, end {samples[-1][2]:.1f} MB")
    print(f"evaluations: {ok} ok, {failed} failed; reader answers: {dict(answers)}")
    print("supervisor:", *reports[-20:], sep="\n  ")


if __name__ == "__main__":
    main()
