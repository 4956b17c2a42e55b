"""`mogaslam submit` as a new user meets it: it waits for an API that is starting, says how to start one when none
answers, and Ctrl-C in --watch leaves the study running and says so."""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import httpx
import redis
import yaml
from conftest import API_TOKEN, free_port, post, wait_until
from rq import Worker

from mogaslam.cli import main

SPEC = {"name": "submitted", "setup": 2, "population": 2, "generations": 1, "seed": 5}


def _submit(spec_path, *args: str) -> subprocess.Popen:
    argv = [sys.executable, "-m", "mogaslam.cli", "submit", str(spec_path), "--token", API_TOKEN, *args]
    return subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_submit_waits_for_an_api_that_is_still_starting(processes, tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(SPEC))
    port = free_port()
    processes.worker()  # it registers in Valkey, so the API takes the study as soon as it answers
    connection = redis.Redis.from_url(processes.redis_url)
    wait_until(lambda: Worker.all(connection=connection), 60, "the worker to register")
    submit = _submit(spec, "--api", f"http://127.0.0.1:{port}", "--wait-for-api", "120")
    _, url = processes.api(port)  # started after submit: `mogaslam up & mogaslam submit …`
    out, err = submit.communicate(timeout=150)
    assert submit.returncode == 0, err
    study = out.split("submitted study ")[1].split()[0]
    assert httpx.get(f"{url}/studies/{study}").status_code == 200


def test_up_and_submit_started_together_on_a_new_home_just_work(tmp_path):
    """The README's `mogaslam up & mogaslam submit …`: the API is not up yet and its token not yet made."""
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(SPEC))
    port, env = free_port(), {**os.environ, "MOGASLAM_HOME": str(tmp_path / "new-home")}
    env.pop("MOGASLAM_TOKEN", None)
    env.pop("REDIS_URL", None)  # the stack's own Valkey, as for a new user
    up_argv = [sys.executable, "-m", "mogaslam.cli", "up", "--port", str(port), "--workers", "1"]
    up = subprocess.Popen([*up_argv, "--valkey-port", str(free_port())], env=env, start_new_session=True,
                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    try:
        submit = subprocess.run(
            [sys.executable, "-m", "mogaslam.cli", "submit", str(spec), "--api", f"http://127.0.0.1:{port}", "--watch"],
            env=env, capture_output=True, text=True, timeout=240,
        )  # fmt: skip
        assert submit.returncode == 0, submit.stderr
        assert "submitted study" in submit.stdout and "[finished]" in submit.stdout
    finally:
        os.killpg(up.pid, signal.SIGINT)
        up.wait(timeout=60)


def test_with_no_api_it_says_how_to_start_one(tmp_path, capsys):
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(SPEC))
    nobody = f"http://127.0.0.1:{free_port()}"
    assert main(["submit", str(spec), "--api", nobody, "--wait-for-api", "0.5"]) == 2
    err = capsys.readouterr().err
    assert f"no mogaslam API answers at {nobody}" in err and "start one with `mogaslam up`" in err
    assert "(waited 0 s)" in err or "(waited 1 s)" in err
    assert main(["status", "--api", nobody]) == 2  # every command says the same, without waiting
    assert "start one with `mogaslam up`" in capsys.readouterr().err


def test_ctrl_c_in_watch_leaves_the_study_running_and_says_how_to_watch_it_again(processes, tmp_path):
    _, url = processes.api()
    processes.workers(1, url)
    spec = tmp_path / "long.yaml"
    spec.write_text(yaml.safe_dump({**SPEC, "name": "long", "setup": 3, "population": 4, "generations": 500}))
    watching = _submit(spec, "--api", url, "--watch")
    first = watching.stdout.readline() + watching.stdout.readline()  # its size, then "submitted study ID"
    study = first.split("submitted study ")[1].split()[0]
    watching.send_signal(signal.SIGINT)
    _, err = watching.communicate(timeout=60)
    assert watching.returncode == 130
    assert f"study {study} goes on running" in err and f"mogaslam status {study} --watch" in err
    assert f"mogaslam cancel {study}" in err and "Traceback" not in err
    assert httpx.get(f"{url}/studies/{study}").json()["status"] == "running"
    post(f"{url}/studies/{study}/cancel")
    wait_until(lambda: httpx.get(f"{url}/studies/{study}").json()["status"] == "cancelled", 60, "the cancel")
