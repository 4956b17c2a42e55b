"""Reports, figures and validation runs of a finished study, over HTTP."""

from __future__ import annotations

import subprocess
import sys
import time

import httpx
import numpy as np
import pytest
from conftest import API_TOKEN, REAL_MAPS, finish, needs_real_maps, post, wait_until
from scipy.stats import spearmanr

from mogaslam.cli import main


def test_report_figures_and_validation_of_a_finished_study(processes, capsys, tmp_path):
    _, url = processes.api()
    processes.workers(2, url)
    study = post(
        f"{url}/studies",
        json={
            "name": "report",
            "setup": 3,
            "ranking": "sf",
            "switch_every": 2,
            "population": 6,
            "generations": 4,
            "seed": 8,
            "runner": {"name": "simulator", "simulator": {"world": "roboticslab", "odometry": "kobuki"}},
        },
    ).json()["id"]
    finish(url, study)
    _exports_the_fittest(url, study)
    _the_cli_acts_on_it(url, study, capsys, tmp_path)

    report = httpx.get(f"{url}/studies/{study}/report").json()
    roles = {row["role"]: row for row in report["table"]}
    assert set(roles) == {"default", "best", "worst"}
    assert roles["default"]["params"] == {"Mem/RehearsalSimilarity": 0.3, "Kp/MaxDepth": 4.0, "Vis/MinInliers": 15}
    assert roles["default"]["objectives"] and roles["default"]["ground_truth"]["ate_m"] >= 0
    assert report["generation"] == 3 and 0 <= report["converged_generation"] <= 3
    # the proxy-versus-truth numbers come from this study's own evaluations
    evaluations = [
        e
        for cid in range(100)
        for e in (httpx.get(f"{url}/studies/{study}/candidates/{cid}").json().get("evaluations") or [])
    ]
    assert report["evaluations_with_truth"] == len(evaluations) == 2 * 6 * 4
    x = np.array([e["metrics"]["n_e"] for e in evaluations])
    y = np.array([e["ground_truth"]["ate_m"] for e in evaluations])
    rho = next(c["rho"] for c in report["proxy_vs_truth"] if c["proxy"] == "n_e" and c["truth"] == "ATE")
    assert rho == spearmanr(x, y).statistic
    assert len(report["verdicts"]) == 3 and all("tracks" in v for v in report["verdicts"])

    markdown = httpx.get(f"{url}/studies/{study}/report?format=md")
    assert markdown.headers["content-type"].startswith("text/markdown")
    text = markdown.text
    assert "| | Default | Best | Worst |" in text and "## Do the proxies track the truth?" in text
    assert "ATE (truth)" in text
    assert "## Recommended parameters" in text and f"mogaslam export {study}" in text
    best = roles["best"]["candidate"]
    assert f"Best: candidate #{best}, first in generation 3's ranking: the lowest" in text  # SF's rule, in words
    assert any(line.startswith("| Kp/MaxDepth |") and line.endswith("| 4 |") for line in text.splitlines())
    assert report["chosen_by"] and isinstance(report["warnings"], list)

    for name in ("fittest", "pareto", "hypervolume", "parameters", "maps"):
        png = httpx.get(f"{url}/studies/{study}/plots/{name}.png")
        assert png.status_code == 200 and png.content[:4] == b"\x89PNG" and len(png.content) > 5000, name
    assert httpx.get(f"{url}/studies/{study}/plots/nope.png").status_code == 422

    response = post(f"{url}/studies/{study}/validate", json={"repeats": 2})
    assert response.status_code == 202
    validation = response.json()["id"]

    def finished() -> dict | None:
        body = httpx.get(f"{url}/studies/{study}/validations/{validation}").json()
        return body if body["status"] == "finished" else None

    body = wait_until(finished, 60, "the validation")
    assert [row["role"] for row in body["rows"]] == ["default", "best", "worst"]
    assert all(row["runs"] == 2 and row["failed"] == 0 for row in body["rows"])
    assert body["spec"]["runner"]["simulator"]["world"] == "qbot2_room"
    assert all(set(row["mean"]) >= {"n_c", "n_e", "eta", "ate_m"} for row in body["rows"])
    table = httpx.get(f"{url}/studies/{study}/validations/{validation}?format=md").text
    assert "± " in table and "qbot2_room" in table
    bad = post(f"{url}/studies/{study}/validate", json={"runner": {"name": "qbot2"}})
    assert bad.status_code == 409 and bad.json()["errors"][0]["field"] == "runner.name"


def test_a_study_without_finished_generations_cannot_be_validated(processes):
    _, url = processes.api()
    study = post(f"{url}/studies", json={"name": "young", "population": 4, "generations": 2}).json()["id"]
    time.sleep(0.2)
    assert post(f"{url}/studies/{study}/validate", json={}).status_code == 409
    report = httpx.get(f"{url}/studies/{study}/report?format=md").text
    assert "young" in report


def _exports_the_fittest(url: str, study: str) -> None:
    """GET /studies/{id}/export: the last generation's fittest, or a chosen candidate, as RTAB-Map's INI."""
    fittest = httpx.get(f"{url}/studies/{study}/generations").json()[-1]["fittest"]
    params = fittest["params"]
    exported = httpx.get(f"{url}/studies/{study}/export")
    assert exported.status_code == 200 and "rtabmap.ini" in exported.headers["content-disposition"]
    lines = dict(line.split("=", 1) for line in exported.text.splitlines() if "=" in line)
    assert {k.replace("\\", "/"): float(v) for k, v in lines.items()} == pytest.approx(params)
    assert f"candidate {fittest['id']}" in exported.text
    assert httpx.get(f"{url}/studies/{study}/export", params={"candidate": 10**6}).status_code == 404
    bad = httpx.get(f"{url}/studies/{study}/export", params={"format": "exe"})
    assert bad.status_code == 422 and "format" in bad.text


def _the_cli_acts_on_it(url: str, study: str, capsys, tmp_path) -> None:
    """results counts generations from the end; bad --generation, --out and a closed pipe are one line (or
    nothing), never a traceback; cancel and validate are commands."""

    def cli(*argv: str) -> tuple[int, str, str]:
        code = main([*argv, "--api", url, "--token", API_TOKEN])
        out, err = capsys.readouterr()
        assert "Traceback" not in err
        return code, out, err

    assert cli("results", study, "--generation", "-1")[1] == cli("results", study, "--generation", "3")[1]
    code, _, err = cli("results", study, "--generation", "-5")
    assert code == 2 and "generations 0–3 have finished" in err
    a_file = tmp_path / "a-file"
    a_file.write_text("")
    for out in (a_file, a_file / "below", "/proc/mogaslam-report"):
        code, _, err = cli("report", study, "--out", str(out))
        assert code == 2 and len(err.strip().splitlines()) == 1, err
    code, _, err = cli("cancel", study)
    assert code == 2 and "409" in err  # finished: nothing to cancel
    running = post(f"{url}/studies", json={"name": "to cancel", "population": 4, "generations": 50}).json()["id"]
    assert cli("cancel", running)[0] == 0
    assert finish(url, running)["status"] == "cancelled"
    code, out, _ = cli("validate", study, "--repeats", "1", "--wait")
    assert code == 0 and "qbot2_room" in out and "± " in out
    assert "Best against default" in out and "too few runs to tell (1 and 1; at least 2 each)" in out

    reader_gone = subprocess.Popen(
        [sys.executable, "-m", "mogaslam.cli", "report", study, "--api", url],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    reader_gone.stdout.close()  # like `| head` that has already exited: every write meets a closed pipe
    assert reader_gone.wait(timeout=60) == 0 and reader_gone.stderr.read() == b""


def test_a_recommendation_worse_than_the_default_on_the_truth_is_said_in_plain_words():
    from api.report import ReportRow, truth_warnings

    def row(role: str, ate_m: float, precision: float) -> ReportRow:
        truth = {"ate_m": ate_m, "occupied_precision": precision}
        return ReportRow(role=role, candidate=0, params={}, objectives=None, ground_truth=truth)

    worse = truth_warnings([row("default", 0.018, 0.90), row("best", 0.033, 0.80)])
    assert len(worse) == 2 and "3.3 cm (ATE) against the defaults' 1.8 cm" in worse[0]
    assert truth_warnings([row("default", 0.018, 0.90), row("best", 0.019, 0.89)]) == []  # within the margins


def test_a_fittest_that_changed_in_the_last_generation_is_not_called_converged():
    from api.report import Report, ReportRow

    best = ReportRow(role="best", candidate=7, params={"Kp/MaxDepth": 3.0}, objectives=None, ground_truth=None)
    base = {"study": "s", "name": "n", "setup": 2, "ranking": "dr", "objectives": ["n_c"], "generation": 5}
    base |= {"table": [best], "proxy_vs_truth": [], "verdicts": [], "evaluations_with_truth": 0}
    assert (
        "Not converged: the fittest candidate changed in the last generation (5)"
        in Report(**base, converged_generation=5).markdown()
    )
    assert (
        "Converged in generation 2: from generation 2 to the last" in Report(**base, converged_generation=2).markdown()
    )


@needs_real_maps
def test_a_study_on_a_derived_world_reports_the_agreement_with_your_map(tmp_path):
    """A user tuning for their building reads the agreement with their own map first: the report's table
    carries it (aligned on the path) for a derived world's run, and leaves those rows out for a room."""

    from api.report import Report, ReportRow, _truth
    from api.store import EvaluationRecord
    from ga import Evaluation
    from slam_runner import simulate
    from slam_runner.world.from_map import derive_world_file
    from worker.protocol import EvaluationOutcome

    world = tmp_path / "tb3_world.yaml"
    derive_world_file(REAL_MAPS / "tb3_world.yaml", world)

    def truth_of(world_name: str):
        """The report's truth of a run as the worker posts it (worker/runners.py), and the run."""
        run = simulate({}, world=world_name, mode="noisy", odometry="kobuki", seed=1, time_cap_s=30)
        outcome = EvaluationOutcome(objectives=run.objectives, ground_truth=run.ground_truth.model_dump())
        evaluation = Evaluation(candidate=0, generation=0, attempt=0, seed=1, objectives=run.objectives)
        return _truth(EvaluationRecord(evaluation=evaluation, outcome=outcome, recorded_at=0.0)), run

    (derived, run), (room, _) = truth_of(str(world)), truth_of("roboticslab")
    agreement = run.ground_truth.source_map.aligned
    assert derived["occupied_precision_vs_source"] == agreement.occupied_precision
    assert derived["occupied_recall_vs_source"] == agreement.occupied_recall
    assert "occupied_precision_vs_source" not in room and room["ate_m"] > 0

    def table(truth: dict[str, float] | None) -> str:
        best = ReportRow(role="best", candidate=0, params={}, objectives=None, ground_truth=truth)
        base = {"study": "s", "name": "n", "setup": 3, "ranking": "dr", "objectives": ["n_c"], "generation": 1}
        base |= {"table": [best], "proxy_vs_truth": [], "verdicts": [], "evaluations_with_truth": 0}
        return Report(**base, converged_generation=None).markdown()

    precision = f"{derived['occupied_precision_vs_source']:.3f}"
    assert f"| your map: occupied precision (aligned) | {precision} |" in table(derived)
    assert "your map" not in table(room)
