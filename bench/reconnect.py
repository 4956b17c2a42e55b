"""How soon an idle worker serves again after Valkey comes back from an outage.

    python bench/reconnect.py [--outage-s 45 100]

An idle `mogaslam worker` (it stays in rq's dequeue loop, retrying with backoff) loses its Valkey (stopped) for
each outage in turn; the figure is the time from Valkey's return to the worker's next heartbeat. rq's own backoff
doubles up to 60 s; the worker caps it at `worker.rqworker.RECONNECT_MAX_S`, so every figure stays below that.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

import redis
from rq import Worker

from mogaslam.embedded import start_valkey
from worker.rqworker import RECONNECT_MAX_S

NAME = "bench-idle"


def _wait(predicate, timeout_s: float = 300.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise TimeoutError("the worker never came back")
        time.sleep(0.1)


def _beat_since(connection: redis.Redis, moment: datetime) -> bool:
    for worker in Worker.all(connection=connection):
        beat = worker.last_heartbeat
        if worker.name.startswith(NAME) and beat is not None and beat.replace(tzinfo=UTC) >= moment:
            return True
    return False


def _idle(connection: redis.Redis) -> bool:
    return any(w.name.startswith(NAME) and w.get_state() == "idle" for w in Worker.all(connection=connection))


def measure(outages_s: list[float], home: Path) -> list[float]:
    """Seconds from Valkey's return to the idle worker's next beat, one per outage (Valkey's data under `home`)."""
    data = home / "valkey"
    server = start_valkey(data)
    port = server.port  # each restart on the same port and data, as `mogaslam up` restarts it
    url = f"redis://127.0.0.1:{port}/0"
    argv = [sys.executable, "-m", "mogaslam.cli", "worker", "--url", url, "--name", NAME]
    worker = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    connection = redis.Redis.from_url(url)
    figures = []
    try:
        for outage_s in outages_s:
            _wait(lambda: _idle(connection))
            server.stop()
            time.sleep(outage_s)
            server = start_valkey(data, port)
            back, started = datetime.now(UTC), time.monotonic()
            _wait(lambda moment=back: _beat_since(connection, moment))
            figures.append(time.monotonic() - started)
            print(f"outage {outage_s:5.0f} s: serving again {figures[-1]:5.1f} s after Valkey's return", flush=True)
    finally:
        worker.kill()
        worker.wait()
        server.stop()
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--outage-s", type=float, nargs="+", default=[45.0, 100.0])
    with tempfile.TemporaryDirectory(prefix="bench-reconnect-") as home:
        figures = measure(parser.parse_args().outage_s, Path(home))
    print(f"longest {max(figures):.1f} s (cap RECONNECT_MAX_S {RECONNECT_MAX_S:.0f} s; rq's own: 60 s)")


if __name__ == "__main__":
    main()
