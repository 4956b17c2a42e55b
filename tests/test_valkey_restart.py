"""Valkey SIGKILLed mid-study and started again on its AOF: the workers wait for it and reconnect, /healthz
counts live workers by their beats, and the study ends as the engine computes it without any fault.
(A SIGKILLed worker counted out of /healthz: tests/test_stack.py, where its registration outlives it.)"""

from __future__ import annotations

import httpx
from conftest import Processes, finish, free_port, wait_until
from test_service import reference, spec, submit

from mogaslam.embedded import start_valkey


def _health(url: str) -> int:
    try:
        return httpx.get(f"{url}/healthz", timeout=5).status_code
    except httpx.HTTPError:
        return 0


def test_workers_outlive_a_valkey_kill_and_the_study_completes_identically(tmp_path):
    port, data = free_port(), tmp_path / "valkey"
    server = start_valkey(data, port)
    processes = Processes(f"redis://127.0.0.1:{port}/0", tmp_path)
    try:
        _, url = processes.api()
        workers = processes.workers(2, url)
        body = spec(setup=2, population=6, generations=4, seed=8, retries=2)
        study = submit(url, body)
        wait_until(lambda: httpx.get(f"{url}/studies/{study}").json()["generations_done"] >= 1, 120, "a generation")
        server.terminate()  # SIGKILL: whatever was not yet in the AOF is gone
        wait_until(lambda: _health(url) == 503, 30, "the API to report Valkey down")
        assert all(w.poll() is None for w in workers)  # the workers wait, they do not exit
        server = start_valkey(data, port)
        status = finish(url, study, timeout_s=240)
        assert status["status"] == "finished"
        assert status["evaluations"]["done"] == status["evaluations"]["expected"]
        records = [httpx.get(f"{url}/studies/{study}/generations/{g}").json() for g in range(4)]
        assert all(r["failed"] == 0 for r in records)
        assert [m["candidate"] for m in records[-1]["members"] if m["survived"]] == reference(body).population
        assert all(w.poll() is None for w in workers)
        wait_until(lambda: httpx.get(f"{url}/healthz").json()["workers"] == 2, 60, "two live workers")
    finally:
        processes.stop_all()
        server.stop()
