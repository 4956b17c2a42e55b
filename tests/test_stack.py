"""`mogaslam up`'s stack supervises what it started: each process SIGKILLed is restarted, and said so."""

from __future__ import annotations

import contextlib
import signal
import socket
import threading
from pathlib import Path

import httpx
import pytest
import redis
from conftest import free_port, wait_until

import slam_runner.world.builtin
from mogaslam.cli import main
from mogaslam.embedded import Stack, _require_free_port


def _workers(url: str) -> int:
    try:
        return httpx.get(f"{url}/healthz", timeout=5).json()["workers"]
    except (httpx.HTTPError, ValueError, KeyError):
        return -1


@contextlib.contextmanager
def _supervised(tmp_path):
    """A one-worker stack on free ports with its supervisor running (every 0.2 s): (stack, reports, thread)."""
    reports: list[str] = []
    stop = threading.Event()
    with Stack(
        home=tmp_path / "home", api_port=free_port(), workers=1, redis_url=None, valkey_port=free_port()
    ) as stack:
        supervisor = threading.Thread(target=stack.supervise, args=(stop, reports.append, 0.2), daemon=True)
        supervisor.start()
        try:
            yield stack, reports, supervisor
        finally:
            stop.set()
            supervisor.join(10)


def test_the_stack_restarts_whatever_dies(tmp_path):
    with _supervised(tmp_path) as (stack, reports, _):
        for name in ("worker-0", "api", "controller"):
            child = next(c for c in stack._children if c.name == name)
            old_pid = child.process.pid
            child.process.send_signal(signal.SIGKILL)
            wait_until(lambda n=name: any(r.startswith(f"{n} restarted") for r in reports), 60, f"{name} back")
            assert child.process.pid != old_pid
            assert any(r.startswith(f"{name} exited with -9; restarting in 1 s") for r in reports)
            # one, not two: the killed worker stays registered in rq for a while, but it no longer beats
            wait_until(lambda: _workers(stack.api_url) == 1, 90, "a healthy stack with one live worker")
        stack._valkey.terminate()  # SIGKILL Valkey too
        wait_until(lambda: any(r.startswith("Valkey exited") for r in reports), 30, "Valkey to be noticed")
        wait_until(lambda: _workers(stack.api_url) == 1, 90, "the stack healthy again on the same Valkey")
        # the restarted controller (its own process) still advances studies
        auth = {"Authorization": f"Bearer {stack.api_token}"}
        body = {"name": "after the restarts", "setup": 2, "population": 2, "generations": 2}
        study = httpx.post(f"{stack.api_url}/studies", json=body, headers=auth, timeout=30).json()["id"]
        status = lambda: httpx.get(f"{stack.api_url}/studies/{study}", timeout=10).json()["status"]  # noqa: E731
        wait_until(lambda: status() == "finished", 120, "a study to finish")


def test_up_offers_the_worlds_of_its_worlds_directory(tmp_path, capsys):
    worlds = tmp_path / "worlds"
    worlds.mkdir()
    room = (Path(slam_runner.world.builtin.__file__).parent / "qbot2_room.yaml").read_text()
    (worlds / "my_room.yaml").write_text(room.replace("name: qbot2_room", "name: my_room"))
    assert main(["up", "--worlds", str(tmp_path / "nowhere"), "--home", str(tmp_path / "home")]) == 2
    assert "--worlds" in capsys.readouterr().err and not (tmp_path / "home").exists()
    with Stack(
        home=tmp_path / "home", api_port=free_port(), workers=1, redis_url=None, valkey_port=free_port(), worlds=worlds
    ) as stack:
        wait_until(lambda: _workers(stack.api_url) == 1, 90, "the stack's worker")
        auth = {"Authorization": f"Bearer {stack.api_token}"}
        runner = {"name": "simulator", "simulator": {"world": "my_room"}}
        body = {"name": "my room", "setup": 2, "population": 2, "generations": 1, "runner": runner}
        study = httpx.post(f"{stack.api_url}/studies", json=body, headers=auth, timeout=30).json()["id"]
        ended = lambda: httpx.get(f"{stack.api_url}/studies/{study}", timeout=10).json()  # noqa: E731
        status = wait_until(lambda: ended() if ended()["status"] != "running" else None, 120, "the study")
        assert status["status"] == "finished" and status["evaluations"]["failed"] == 0


def test_a_port_with_connections_in_time_wait_is_free_and_a_listening_one_is_not():
    port = free_port()
    server = socket.create_server(("127.0.0.1", port))
    client = socket.create_connection(("127.0.0.1", port))
    accepted, _ = server.accept()
    accepted.close()  # the server side closes first, so its end waits in TIME_WAIT, as a stopped API's do
    client.close()
    with pytest.raises(RuntimeError, match=f"port {port} on 127.0.0.1 is in use"):
        _require_free_port("127.0.0.1", port)  # still listening
    server.close()
    _require_free_port("127.0.0.1", port)  # only TIME_WAIT left: uvicorn would bind it, so may we


def test_a_busy_valkey_is_waited_for_not_doubled_and_the_api_says_503(tmp_path):
    """The attack: `EVAL "while true do end" 0` for a while, then SCRIPT KILL (issue: a worker credential is
    not a key to the house). Supervision must neither start a second Valkey on the port nor die."""
    with _supervised(tmp_path) as (stack, reports, supervisor):
        wait_until(lambda: _workers(stack.api_url) == 1, 90, "a healthy stack")
        spinner = redis.Redis.from_url(stack.redis_url)
        busy = threading.Thread(target=lambda: _quietly(spinner.eval, "while true do end", 0), daemon=True)
        busy.start()
        wait_until(lambda: any("does not answer" in r for r in reports), 60, "the supervisor to notice")
        answer = httpx.get(f"{stack.api_url}/studies", timeout=60)
        assert answer.status_code == 503 and answer.headers["content-type"] == "application/problem+json"
        redis.Redis.from_url(stack.redis_url).script_kill()
        wait_until(lambda: any(r == "Valkey answers again" for r in reports), 60, "Valkey to answer again")
        assert not [r for r in reports if "exited" in r or "supervisor:" in r], reports
        assert supervisor.is_alive()
        worker = next(c for c in stack._children if c.name == "worker-0")
        worker.process.send_signal(signal.SIGKILL)  # supervision still works afterwards
        wait_until(lambda: any(r.startswith("worker-0 restarted") for r in reports), 60, "the worker back")


def _quietly(call, *args) -> None:
    with contextlib.suppress(redis.RedisError):  # the script killed: its caller gets an error, as an attacker's
        call(*args)
