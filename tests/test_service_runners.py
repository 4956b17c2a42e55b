"""Runners configured on the worker's machine, through the whole service."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import httpx
import yaml
from conftest import REAL_MAPS, finish, mogaslam_run_template, needs_real_maps, post, wait_until

RUN = mogaslam_run_template("noisy")
HANG_TIMEOUT_S = 5
"""Odd candidates hang for good; even ones copy a map made beforehand (a bare Python start, ~0.05 s), so no
candidate that should succeed comes anywhere near the timeout, however busy the machine."""
ETA_FROM_METRICS = {"file": "{out}/metrics.json", "pattern": '"eta": (?P<eta>[0-9.e-]+)'}
HANG_ODD = textwrap.dedent("""
    import shutil, subprocess, sys, time
    if int(sys.argv[1]) % 2:
        subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])
        time.sleep(600)
    shutil.copytree(sys.argv[2], sys.argv[3], dirs_exist_ok=True)
""")


def _made_map(tmp_path: Path) -> Path:
    """One real `mogaslam run`'s output (map.pgm, map.yaml, metrics.json), made once, before any timeout runs."""
    out = tmp_path / "made-map"
    argv = [a.format(seed=1, out=out, param={"Vis/MinInliers": 15, "Kp/MaxDepth": 4.0}) for a in RUN]
    subprocess.run(argv, check=True, capture_output=True)
    return out


def _runner_file(tmp_path: Path) -> Path:
    path = tmp_path / "runners.yaml"
    path.write_text(
        yaml.safe_dump(
            {
                "runners": {
                    "mogaslam_cli": {
                        "kind": "command",
                        "command": RUN,
                        "map": "{out}/map.yaml",
                        "eta_from_log": ETA_FROM_METRICS,
                        "timeout_s": 120,
                    },
                    "hangs_on_odd": {
                        "kind": "command",
                        "command": [sys.executable, "-c", HANG_ODD, "{candidate}", str(_made_map(tmp_path)), "{out}"],
                        "map": "{out}/map.yaml",
                        "eta_from_log": ETA_FROM_METRICS,
                        "timeout_s": HANG_TIMEOUT_S,
                    },
                }
            }
        )
    )
    return path


def _study(runner: str, **extra) -> dict:
    return {
        "name": f"via {runner}",
        "setup": 2,
        "population": 4,
        "generations": 2,
        "seed": 4,
        "runner": {"name": runner},
        "evaluation_timeout_s": 60,
        "retries": 0,
        **extra,
    }


def test_command_runners_through_the_service(processes, tmp_path):
    _, url = processes.api()
    runners = str(_runner_file(tmp_path))
    processes.worker("--runners", runners)
    processes.worker("--runners", runners)
    wait_until(lambda: len(httpx.get(f"{url}/workers").json()) == 2, 60, "the workers")
    workers = httpx.get(f"{url}/workers").json()
    assert all(w["runners"] == ["hangs_on_odd", "mogaslam_cli"] for w in workers)  # only what its file configures

    study = post(f"{url}/studies", json=_study("mogaslam_cli", population=2)).json()["id"]
    status = finish(url, study, timeout_s=120)
    assert status["status"] == "finished" and status["evaluations"]["failed"] == 0
    last = httpx.get(f"{url}/studies/{study}/generations/1").json()
    assert all(m["objectives"]["n_c"] > 0 for m in last["members"])

    # a hung command is killed at its timeout, recorded as failed, and the study goes on
    hung = post(f"{url}/studies", json=_study("hangs_on_odd", generations=1, population=2)).json()["id"]
    status = finish(url, hung, timeout_s=180)
    assert status["status"] == "finished"
    record = httpx.get(f"{url}/studies/{hung}/generations/0").json()
    failed = [m for m in record["members"] if m["objectives"] is None]
    assert failed and all(m["candidate"] % 2 for m in failed)
    errors = [m["error"] for m in failed]
    assert all(f"timed out after {HANG_TIMEOUT_S} s (process group killed)" in e for e in errors), errors
    assert [m["objectives"] is None for m in record["members"]] == sorted(
        m["objectives"] is None for m in record["members"]
    )


def test_runners_no_worker_offers_and_commands_over_http_are_refused(processes):
    _, url = processes.api()
    response = post(f"{url}/studies", json=_study("gazebo_vm"))
    assert response.status_code == 409  # valid, but no live worker offers it (yet)
    problem = response.json()
    assert problem["errors"][0]["field"] == "runner.name"
    assert "no live worker offers runner 'gazebo_vm'" in problem["detail"] and "simulator" in problem["detail"]
    sneaky = _study("mogaslam_cli")
    sneaky["runner"]["command"] = ["rm", "-rf", "/"]
    response = post(f"{url}/studies", json=sneaky)
    assert response.status_code == 422 and response.json()["errors"][0]["field"] == "runner.command"


@needs_real_maps
def test_a_study_runs_on_a_world_from_the_workers_directory(processes, tmp_path):
    from slam_runner.world.from_map import derive_world_file

    worlds = tmp_path / "worlds"
    worlds.mkdir()
    derive_world_file(REAL_MAPS / "tb3_world.yaml", worlds / "hexagon.yaml")
    _, url = processes.api()
    processes.worker("--worlds", str(worlds))
    wait_until(lambda: httpx.get(f"{url}/workers").json(), 60, "the worker")
    on_disk = {"name": "simulator", "simulator": {"world": "hexagon", "odometry": "kobuki"}}
    small = _study("simulator", population=2, generations=1)
    study = post(f"{url}/studies", json={**small, "runner": on_disk})
    status = finish(url, study.json()["id"], timeout_s=180)
    assert status["status"] == "finished" and status["evaluations"]["failed"] == 0

    elsewhere = {"name": "simulator", "simulator": {"world": "not_on_this_machine"}}
    missing = post(f"{url}/studies", json={**small, "runner": elsewhere})
    ended = finish(url, missing.json()["id"], timeout_s=180)
    assert ended["status"] == "failed" and "'not_on_this_machine' is neither built in" in ended["reason"]
    record = httpx.get(f"{url}/studies/{missing.json()['id']}/generations/0").json()
    assert all("'not_on_this_machine' is neither built in" in m["error"] for m in record["members"])

    for path in ("../hexagon", "/etc/passwd", "worlds/hexagon.yaml"):  # a name, never a path
        refused = post(f"{url}/studies", json={**small, "runner": {"simulator": {"world": path}}})
        assert refused.status_code == 422 and "runner.simulator.world" in refused.text
