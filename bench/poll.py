"""Do readers slow the study? Latency of the read routes under many pollers, and the study's throughput with
and without them.

    python bench/poll.py [--pollers 50] [--interval-s 1] [--population 50] [--generations 6] [--workers 2]

One embedded stack (Valkey, API with its controller, rq workers). The same population-50 setup-3 study runs
twice: alone, then with `--pollers` concurrent clients, each doing what a dashboard does — `GET /studies/{id}`,
then the latest finished generation `GET /studies/{id}/generations/{g}` (with If-None-Match, as a browser's cache
sends it) — then waiting `--interval-s` (0: back to back). A lab's browsers run on their own machines; here the
clients must share the service's two cores, so they are kept lean (one keep-alive HTTP/1.1 connection each, a
few lines of asyncio, not httpx, whose own CPU per request was more than the API's): what the API and they
spend on the requests is taken from the study, and both are printed, as a share of the machine's cores. The
study runs unpolled, polled, polled, unpolled (ABBA: this machine's speed drifts within minutes). Targets
(issue 13): p99 ≤ 50 ms on both routes, throughput within 10 % of the unpolled run.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import random
import tempfile
import threading
import time
from pathlib import Path

import httpx
import numpy as np
from proc_cpu import cpu_s

from mogaslam.embedded import Stack


def spec(population: int, generations: int, name: str) -> dict:
    return {
        "name": name,
        "setup": 3,
        "ranking": "dr",
        "population": population,
        "generations": generations,
        "seed": 11,
        "runner": {"name": "simulator", "simulator": {"world": "roboticslab", "odometry": "kobuki"}},
    }


def submit(stack: Stack, body: dict) -> str:
    auth = {"Authorization": f"Bearer {stack.api_token}"}
    return httpx.post(f"{stack.api_url}/studies", json=body, headers=auth, timeout=30).json()["id"]


def run_study(stack: Stack, body: dict) -> float:
    """Submit, wait, and return evaluations per second by the server's clock."""
    return wait(stack, submit(stack, body))


def wait(stack: Stack, study: str) -> float:
    """Until the study ends, one read every 2 s on one connection (the rate is the server's own timing)."""
    with httpx.Client(base_url=stack.api_url, timeout=60) as client:
        while (status := client.get(f"/studies/{study}").json())["status"] == "running":
            time.sleep(2.0)
    return status["evaluations"]["done"] / (status["finished_at"] - status["created_at"])


class Connection:
    """One keep-alive HTTP/1.1 connection, GET only, bodies by Content-Length (what the API sends)."""

    def __init__(self, url: str) -> None:
        host, port = url.removeprefix("http://").split(":")
        self.host, self.port = host, int(port)
        self.reader: asyncio.StreamReader | None = None
        self.writer: asyncio.StreamWriter | None = None

    async def get(self, path: str, headers: dict[str, str]) -> tuple[int, dict[str, str], bytes]:
        """One request; a connection the server closed meanwhile (its keep-alive timeout) is opened again."""
        try:
            return await self._get(path, headers)
        except (ConnectionError, asyncio.IncompleteReadError):
            self.close()
            return await self._get(path, headers)

    async def _get(self, path: str, headers: dict[str, str]) -> tuple[int, dict[str, str], bytes]:
        if self.writer is None:
            self.reader, self.writer = await asyncio.open_connection(self.host, self.port)
        assert self.reader is not None
        lines = [f"GET {path} HTTP/1.1", f"Host: {self.host}:{self.port}", *(f"{k}: {v}" for k, v in headers.items())]
        self.writer.write(("\r\n".join(lines) + "\r\n\r\n").encode())
        head = (await self.reader.readuntil(b"\r\n\r\n")).decode("latin-1").split("\r\n")
        fields = dict(line.split(": ", 1) for line in head[1:] if line)
        fields = {name.lower(): value for name, value in fields.items()}
        body = await self.reader.readexactly(int(fields.get("content-length", 0)))
        return int(head[0].split()[1]), fields, body

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()
        self.reader = self.writer = None


class Pollers:
    """`count` dashboard-like clients on one event loop in a thread, recording each request's latency."""

    def __init__(self, url: str, study: str, count: int, interval_s: float) -> None:
        self.url, self.study, self.count, self.interval_s = url, study, count, interval_s
        self.latency_ms: dict[str, list[float]] = {"study": [], "generation": []}
        self.not_modified = 0
        self.stop = threading.Event()
        self.thread = threading.Thread(target=lambda: asyncio.run(self._all()), daemon=True)

    async def _all(self) -> None:
        await asyncio.gather(*(self._one(random.Random(i)) for i in range(self.count)))

    async def _one(self, rng: random.Random) -> None:
        etags: dict[int, str] = {}
        connection = Connection(self.url)
        await asyncio.sleep(rng.uniform(0, self.interval_s))  # spread the clients over the interval
        while not self.stop.is_set():
            started = time.perf_counter()
            code, _, body = await connection.get(f"/studies/{self.study}", {})
            self.latency_ms["study"].append(1000 * (time.perf_counter() - started))
            assert code == 200, (code, body[:200])
            done = json.loads(body)["generations_done"]
            if done:
                g = done - 1
                headers = {"If-None-Match": etags[g]} if g in etags else {}
                started = time.perf_counter()
                code, fields, body = await connection.get(f"/studies/{self.study}/generations/{g}", headers)
                self.latency_ms["generation"].append(1000 * (time.perf_counter() - started))
                assert code in (200, 304), (code, body[:200])
                self.not_modified += code == 304
                if "etag" in fields:
                    etags[g] = fields["etag"]
            await asyncio.sleep(self.interval_s)
        connection.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pollers", type=int, default=50)
    parser.add_argument("--interval-s", type=float, default=1.0)
    parser.add_argument("--population", type=int, default=50)
    parser.add_argument("--generations", type=int, default=6)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    rates: dict[str, list[float]] = {"unpolled": [], "polled": []}
    api_cpu_s = clients_cpu_s = polled_s = 0.0
    latency_ms: dict[str, list[float]] = {"study": [], "generation": []}
    not_modified = 0
    with (
        tempfile.TemporaryDirectory(prefix="bench-poll-") as home,
        Stack(home=Path(home), api_port=0, workers=args.workers, redis_url=None) as stack,
    ):
        run_study(stack, spec(args.workers, 1, "warm-up"))
        api_pid = stack.pids()["API"][0]
        for side in ("unpolled", "polled", "polled", "unpolled"):  # ABBA: the machine's speed drifts
            if side == "unpolled":
                rates[side].append(run_study(stack, spec(args.population, args.generations, side)))
                print(f"{side}: {rates[side][-1]:.2f} evaluations/s", flush=True)
                continue
            study = submit(stack, spec(args.population, args.generations, side))
            pollers = Pollers(stack.api_url, study, args.pollers, args.interval_s)
            api_before, clients_before, started = cpu_s(api_pid), cpu_s(os.getpid()), time.perf_counter()
            pollers.thread.start()
            rates[side].append(wait(stack, study))
            pollers.stop.set()
            pollers.thread.join(timeout=120)
            api_cpu_s += cpu_s(api_pid) - api_before
            clients_cpu_s += cpu_s(os.getpid()) - clients_before  # the pollers (and this loop's twice-a-second wait)
            polled_s += time.perf_counter() - started
            for route, samples in pollers.latency_ms.items():
                latency_ms[route] += samples
            not_modified += pollers.not_modified
            print(f"{side} by {args.pollers} clients every {args.interval_s:g} s: {rates[side][-1]:.2f} evaluations/s")
    alone, polled = (sum(rates[side]) / len(rates[side]) for side in ("unpolled", "polled"))
    print(f"polled / unpolled (means of two runs each): {polled / alone:.1%}")
    for route, samples in latency_ms.items():
        ms = np.array(samples)
        p50, p95, p99 = np.percentile(ms, [50, 95, 99])
        print(
            f"  {route:10s} {ms.size:6d} requests  p50 {p50:6.1f} ms  p95 {p95:6.1f} ms  p99 {p99:6.1f} ms  "
            f"max {ms.max():6.1f} ms"
        )
    print(f"  {not_modified} of the generation reads were 304 Not Modified")
    requests = sum(len(v) for v in latency_ms.values())
    cores = os.cpu_count() or 1
    print(
        f"  CPU per request: the API {1000 * api_cpu_s / requests:.2f} ms, "
        f"the clients {1000 * clients_cpu_s / requests:.2f} ms; "
        f"together {(api_cpu_s + clients_cpu_s) / (polled_s * cores):.1%} of the machine's {cores} cores while polled"
    )


if __name__ == "__main__":
    main()
