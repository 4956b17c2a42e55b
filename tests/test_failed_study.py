"""A study whose every evaluation of a generation failed is `failed`, with its reason, everywhere a user looks:
the engine stops it, the API's status says why, the report and the CLI say so, and no figure is drawn from nothing."""

from __future__ import annotations

import httpx
from conftest import API_TOKEN, finish, post
from test_engine import OBJECTIVES, config

from ga import Evaluation, ask, start, tell
from mogaslam.cli import main

NOWHERE = {"name": "simulator", "simulator": {"world": "not_here"}}
"""A world no worker has: every attempt fails with the same reason."""


def test_the_engine_stops_a_study_whose_whole_generation_failed_and_says_the_commonest_reason():
    state = start(config(generations=5))
    while not state.finished:
        failures = [
            Evaluation.failure(r, "UnknownWorld: world 'not_here'" if r.candidate % 4 else "a crash")
            for r in ask(state)
        ]
        state = tell(state, failures)
    assert state.generation == 0 and len(state.history) == 1  # stopped after generation 0, not bred from failures
    attempts = len(state.pool or []) + sum(len(v) for v in state.evaluations.values())
    assert attempts > 0
    assert state.stopped is not None and state.stopped.startswith("every evaluation of generation 0 failed")
    assert "commonest reason" in state.stopped and "UnknownWorld: world 'not_here'" in state.stopped


def test_a_generation_with_one_success_goes_on():
    state = start(config(generations=2))
    requests = ask(state)
    results = [Evaluation.failure(r, "broken") for r in requests[1:]]
    results.append(Evaluation.success(requests[0], dict.fromkeys(OBJECTIVES, 1.0)))
    state = tell(state, results)
    while ask(state):
        state = tell(state, [Evaluation.failure(r, "broken") for r in ask(state)])
    assert state.stopped is None and state.generation == 1


def test_a_failed_study_says_why_in_its_status_report_cli_and_figures(processes, capsys):
    _, url = processes.api()
    processes.workers(1, url)
    spec = {"name": "nowhere", "setup": 3, "population": 2, "generations": 3, "retries": 0, "runner": NOWHERE}
    study = post(f"{url}/studies", json=spec).json()["id"]
    status = finish(url, study)
    assert status["status"] == "failed" and status["generations_done"] == 1
    assert "every evaluation of generation 0 failed" in status["reason"] and "not_here" in status["reason"]
    listed = httpx.get(f"{url}/studies").json()
    assert next(s for s in listed if s["id"] == study)["reason"] == status["reason"]

    report = httpx.get(f"{url}/studies/{study}/report", params={"format": "md"}).text
    assert "## This study failed" in report and "not_here" in report
    assert "No generation has finished yet" not in report and "reports none" not in report
    assert "Too few evaluations to tell: 0 succeeded" in report

    cli = ["--api", url, "--token", API_TOKEN]
    assert main(["status", study, *cli]) == 0
    out = capsys.readouterr().out
    assert "[failed]" in out and "  failed: every evaluation of generation 0 failed" in out
    assert main(["status", study, "--watch", *cli]) == 1  # a watch of a failed study ends non-zero

    for name in ("fittest", "pareto", "hypervolume", "parameters"):
        png = httpx.get(f"{url}/studies/{study}/plots/{name}.png", timeout=60)
        assert png.headers["content-type"] == "image/png" and len(png.content) < 20_000, name  # a one-line notice
    assert post(f"{url}/studies/{study}/verifications", json={"seeds": 2}).status_code == 409
