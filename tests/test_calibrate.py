"""bench/calibrate.py end to end on a small grid: both back-ends, the table, the JSON, the figure, the cache
(needs real RTAB-Map: skipped where it is not installed; CI installs it); the benches' run cache and a later
verification's held-out seeds."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from slam_runner.backends.rtabmap.locate import find_rtabmap

ROOT = Path(__file__).resolve().parent.parent
INSTALLED = find_rtabmap()


def _bench_module(name: str):
    """A bench script as a module (the benches import each other by bare name, from bench/)."""
    sys.path.insert(0, str(ROOT / "bench"))
    try:
        return __import__(name)
    finally:
        sys.path.remove(str(ROOT / "bench"))


def calibrate(tmp_path: Path, out: Path) -> subprocess.CompletedProcess:
    assert INSTALLED is not None
    env = {**os.environ, "MOGASLAM_HOME": str(tmp_path / "home"), "MOGASLAM_RTABMAP_PREFIX": str(INSTALLED.prefix)}
    argv = [
        sys.executable, str(ROOT / "bench" / "calibrate.py"), "--worlds", "qbot2_room", "--setups", "noisy",
        "--sets", "2", "--no-thesis-sets", "--seeds", "2", "--out", str(out),
    ]  # fmt: skip
    return subprocess.run(argv, env=env, capture_output=True, text=True, timeout=900, check=True)


def test_calibrate_compares_both_back_ends_and_reuses_real_runs(tmp_path: Path) -> None:
    if INSTALLED is None:
        if os.environ.get("CI"):
            pytest.fail("RTAB-Map must be installed in CI (.ci/run runs `mogaslam rtabmap install`)")
        pytest.skip("RTAB-Map is not installed")
    first = calibrate(tmp_path, tmp_path / "a")
    assert "qbot2_room / noisy  (3 sets" in first.stdout
    for line in ("n_c", "n_e", "eta", "ate_cm", "mimic", "rtabmap"):
        assert any(row.split()[:1] == [line] for row in first.stdout.splitlines()), line
    report = json.loads((tmp_path / "a" / "calibration.json").read_text())
    runs = report["runs"]
    assert len(runs) == 3 * 2 * 2 and not any("failed" in r for r in runs)
    real = [r for r in runs if r["backend"] == "rtabmap"]
    assert all(r["words_per_frame"] > 50 and r["nodes"] > 5 for r in real)  # RTAB-Map's own statistics
    assert (tmp_path / "a" / "calibration-qbot2_room.png").stat().st_size > 10_000
    cached = sorted((tmp_path / "home" / "calibration").glob("*.json"))
    assert len(cached) == len(real)
    second = calibrate(tmp_path, tmp_path / "b")  # every real run is now read from the cache
    again = json.loads((tmp_path / "b" / "calibration.json").read_text())["runs"]
    key = lambda r: (r["backend"], r["set"], r["seed"])  # noqa: E731
    assert sorted(map(key, again)) == sorted(map(key, runs))
    by_key = {key(r): r for r in runs}
    assert all(r["seconds"] == by_key[key(r)]["seconds"] for r in again if r["backend"] == "rtabmap")
    assert sorted((tmp_path / "home" / "calibration").glob("*.json")) == cached
    assert second.stdout.count("qbot2_room / noisy") == 1


def test_a_cached_real_run_is_keyed_by_real_rtabmaps_back_end_and_not_by_the_mimics():
    names = {path.relative_to(ROOT / "slam_runner").as_posix() for path in _bench_module("calibrate").real_sources()}
    assert {"backends/rtabmap/backend.py", "backends/gmapping/backend.py", "maps/grid.py", "runs/rtabmap.py"} <= names
    assert not {n for n in names if n.startswith("backends/mimic/")} and "runs/mimic.py" not in names


def test_the_run_cache_keeps_runs_of_two_worlds_apart_and_a_task_without_one_is_the_benchs_world(tmp_path):
    cache = _bench_module("verify").RunCache(tmp_path)
    task = {"backend": "mimic", "params": {}, "seed": 3}
    paths = {w: cache._path({**task, "world": w}) for w in ("roboticslab", "twin_shelves")}
    assert paths["roboticslab"] != paths["twin_shelves"]
    assert cache._path(task) == paths["roboticslab"]  # the runs cached before tasks named their world


def test_a_later_verification_draws_seeds_apart_from_the_studies_and_every_earlier_verification():
    tuning = _bench_module("tuning")
    used = set(range(1000))
    first, second = tuning.verification_seeds(1, 40, used), tuning.verification_seeds(2, 60, used)
    assert len(set(second)) == 60 and not set(second) & (used | set(first))
    assert tuning.verification_seeds(1, 20, used) == first[:20]  # a smaller first verification is a prefix
    assert tuning.verification_seeds(2, 60, used) == second


def test_the_racing_benchs_modelled_loop_space_is_rtabmap_loop_without_the_genes_the_mimic_lacks():
    from ga import ParameterSpace
    from slam_runner import MIMIC_PARAMETERS

    racing = _bench_module("racing")
    loop, modelled = ParameterSpace.preset("rtabmap-loop"), racing.space("loop-modelled")
    assert set(modelled.names) == {n for n in loop.names if n in MIMIC_PARAMETERS}
    assert "Rtabmap/LoopThr" in modelled.names and "Grid/RangeMax" not in modelled.names
    assert racing.space("loop").names == loop.names
    assert modelled.defaults() == {n: v for n, v in loop.defaults().items() if n in MIMIC_PARAMETERS}


def test_the_tuning_bench_pools_each_methods_pairs_with_a_rivals_over_the_study_seeds():
    tuning = _bench_module("tuning")
    ate = {0: [0.02, 0.05, 0.03, 0.04, 0.06, 0.01], 1: [0.10, 0.02, 0.07, 0.03, 0.05, 0.08]}
    values = {("random", s): {"ate": a} for s, a in ate.items()}
    values |= {("tpe", s): {"ate": [v - 0.01 for v in a]} for s, a in ate.items()}
    values[("nsga2", 0)] = {"ate": ate[0]}  # a method with one study seed only is not pooled
    pooled = tuning._pooled_against(values, [0, 1])
    assert set(pooled) == {"tpe"}
    assert pooled["tpe"]["n"] == 12 and abs(pooled["tpe"]["difference_mean"] + 0.01) < 1e-12
    assert pooled["tpe"]["verdict"] == "better"
    assert tuning._pooled_against(values, [0]) == {}  # one study: the per-study rows say it all
    against_tpe = tuning._pooled_against(values, [0, 1], rival="tpe")
    assert set(against_tpe) == {"random"} and abs(against_tpe["random"]["difference_mean"] - 0.01) < 1e-12
    assert against_tpe["random"]["verdict"] == "worse"
