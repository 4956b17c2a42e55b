"""Attacks on authentication that must fail: no token, a wrong one, an empty server token, a worker credential
used on study state, an anonymous Valkey client. Real API processes, a real Valkey with the stack's ACL."""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
from pathlib import Path

import httpx
import pytest
import redis
from conftest import API_TOKEN, AUTH, free_port, healthy, post, wait_until

from mogaslam.client import Client
from mogaslam.embedded import Stack
from worker import keys

SPEC = {"name": "auth", "population": 2, "generations": 1, "seed": 1}


def test_changes_need_the_token_and_reads_are_open_by_default(processes):
    _, url = processes.api()
    anonymous = httpx.post(f"{url}/studies", json=SPEC)
    assert anonymous.status_code == 401 and anonymous.headers["www-authenticate"] == "Bearer"
    assert anonymous.headers["content-type"].startswith("application/problem+json")
    wrong = httpx.post(f"{url}/studies", json=SPEC, headers={"Authorization": f"Bearer {API_TOKEN}x"})
    assert wrong.status_code == 401
    not_bearer = httpx.post(f"{url}/studies", json=SPEC, headers={"Authorization": f"Basic {API_TOKEN}"})
    assert not_bearer.status_code == 401
    study = post(f"{url}/studies", json=SPEC)
    assert study.status_code == 201
    assert httpx.post(f"{url}/studies/{study.json()['id']}/cancel").status_code == 401
    assert httpx.get(f"{url}/studies").status_code == 200 and httpx.get(f"{url}/healthz").status_code == 200
    schema = httpx.get(f"{url}/openapi.json").json()
    assert "HTTPBearer" in schema["components"]["securitySchemes"]


def test_reads_need_the_token_when_the_setting_says_so(processes):
    _, url = processes.api(MOGASLAM_AUTH_READS="true")
    assert httpx.get(f"{url}/studies").status_code == 401
    assert httpx.get(f"{url}/studies", headers=AUTH).status_code == 200
    assert httpx.get(f"{url}/healthz").status_code == 200  # probes stay open


@pytest.mark.parametrize("token", ["", None])
def test_an_api_without_a_token_accepts_no_change(processes, token):
    """Neither an unset nor an empty MOGASLAM_API_TOKEN opens the API (an empty one would match no header)."""
    _, url = processes.api(MOGASLAM_API_TOKEN=token)  # None: the variable is not set at all
    for headers in ({}, {"Authorization": "Bearer"}, {"Authorization": "Bearer x"}, AUTH):
        refused = httpx.post(f"{url}/studies", json=SPEC, headers=headers)
        assert refused.status_code == 401 and "accepts no changes" in refused.json()["detail"]


def test_the_stack_keeps_its_secrets_private_and_valkey_closed(tmp_path):
    home = tmp_path / "home"
    with Stack(home=home, api_port=free_port(), workers=1, redis_url=None, valkey_port=free_port()) as stack:
        secrets_file = home / "credentials.json"
        assert stat.S_IMODE(secrets_file.stat().st_mode) == 0o600
        assert stat.S_IMODE((home / "valkey" / "users.acl").stat().st_mode) == 0o600
        port = int(stack.redis_url.rsplit(":", 1)[1].split("/")[0])
        anonymous = redis.Redis(host="127.0.0.1", port=port)
        assert anonymous.ping()  # the only thing it may do
        with pytest.raises(redis.exceptions.NoPermissionError):
            anonymous.get(keys.STUDIES)
        worker = redis.Redis.from_url(stack.worker_url)
        with pytest.raises(redis.exceptions.NoPermissionError):
            worker.set(keys.study_state("x"), "{}")  # a worker credential cannot write a study...
        with pytest.raises(redis.exceptions.NoPermissionError):
            worker.zrange(keys.STUDIES, 0, -1)  # ...nor read one
        with pytest.raises(redis.exceptions.NoPermissionError):
            worker.flushall()
        worker.set(keys.job_beat("worker", "probe"), "1", ex=5)  # the keys a job writes are its own

        client = Client(stack.api_url, token=stack.api_token)
        study = client.submit(SPEC)
        wait_until(lambda: client.study(study)["status"] == "finished", 120, "the study")
        assert client.study(study)["evaluations"]["failed"] == 0
        controller = redis.Redis.from_url(stack.redis_url)
        denied = {(entry["username"], entry["object"]) for entry in controller.acl_log()}
        probes = {("worker", keys.study_state("x")), ("worker", keys.STUDIES), ("worker", "flushall")}
        probes |= {("default", "get"), ("default", "client|setinfo")}  # the anonymous client's, redis-py's hello
        assert denied <= probes  # only this test's probes: the stack's own worker (user `local`) needed nothing
        # beyond its least-privilege rights for a whole study

        env = {**os.environ, "MOGASLAM_HOME": str(home)}
        cli = [sys.executable, "-m", "mogaslam.cli", "submit", str(tmp_path / "spec.yaml"), "--api", stack.api_url]
        (tmp_path / "spec.yaml").write_text("name: from the cli\npopulation: 2\ngenerations: 1\n")
        assert subprocess.run(cli, env=env, capture_output=True, text=True).returncode == 0  # token from the home
        elsewhere = {**env, "MOGASLAM_HOME": str(tmp_path / "empty")}
        refused = subprocess.run(cli, env=elsewhere, capture_output=True, text=True)
        assert refused.returncode == 2 and "401" in refused.stderr and "Traceback" not in refused.stderr


def test_a_taken_port_or_home_fails_clearly_and_leaves_the_other_stack_alone(tmp_path):
    home = tmp_path / "home"
    with Stack(home=home, api_port=free_port(), workers=1, redis_url=None, valkey_port=free_port()) as first:
        acl = (home / "valkey" / "users.acl").read_text()
        second = Stack(home=home, api_port=free_port(), workers=1, redis_url=None, valkey_port=free_port())
        with pytest.raises(RuntimeError, match="in use by another mogaslam stack"):
            second.start()
        second.stop()  # what `up` does after a failed start: must not touch the first's files
        assert (home / "valkey" / "users.acl").read_text() == acl
        elsewhere = Stack(
            home=tmp_path / "other", api_port=first.api_port, workers=1, redis_url=None, valkey_port=free_port()
        )
        with pytest.raises(RuntimeError, match=f"port {first.api_port} on 127.0.0.1 is in use"):
            elsewhere.start()
        elsewhere.stop()
        assert not (tmp_path / "other" / "valkey").exists()  # it started nothing
        assert httpx.get(f"{first.api_url}/healthz").json()["status"] == "ok"
        cli = [sys.executable, "-m", "mogaslam.cli", "up", "--home", str(home), "--port", str(free_port())]
        refused = subprocess.run(cli, capture_output=True, text=True, timeout=120)
        assert refused.returncode == 2 and "in use by another mogaslam stack" in refused.stderr
        assert "Traceback" not in refused.stderr


def test_a_worker_turned_away_says_why_in_one_line_and_never_prints_its_password(redis_url):
    from urllib.parse import urlsplit

    server = urlsplit(redis_url)
    wrong = server._replace(netloc=f"worker:wrong-secret@{server.hostname}:{server.port}").geturl()
    for url, expected in ((wrong, "authentication refused"), ("http://127.0.0.1:1/0", "redis://")):
        run = subprocess.run(
            [sys.executable, "-m", "mogaslam.cli", "worker", "--url", url, "--burst"],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert run.returncode == 2 and expected in run.stderr, run.stderr
        assert len(run.stderr.strip().splitlines()) == 1 and "Traceback" not in run.stderr
        assert "wrong-secret" not in run.stderr


def test_valkey_listens_beyond_loopback_only_with_passwords(tmp_path):
    from mogaslam.embedded import start_valkey

    with pytest.raises(ValueError, match="only with users and passwords"):
        start_valkey(tmp_path, listen=("10.213.0.1",))
    absent = "203.0.113.77"  # TEST-NET-3: no machine here has it
    up = [sys.executable, "-m", "mogaslam.cli", "up", "--home", str(tmp_path / "home"), "--port", "0"]
    run = subprocess.run([*up, "--valkey-listen", absent], capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and "Traceback" not in run.stderr and len(run.stderr.strip().splitlines()) == 1
    assert f"Valkey did not start: Warning: Could not create server TCP listening socket {absent}" in run.stderr


def test_no_secret_is_on_a_command_line_or_in_ups_output_or_logs(tmp_path):
    """`ps` shows every local user every command line; `up`'s output often goes to a log."""
    home, port = tmp_path / "home", free_port()
    argv = [sys.executable, "-m", "mogaslam.cli", "up", "--home", str(home), "--port", str(port), "--workers", "1"]
    argv += ["--valkey-port", str(free_port()), "--valkey-listen", "127.0.0.2"]
    env = {k: v for k, v in os.environ.items() if k not in ("REDIS_URL", "MOGASLAM_TOKEN")}
    with (tmp_path / "up.out").open("w") as out:
        up = subprocess.Popen(argv, env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        wait_until(lambda: healthy(f"http://127.0.0.1:{port}"), 90, "the stack")
        stored = json.loads((home / "credentials.json").read_text())
        secrets = [v for v in stored.values() if isinstance(v, str)] + list(stored["workers"].values())
        url_file = home / "worker-url-127.0.0.2.txt"
        assert stat.S_IMODE(url_file.stat().st_mode) == 0o600 and stored["worker_password"] in url_file.read_text()
        extra = subprocess.Popen(
            [sys.executable, "-m", "mogaslam.cli", "worker", "--url-file", str(url_file)],
            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
        )  # fmt: skip
        try:
            wait_until(lambda: httpx.get(f"http://127.0.0.1:{port}/healthz").json()["workers"] == 2, 90, "2 workers")
            lines = [p.read_bytes() for p in Path("/proc").glob("[0-9]*/cmdline") if _readable(p)]
            assert not [line for line in lines for s in secrets if s.encode() in line]
        finally:
            os.killpg(extra.pid, signal.SIGKILL)
    finally:
        os.killpg(up.pid, signal.SIGINT)
        up.wait(timeout=60)
    said = (tmp_path / "up.out").read_text()
    assert "--url-file" in said and str(url_file) in said
    for text in [said, *(p.read_text(errors="replace") for p in (home / "logs").glob("*.log"))]:
        assert not [s for s in secrets if s in text]


def _readable(path: Path) -> bool:
    try:
        path.read_bytes()
        return True
    except OSError:  # a process that ended meanwhile
        return False


def test_a_stacks_files_are_its_owners_only(tmp_path):
    """Another user on the machine reads nothing of a stack: home 0700, every file in it 0600 (data, AOF, logs,
    secrets, a study's inline world)."""
    home = tmp_path / "home"
    with Stack(home=home, api_port=free_port(), workers=1, redis_url=None, valkey_port=free_port()) as stack:
        client = Client(stack.api_url, token=stack.api_token)
        room = {"name": "tiny", "interior_m": [4.0, 3.0], "start": [1.0, 1.5, 0.0],
                "textures": {"brick": {"features_per_m2": 20.0}}}  # fmt: skip
        spec = {**SPEC, "runner": {"name": "simulator", "simulator": {"world": room}}}
        study = client.submit(spec)
        wait_until(lambda: client.study(study)["status"] == "finished", 120, "the study")
        assert list((home / "inline-worlds").glob("inline-*.yaml"))  # under the stack's home, not ~/.mogaslam
    assert stat.S_IMODE(home.stat().st_mode) == 0o700
    opened = [p for p in home.rglob("*") if p.is_file() and stat.S_IMODE(p.stat().st_mode) & 0o077]
    assert opened == [], [(str(p), oct(p.stat().st_mode)) for p in opened]


def test_planted_files_are_refused_not_used(tmp_path):
    home = tmp_path / "home"
    home.mkdir()
    target = tmp_path / "precious.txt"
    target.write_text("keep me")
    (home / "stack.lock").symlink_to(target)  # a symlinked lock must not truncate its target
    stack = Stack(home=home, api_port=free_port(), workers=1, redis_url=None, valkey_port=free_port())
    with pytest.raises(RuntimeError, match=r"stack\.lock"):
        stack.start()
    stack.stop()
    assert target.read_text() == "keep me"
    (home / "stack.lock").unlink()
    planted = home / "credentials.json"  # a 0644 credentials file somebody else could have written or read
    planted.write_text(json.dumps({"api_token": "a" * 43, "controller_password": "b" * 43, "worker_password": "c"}))
    planted.chmod(0o644)
    stack = Stack(home=home, api_port=free_port(), workers=1, redis_url=None, valkey_port=free_port())
    with pytest.raises(RuntimeError, match=r"open to other users \(mode 0644\).*chmod 600"):
        stack.start()
    stack.stop()
    assert stat.S_IMODE(planted.stat().st_mode) == 0o644  # left as it was, for its owner to judge
