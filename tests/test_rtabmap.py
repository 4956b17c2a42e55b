"""Real RTAB-Map 0.23.8 in the loop: the bridge, the thesis's reprocess command, studies through the service.

Skipped where `mogaslam rtabmap install` has not run; in CI (.ci/run installs it) a missing build fails.
"""

from __future__ import annotations

import os
import re
import signal
import stat
import textwrap
from pathlib import Path

import httpx
import numpy as np
import pytest
from conftest import finish, post, wait_until

from slam_runner import simulate
from slam_runner.backends.rtabmap.bridge import Bridge, BridgeFailed
from slam_runner.backends.rtabmap.database import read_saved_graph
from slam_runner.backends.rtabmap.install import install
from slam_runner.backends.rtabmap.locate import (
    BRIDGE,
    MACHINE_PREFIX,
    RtabmapInstall,
    RtabmapMissing,
    find_rtabmap,
    require_rtabmap,
)
from slam_runner.backends.rtabmap.params import bridge_parameters, check_names
from slam_runner.backends.rtabmap.tools import G2_MAP, export, g2_map, reprocess, reprocess_argv
from slam_runner.maps.files import read_rtabmap_g2_pgm
from slam_runner.process import RunFailed
from slam_runner.runs.result import RunResult
from slam_runner.runs.rtabmap import BRIDGES

INSTALLED = find_rtabmap()
SHORT_S = 12.0  # simulated seconds: a dozen keyframes, enough for a map


@pytest.fixture(scope="module")
def rtabmap() -> RtabmapInstall:
    if INSTALLED is None:
        if os.environ.get("CI"):
            pytest.fail("RTAB-Map must be installed in CI (.ci/run runs `mogaslam rtabmap install`)")
        pytest.skip("RTAB-Map is not installed (mogaslam rtabmap install --src rtabmap-0.23.8-src.tar.gz)")
    return INSTALLED


def test_a_second_install_does_nothing(rtabmap, capsys):
    install(prefix=rtabmap.prefix)
    assert "nothing to do" in capsys.readouterr().out


def test_bridge_round_trip_makes_rtabmap_maps(rtabmap, tmp_path):
    result = simulate(
        {}, backend="rtabmap", world="qbot2_room", mode="noisy", odometry="kobuki", seed=2, time_cap_s=SHORT_S
    )
    assert result.stats["backend"] == "rtabmap 0.23.8"
    assert result.pgm_bytes().startswith(b"P5\n# CREATOR: mogaslam-rtabmap-bridge (RTAB-Map 0.23.8)")
    assert result.occupancy().occupied.sum() == result.metrics.occupied_cells  # RTAB-Map's file, as measured
    assert result.stats["nodes"] >= 5 and result.stats["words_per_frame"] > 100
    assert result.metrics.coverage_m2 > 5 and result.objectives["n_e"] > 0
    assert 0 < result.objectives["eta"] < 1 and 0 < result.objectives["eta_canvas"] < result.objectives["eta"]
    truth = result.ground_truth  # RTAB-Map may close a wrong loop: the plumbing is checked, not the quality
    assert truth.ate_m >= 0 and 0 < truth.occupied_precision <= 1 and truth.exploration_time_s > 0
    assert len(result.estimated_path) == len(result.true_path) == result.stats["nodes"]


def _result_of(run: RunResult) -> dict:
    """A run's result without what measures the machine (its wall time, its timings)."""
    return run.model_dump(exclude=RunResult.MACHINE_FIELDS)


def test_a_run_is_the_same_map_in_a_fresh_bridge_and_in_one_that_served_runs_before(rtabmap):
    """Kobuki odometry on a route that closes loops, where TORO's edge order and FLANN's kd-trees decided the
    poses: the same run gives the same result in a new bridge, in the pooled bridge after another run with other
    parameters, and in a new bridge again."""
    run = dict(backend="rtabmap", world="roboticslab", mode="noisy", odometry="kobuki", seed=1, time_cap_s=40)
    BRIDGES.close_all()
    fresh = simulate({}, **run)
    simulate({"Kp/MaxDepth": 2.0, "Vis/MinInliers": 25}, **run)
    (bridge,) = BRIDGES.idle().values()
    reused = simulate({}, **run)
    assert BRIDGES.idle() == {rtabmap: bridge}  # the same bridge process served it
    BRIDGES.close_all()
    fresh_again = simulate({}, **run)
    assert fresh.ground_truth.closures_accepted > 0
    assert _result_of(fresh) == _result_of(reused) == _result_of(fresh_again)


def test_real_closures_are_traced_with_rtabmaps_own_figures(rtabmap):
    """Kobuki odometry in roboticslab closes loops: each accepted one carries the statistics of the frame that
    accepted it (its hypothesis, matched words, RANSAC's inliers, the optimisation's error ratio)."""
    result = simulate({}, backend="rtabmap", world="roboticslab", mode="noisy", odometry="kobuki", seed=0)
    records = result.closure_records
    assert records and [(r.older, r.newer) for r in records] == result.closures
    assert sum(r.wrong for r in records) == result.ground_truth.closures_wrong
    traced = [r for r in records if r.evidence]
    assert traced and all(r.older < r.newer for r in records)
    for r in traced:
        e = r.evidence
        assert (
            0 < e["Loop/Visual_inliers/"] <= e["Loop/Visual_matches/"] and e["Loop/Optimization_max_error_ratio/"] >= 0
        )
    assert any(r.kind == "global" and r.evidence["Loop/Highest_hypothesis_value/"] >= 0.11 for r in traced)


def test_in_twin_shelves_the_defaults_take_one_twin_for_the_other_and_a_tighter_optimisation_check_refuses_it(
    rtabmap,
):
    """The repeated-structure world: with the launch's values real RTAB-Map registers one twin against its
    sibling — a global closure 0.9 m off, the twins' spacing, with many inliers — and the optimisation check passes
    it (its error ratio under `RGBD/OptimizeMaxError` 3.0), breaking the map; at 2.0 the check refuses it."""
    run = {"backend": "rtabmap", "world": "twin_shelves", "mode": "noisy", "odometry": "kobuki", "seed": 2}
    defaults, tighter = simulate({}, **run), simulate({"RGBD/OptimizeMaxError": 2.0}, **run)
    wrong = [r for r in defaults.closure_records if r.wrong]
    assert wrong and all(r.kind == "global" for r in wrong)
    for r in wrong:
        assert abs(np.hypot(*r.offset_m) - 0.9) < 0.05
        assert 2.0 < r.evidence["Loop/Optimization_max_error_ratio/"] < 3.0 and r.evidence["Loop/Visual_inliers/"] >= 20
    assert defaults.ground_truth.ate_m > 0.3
    assert tighter.ground_truth.closures_wrong == 0 and tighter.ground_truth.ate_m < 0.1


def test_a_run_says_where_its_time_went(rtabmap):
    result = simulate(
        {}, backend="rtabmap", world="qbot2_room", mode="noisy", odometry="kobuki", seed=2, time_cap_s=SHORT_S
    )
    t = result.timings
    assert t["render_s"] > 0 and t["rtabmap_s"] > 0 and t["rtabmap_features_s"] > 0 and t["bridge_exchange_s"] > 0
    assert t["rtabmap_s"] <= t["bridge_exchange_s"]  # RTAB-Map's own time is inside the exchange it answers
    parts = ("render_s", "scan_s", "plan_s", "bridge_encode_s", "bridge_exchange_s", "bridge_decode_s", "python_s")
    assert sum(t[p] for p in parts) <= result.duration_s
    assert {"per_node_first_tenth_s", "per_node_middle_tenth_s", "per_node_last_tenth_s"} <= set(t)


def test_parameters_reach_rtabmap_and_change_the_map(rtabmap):
    runs = [
        simulate(
            params,
            backend="rtabmap",
            world="roboticslab",
            mode="deterministic",
            odometry="gazebo",
            seed=0,
            time_cap_s=SHORT_S,
        )
        for params in ({"Kp/MaxDepth": 4.0}, {"Kp/MaxDepth": 0.3})
    ]
    # 0.3 m leaves no keypoint with depth (Gazebo's depth starts at 0.4 m): no words, every signature bad
    assert runs[0].stats["words_per_frame"] > 100 and runs[1].stats["words_per_frame"] == 0


def test_unknown_or_malformed_parameter_names_are_refused(rtabmap):
    with pytest.raises(ValueError, match=r"unknown RTAB-Map 0\.23\.8 parameter.*Vis/NoSuchThing"):
        check_names({"Vis/NoSuchThing": 1}, rtabmap)
    with pytest.raises(ValueError, match="not an RTAB-Map parameter name"):
        check_names({"-help": 1}, rtabmap)
    with Bridge(rtabmap) as bridge, pytest.raises(BridgeFailed, match=r"unknown RTAB-Map 0\.23\.8 parameter: Kp/Nope"):
        bridge.init(bridge_parameters({"Kp/Nope": 1}))
    for smuggled in ({"Vis/MinInliers": "15\nbridge/database\t/tmp/x.db"}, {"bridge/database": "/tmp/x.db"}):
        with Bridge(rtabmap) as bridge, pytest.raises(ValueError, match="plain, one-line text"):
            bridge.init(bridge_parameters({}) | smuggled)


def test_reprocess_argv_is_the_thesis_command(rtabmap, tmp_path):
    params = {"Vis/MinInliers": 12, "Kp/MaxDepth": 2.5}
    argv = reprocess_argv(str(rtabmap.binary("rtabmap-reprocess")), params, tmp_path / "in.db", tmp_path / "o.db")
    assert argv[1:] == [
        "-g2",
        "--Kp/MaxDepth",
        "2.5",
        "--Vis/MinInliers",
        "12",
        str(tmp_path / "in.db"),
        str(tmp_path / "o.db"),
    ]


def test_setup_1_runs_the_real_rtabmap_reprocess(rtabmap):
    result = simulate(
        {"Vis/MinInliers": 12},
        backend="rtabmap",
        world="qbot2_room",
        mode="replay",
        odometry="gazebo",
        seed=0,
        time_cap_s=SHORT_S,
    )
    assert result.stats["map_from"] == "rtabmap-reprocess -g2 -db"
    assert result.stats["nodes"] >= 5 and result.metrics.coverage_m2 > 5
    assert result.ground_truth.ate_m >= 0 and 0 < result.objectives["eta"] < 1


def test_the_output_database_holds_the_map_and_graph_the_tools_write(rtabmap, tmp_path):
    """What setup 1 reads from out.db is what `-g2`'s PGM and `rtabmap-export --map --poses` say: the same cells
    the same way up, at export's origin, and poses within a tenth of a millimetre of export's re-optimised ones."""
    from slam_runner.runs.rtabmap import installed_tools, recording_database

    database = recording_database("qbot2_room", "gazebo", 0, SHORT_S, rtabmap)
    tools = installed_tools(rtabmap)
    (tmp_path / "pgm").mkdir(), (tmp_path / "db").mkdir()
    reprocess(tools, {}, database, tmp_path / "pgm", g2=True)
    exported = export(tools, tmp_path / "pgm", "export", poses=True)
    reprocess(tools, {}, database, tmp_path / "db", g2=True, into_database=True)
    saved = read_saved_graph(tmp_path / "db" / "output.db")

    assert not (tmp_path / "db" / G2_MAP).exists()
    assert np.array_equal(saved.occupancy.grid, exported.grid)
    assert np.array_equal(saved.occupancy.grid, g2_map(tmp_path / "pgm", exported.resolution_m).grid)
    assert np.allclose(saved.occupancy.origin_m, exported.origin_m, atol=1e-6)
    export_poses = {}
    for line in (tmp_path / "pgm" / "export_poses.txt").read_text().splitlines()[1:]:
        stamp, x, y, *_, node = (float(v) for v in line.split())
        export_poses[int(node)] = (stamp, x, y)
    assert sorted(export_poses) == sorted(saved.poses)
    for node, (stamp, x, y) in export_poses.items():
        assert np.hypot(*(saved.poses[node][:2] - (x, y))) < 1e-4
        assert abs(saved.stamps[node] - stamp) < 1e-3


def test_g2_map_is_read_by_its_raw_grey_values(tmp_path):
    image = np.full((4, 5), 89, np.uint8)
    image[1, 1:4], image[2, 1:4] = 178, 0
    path = tmp_path / "o_map.pgm"
    path.write_bytes(b"P5\n5 4\n255\n" + image.tobytes())
    occupancy = read_rtabmap_g2_pgm(path, 0.05)
    assert occupancy.occupied.sum() == 3 and occupancy.free.sum() == 3
    assert occupancy.free[1, 1:4].all() and occupancy.occupied[2, 1:4].all()  # the image's rows as they are


# --- RTAB-Map on a TurtleBot3's LiDAR alone --------------------------------------------------------------------

TB3 = dict(backend="rtabmap", platform="turtlebot3", world="roboticslab", mode="noisy", odometry="real", seed=1)


def test_rtabmap_maps_from_a_turtlebot3s_lidar_alone_and_its_parameters_reach_it(rtabmap):
    """No images and no camera reach RTAB-Map (no visual words at all); the map is RTAB-Map's own, made from the
    LDS-01's scans; with the TurtleBot3 launch alone it closes no loop (one-to-one proximity needs words or an
    odometry guess), with one-to-many proximity over merged scans it does; the grid's range changes the map; a
    run repeats exactly."""
    run = simulate({}, time_cap_s=2 * SHORT_S, **TB3)
    assert run.pgm_bytes().startswith(b"P5\n# CREATOR: mogaslam-rtabmap-bridge (RTAB-Map 0.23.8)")
    assert run.stats["words_per_frame"] == 0 and run.stats["dictionary_size"] == 0
    assert run.stats["nodes"] >= 10 and run.metrics.coverage_m2 > 10 and 0 < run.objectives["eta"] < 1
    assert len(run.estimated_path) == len(run.true_path) == run.stats["nodes"]
    assert run.ground_truth.closures_accepted == 0
    merged = simulate({"RGBD/ProximityPathMaxNeighbors": 10}, time_cap_s=2 * SHORT_S, **TB3)
    assert merged.ground_truth.closures_accepted > 0
    near = simulate({"Grid/RangeMax": 1.0}, time_cap_s=2 * SHORT_S, **TB3)
    assert near.metrics.coverage_m2 < 0.5 * run.metrics.coverage_m2
    assert _result_of(simulate({}, time_cap_s=2 * SHORT_S, **TB3)) == _result_of(run)


def test_the_lidar_space_starts_from_rtabmaps_own_defaults(rtabmap):
    """space rtabmap-lidar's defaults are the installed library's (its --parameters table), none set by the
    TurtleBot3 launch: the baseline a study compares with is RTAB-Map as that launch runs it."""
    import subprocess

    from ga.space import RTABMAP_LIDAR
    from slam_runner.backends.launch import TURTLEBOT3_SCAN

    listing = subprocess.run(
        [str(rtabmap.binary(BRIDGE)), "--parameters"], capture_output=True, text=True, env=rtabmap.env(), check=True
    ).stdout
    table = dict(line.split("\t", 1) for line in listing.splitlines() if line)
    for gene in RTABMAP_LIDAR.genes:
        assert gene.name not in TURTLEBOT3_SCAN
        assert float(table[gene.name]) == pytest.approx(gene.default), gene.name


def test_the_loop_space_starts_from_the_launch_and_otherwise_from_rtabmaps_own_defaults(rtabmap):
    """space rtabmap-loop's defaults: the demo launch's value where it sets one, else the installed library's;
    every gene a parameter of its table (real RTAB-Map takes them all)."""
    import subprocess

    from ga.space import RTABMAP_LOOP
    from slam_runner.backends.launch import DEMO_TURTLEBOT_MAPPING

    listing = subprocess.run(
        [str(rtabmap.binary(BRIDGE)), "--parameters"], capture_output=True, text=True, env=rtabmap.env(), check=True
    ).stdout
    table = dict(line.split("\t", 1) for line in listing.splitlines() if line)
    for gene in RTABMAP_LOOP.genes:
        expected = DEMO_TURTLEBOT_MAPPING.get(gene.name, table[gene.name])
        assert float({"true": 1, "false": 0}.get(expected, expected)) == pytest.approx(gene.default), gene.name


def test_setup_1_on_the_turtlebot3_reprocesses_a_lidar_recording(rtabmap):
    result = simulate({"Icp/MaxCorrespondenceDistance": 0.1}, **{**TB3, "mode": "replay"}, time_cap_s=SHORT_S)
    assert result.stats["map_from"] == "rtabmap-reprocess -g2 -db"
    assert result.stats["recording"].startswith(f"{TB3['world']}-turtlebot3-real-")
    assert result.stats["nodes"] >= 5 and result.metrics.coverage_m2 > 3


# --- failures: a crashed or hung bridge is a failed evaluation, never a dead worker --------------------------


def test_a_stack_with_a_home_of_its_own_finds_the_machines_build(rtabmap, monkeypatch, tmp_path):
    if rtabmap.prefix != MACHINE_PREFIX.expanduser():
        pytest.skip(f"RTAB-Map is installed in {rtabmap.prefix}, not the machine's place {MACHINE_PREFIX}")
    monkeypatch.setenv("MOGASLAM_HOME", str(tmp_path / "another-home"))  # a stack's data, not its builds
    found = find_rtabmap()
    assert found is not None and found.prefix == rtabmap.prefix


def test_a_missing_build_says_where_it_looked_and_names_the_variable(monkeypatch, tmp_path):
    monkeypatch.setenv("MOGASLAM_RTABMAP_PREFIX", str(tmp_path / "empty"))
    assert find_rtabmap() is None
    with pytest.raises(RtabmapMissing) as missing:
        require_rtabmap()
    said = str(missing.value)
    assert str(tmp_path / "empty") in said and "MOGASLAM_RTABMAP_PREFIX" in said and "mogaslam rtabmap install" in said


def _fake_prefix(tmp_path: Path, real: RtabmapInstall, script: str) -> RtabmapInstall:
    """A prefix whose bridge is `script` and whose RTAB-Map tools are the real ones."""
    bin_dir = tmp_path / "prefix" / "bin"
    bin_dir.mkdir(parents=True)
    for tool in ("rtabmap-reprocess", "rtabmap-export"):
        (bin_dir / tool).symlink_to(real.binary(tool))
    (tmp_path / "prefix" / "lib").symlink_to(real.prefix / "lib")
    bridge = bin_dir / BRIDGE
    delegate = f'[ "$1" = --parameters ] && exec {real.binary(BRIDGE)} --parameters\n'  # the name check
    bridge.write_text("#!/bin/sh\n" + delegate + textwrap.dedent(script))
    bridge.chmod(bridge.stat().st_mode | stat.S_IEXEC)
    return RtabmapInstall(tmp_path / "prefix")


def test_a_crashing_bridge_is_a_failure_with_its_reason(rtabmap, tmp_path):
    fake = _fake_prefix(tmp_path, rtabmap, "echo 'segfault coming' >&2\nkill -SEGV $$\n")
    with Bridge(fake) as bridge, pytest.raises(BridgeFailed, match=r"signal SIGSEGV.*segfault coming"):
        bridge.init(bridge_parameters({}))


def test_a_hung_bridge_is_killed_at_its_deadline(rtabmap):
    with Bridge(rtabmap, timeout_s=3) as bridge:
        os.kill(bridge._process.pid, signal.SIGSTOP)  # it can never answer, however fast the machine
        with pytest.raises(BridgeFailed, match="did not answer within 3 s"):
            bridge.init(bridge_parameters({}))
        assert bridge._process.poll() is not None  # and its process group is gone
    assert issubclass(BridgeFailed, RunFailed)


# --- through the service ---------------------------------------------------------------------------------------


def _study(**extra) -> dict:
    return {
        "name": "real RTAB-Map",
        "setup": 3,
        "population": 3,
        "generations": 1,
        "seed": 5,
        "runner": {
            "name": "rtabmap_sim",
            "simulator": {"world": "qbot2_room", "odometry": "kobuki", "time_cap_s": SHORT_S},
        },
        "evaluation_timeout_s": 300,
        "retries": 0,
        **extra,
    }


def test_a_study_on_real_rtabmap_through_the_service(rtabmap, processes):
    _, url = processes.api()
    processes.workers(2, url)
    offered = wait_until(lambda: httpx.get(f"{url}/workers").json(), 60, "workers")
    assert all("rtabmap_sim" in w["runners"] for w in offered)
    study = post(f"{url}/studies", json=_study()).json()["id"]
    status = finish(url, study, timeout_s=600)
    assert status["status"] == "finished" and status["evaluations"]["failed"] == 0
    last = httpx.get(f"{url}/studies/{study}/generations/0").json()
    assert all(m["objectives"]["n_c"] > 0 and 0 < m["objectives"]["eta"] < 1 for m in last["members"])


def test_a_lidar_only_study_on_the_turtlebot3_through_the_service(rtabmap, processes):
    _, url = processes.api()
    processes.workers(1, url)
    wait_until(lambda: httpx.get(f"{url}/workers").json(), 60, "a worker")
    simulator = {"world": "qbot2_room", "platform": "turtlebot3", "odometry": "real", "time_cap_s": SHORT_S}
    spec = _study(space="rtabmap-lidar", population=2, runner={"name": "rtabmap_sim", "simulator": simulator})
    study = post(f"{url}/studies", json=spec).json()["id"]
    status = finish(url, study, timeout_s=600)
    assert status["status"] == "finished" and status["evaluations"]["failed"] == 0
    members = httpx.get(f"{url}/studies/{study}/generations/0").json()["members"]
    assert all(m["objectives"]["n_c"] > 0 and 0 < m["objectives"]["eta"] < 1 for m in members)


def test_a_bridge_crash_in_a_study_is_recorded_and_the_worker_lives(rtabmap, processes, tmp_path):
    fake = _fake_prefix(tmp_path, rtabmap, "kill -SEGV $$\n")
    _, url = processes.api()
    worker = processes.worker(MOGASLAM_RTABMAP_PREFIX=str(fake.prefix))
    wait_until(lambda: httpx.get(f"{url}/workers").json(), 60, "the worker")
    study = post(f"{url}/studies", json=_study()).json()["id"]
    status = finish(url, study, timeout_s=300)
    assert status["status"] == "failed" and worker.poll() is None  # every run crashed: nothing to recommend
    assert "RTAB-Map bridge exited with signal SIGSEGV" in status["reason"]
    record = httpx.get(f"{url}/studies/{study}/generations/0").json()
    errors = [m["error"] for m in record["members"]]
    assert all(m["objectives"] is None for m in record["members"])
    assert all("RTAB-Map bridge exited with signal SIGSEGV" in e for e in errors), errors


@pytest.mark.parametrize("map_source", ["g2", "export"])
def test_the_configured_rtabmap_runner_works_with_the_real_binaries(rtabmap, map_source):
    """The worker-side `kind: rtabmap` runner (thesis setup 1 on any recorded database) against the real tools."""
    from slam_runner.external.commands import RtabmapRunnerConfig, run_rtabmap
    from slam_runner.runs.rtabmap import recording_database

    database = recording_database("qbot2_room", "gazebo", 0, SHORT_S, rtabmap)
    config = RtabmapRunnerConfig(
        kind="rtabmap",
        database=database,
        reprocess=str(rtabmap.binary("rtabmap-reprocess")),
        export=str(rtabmap.binary("rtabmap-export")),
        map_source=map_source,
        timeout_s=300,
    )
    result = run_rtabmap(config, {"Vis/MinInliers": 12, "Kp/MaxDepth": 3.0})
    assert result.metrics.coverage_m2 > 5 and result.objectives["n_e"] > 0


def test_an_exported_ini_is_what_rtabmap_loads(rtabmap, tmp_path):
    """`mogaslam export --format rtabmap-ini` → `rtabmap-reprocess -c FILE`: RTAB-Map runs with those values."""
    import subprocess

    from api.export import render
    from slam_runner.runs.rtabmap import recording_database

    params = {"Vis/MinInliers": 17, "Kp/MaxDepth": 2.5, "Mem/RehearsalSimilarity": 0.42}
    ini = tmp_path / "rtabmap.ini"
    ini.write_text(render(params, "rtabmap-ini", "a test"))
    database = recording_database("qbot2_room", "gazebo", 0, SHORT_S, rtabmap)
    done = subprocess.run(
        [str(rtabmap.binary("rtabmap-reprocess")), "-c", str(ini), str(database), str(tmp_path / "out.db")],
        capture_output=True, text=True, env=rtabmap.env(), cwd=tmp_path, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0 and "Using 3 parameters from config file" in done.stdout
    info = subprocess.run(
        [str(rtabmap.binary("rtabmap-info")), str(tmp_path / "out.db")],
        capture_output=True, text=True, env=rtabmap.env(), timeout=120,
    ).stdout  # fmt: skip
    plain = re.sub(r"\x1b\[[0-9;]*m", "", info)  # rtabmap-info colours its lines: `Name=   value  (default=…)`
    used = dict(re.findall(r"^([A-Za-z]+/[A-Za-z0-9_]+)=\s*(\S+)", plain, flags=re.MULTILINE))
    assert {name: float(used[name]) for name in params} == params
