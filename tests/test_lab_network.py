"""Workers on other hosts, over a network that fails: `mogaslam up` with its Valkey listening on a link to two
remote hosts (network namespaces, tests/lab_network.py), each running a worker with the `worker` credentials.

Mid-study, host B's link goes down for 30 s and comes back; host C's link goes down while it runs a job and the
host dies (its processes SIGKILLed behind the cut link: no FIN ever reaches Valkey, as when a machine loses
power). Nothing is lost, nothing counted twice, the final population is the one the engine computes without any
fault (setup 2), B serves again once its link is back, and C drops out of /healthz.
"""

from __future__ import annotations

import os
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

import httpx
import pytest
import redis
from conftest import free_port, wait_until
from lab_network import RemoteHost, namespaces_available, remote_host
from test_service import reference, spec

from mogaslam.embedded import Stack
from worker import keys
from worker.identity import worker_name

USER = "worker"
"""The remote workers' Valkey user: the stack's shared `worker` credential of its `--valkey-listen` URL files."""

PARTITION_S = 30


@pytest.fixture(autouse=True)
def _namespaces() -> None:
    """Skipped without network namespaces (not root, no iproute2), except in CI, where the test must run."""
    unavailable = namespaces_available()
    if unavailable and os.environ.get("CI"):
        pytest.fail(f"the lab-network test must run in CI: {unavailable}")
    if unavailable:
        pytest.skip(f"no network namespaces here: {unavailable}")


def _remote_worker(host: RemoteHost, url: str, name: str, logs: Path) -> None:
    argv = [sys.executable, "-m", "mogaslam.cli", "worker", "--url", url, "--name", name]
    host.spawn(argv, logs / f"{name}.log", {**os.environ, "REDIS_URL": url})


def _running_job_of(connection: redis.Redis, worker_prefix: str) -> str | None:
    """A job that a worker named worker_prefix… is running now (its beat key exists), or None."""
    for beat in connection.scan_iter(keys.job_beat(USER, "*")):
        job = beat.decode().removeprefix(keys.job_beat(USER, ""))
        if (
            (connection.hget(f"rq:job:{job}", "worker_name") or b"")
            .decode()
            .startswith(worker_name(USER, worker_prefix))
        ):
            return job
    return None


def _cut_mid_job(connection: redis.Redis, host: RemoteHost, worker: str, attempts: int = 5) -> str:
    """Take the host's link down while its worker runs a job, and return that job. The job may finish between
    seeing it and the cut: then the link goes up again and we wait for the next one."""
    for _ in range(attempts):
        job = wait_until(lambda: _running_job_of(connection, worker), 60, f"{worker} to run a job", every_s=0.002)
        host.link(up=False)
        if not connection.exists(keys.job_outcome(USER, job)):
            return job
        host.link(up=True)
    raise AssertionError(f"{worker} finished every job before its link could be cut")


def _beat_since(worker: dict, moment: datetime) -> bool:
    beat = worker["last_heartbeat"]
    return beat is not None and datetime.fromisoformat(beat).replace(tzinfo=UTC) >= moment


def _health(url: str) -> dict:
    return httpx.get(f"{url}/healthz", timeout=10).json()


def test_a_partitioned_host_and_a_host_that_never_returns_lose_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv("MOGASLAM_CONTROLLER_INTERVAL_S", "0.1")
    monkeypatch.delenv("REDIS_URL", raising=False)  # the stack's own Valkey: it must listen on the hosts' links
    with remote_host(1) as host_b, remote_host(2) as host_c:
        stack = Stack(
            home=tmp_path / "home",
            api_port=free_port(),
            workers=1,
            valkey_port=free_port(),
            valkey_listen=(host_b.host_side_address, host_c.host_side_address),
        )
        stack.start()
        try:
            url, auth = stack.api_url, {"Authorization": f"Bearer {stack.api_token}"}
            remote_b, remote_c = stack.remote_worker_urls
            assert "worker:" in remote_b and host_b.host_side_address in remote_b  # the queue-only user
            _remote_worker(host_b, remote_b, "host-b", tmp_path)
            _remote_worker(host_c, remote_c, "host-c", tmp_path)
            wait_until(lambda: _health(url)["workers"] == 3, 60, "the local worker and both remote ones")

            body = spec(setup=2, population=8, generations=5, seed=21, retries=3)
            study = httpx.post(f"{url}/studies", json=body, headers=auth).json()["id"]
            controller = redis.Redis.from_url(stack.redis_url)
            cut_at = time.monotonic()
            lost_b = _cut_mid_job(controller, host_b, "host-b")
            lost_c = _cut_mid_job(controller, host_c, "host-c")
            host_c.destroy()  # gone for good: killed behind its cut link, its namespace deleted

            status = wait_until(
                lambda: (s := httpx.get(f"{url}/studies/{study}").json())["status"] != "running" and s, 120, "the end"
            )
            assert status["status"] == "finished"
            expected = 2 * 8 + 8 * 4  # generation 0 evaluates parents and children, later ones children
            assert status["evaluations"]["done"] == status["evaluations"]["expected"] == expected
            evaluations = [
                (cid, e)
                for cid in range(-1, 100)  # −1: the defaults' baseline run
                for e in httpx.get(f"{url}/studies/{study}/candidates/{cid}").json().get("evaluations", [])
            ]
            failed = [e for _, e in evaluations if e["error"]]
            assert {e["worker"] for e in failed} >= {worker_name(USER, "host-b"), worker_name(USER, "host-c")}, failed
            assert all("worker lost" in e["error"] for e in failed), failed
            succeeded = [(e["generation"], cid) for cid, e in evaluations if not e["error"]]
            assert len(succeeded) == len(set(succeeded))  # every candidate of every generation counted once
            records = [httpx.get(f"{url}/studies/{study}/generations/{g}").json() for g in range(5)]
            assert all(r["failed"] == 0 for r in records)
            assert [m["candidate"] for m in records[-1]["members"] if m["survived"]] == reference(body).population
            assert lost_b != lost_c

            time.sleep(max(0.0, PARTITION_S - (time.monotonic() - cut_at)))  # the partition lasts its 30 s
            back_at = datetime.now(UTC)
            host_b.link(up=True)

            # B is back (beating since its link came back: a new rq worker on the same process, or the old one if its
            # connection outlived the cut), C is counted out once its beats have lapsed. Waiting for the count alone
            # is not enough: it passes through 2 on the way (the local worker and a registration whose last beat,
            # from before the cut, has not yet lapsed), and through 3 (B's old registration beside its new one)
            def b_back_c_out() -> bool:
                live = httpx.get(f"{url}/workers").json()
                b_beating = [w for w in live if ".host-b" in w["name"] and _beat_since(w, back_at)]
                return len(live) == 2 and len(b_beating) == 1 and not any(".host-c" in w["name"] for w in live)

            wait_until(b_back_c_out, 90, "host B back and host C counted out")
            assert _health(url)["workers"] == 2
            again = httpx.post(f"{url}/studies", json=spec(population=4, generations=3, seed=4), headers=auth)
            final = wait_until(
                lambda: (s := httpx.get(f"{url}/studies/{again.json()['id']}").json())["status"] != "running" and s,
                120,
                "a second study",
            )
            assert final["status"] == "finished" and final["evaluations"]["failed"] == 0
            members = httpx.get(f"{url}/studies/{again.json()['id']}/generations/2").json()["members"]
            assert any(".host-b" in (m["worker"] or "") for m in members)  # B serves again
            assert controller.keys(keys.job_outcome("*", "*")) == []  # no late outcome left behind
        finally:
            stack.stop()
