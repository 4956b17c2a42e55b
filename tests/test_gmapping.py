"""Real GMapping (openslam_gmapping) on the simulated TurtleBot3: the bridge's round trip, the parameters reaching
GMapping, a crash and a hang as failures with their reasons, a study through the service. Skipped only where the
build is absent (CI builds it: .ci/run runs `mogaslam gmapping install`)."""

from __future__ import annotations

import dataclasses
import os
import signal
import stat
import textwrap
from pathlib import Path

import httpx
import numpy as np
import pytest
from conftest import finish, post, wait_until

from slam_runner import simulate
from slam_runner.backends.gmapping.bridge import GmappingBridge, GmappingFailed
from slam_runner.backends.gmapping.install import install
from slam_runner.backends.gmapping.locate import BRIDGE, GmappingInstall, find_gmapping
from slam_runner.backends.gmapping.params import WRAPPER_PARAMETERS, gmapping_parameters
from slam_runner.process import RunFailed
from slam_runner.sensors.platform import LDS_01

INSTALLED = find_gmapping()
SHORT_S = 12.0
ROOM = dict(world="qbot2_room", mode="noisy", odometry="real", time_cap_s=SHORT_S, backend="gmapping")


@pytest.fixture(scope="module")
def gmapping() -> GmappingInstall:
    if INSTALLED is None:
        if os.environ.get("CI"):
            pytest.fail("GMapping must be installed in CI (.ci/run runs `mogaslam gmapping install`)")
        pytest.skip("GMapping is not installed (mogaslam gmapping install --src openslam_gmapping-*-src.tar.gz)")
    return INSTALLED


def _init(bridge: GmappingBridge, **changes) -> str:
    values = gmapping_parameters(changes, LDS_01.range_max_m)
    return bridge.init(
        {k: v for k, v in values.items() if k not in WRAPPER_PARAMETERS},
        seed=1, beams=LDS_01.beams, angle_increment=LDS_01.increment_rad, range_max_m=LDS_01.range_max_m,
    )  # fmt: skip


def test_a_second_install_does_nothing(gmapping, capsys):
    install(None, prefix=gmapping.prefix)
    assert "nothing to do" in capsys.readouterr().out


def test_the_bridge_round_trip_in_a_square_room(gmapping, tmp_path):
    """Scans of a 4 m square room from a robot driving ahead: GMapping keeps the best particle near the odometry,
    draws the walls, and leaves map_saver's files and its trajectory."""
    bearings = LDS_01.bearings()
    with GmappingBridge(gmapping) as bridge:
        assert "openslam_gmapping" in _init(bridge)
        for step in range(12):
            x = 0.1 * step
            reach_x = np.where(np.cos(bearings) > 0, (2.0 - x) / np.cos(bearings), (-2.0 - x) / np.cos(bearings))
            reach_y = np.abs(2.0 / np.where(np.sin(bearings) == 0, 1e-9, np.sin(bearings)))
            ranges = np.minimum(np.abs(reach_x), reach_y)
            ranges = np.where(ranges > LDS_01.range_max_m, LDS_01.range_max_m, ranges)
            reply = bridge.scan(1e6 + step * 0.5, np.array([x, 0.0, 0.0]), ranges, want_map=step == 11)
        assert reply.grid is not None and reply.grid.occupied.sum() > 100
        assert np.hypot(*(reply.best_pose[:2] - [1.1, 0.0])) < 0.2
        trajectory = bridge.finish(tmp_path)
    assert len(trajectory) >= 2 and np.all(np.diff(trajectory["stamp"]) > 0)
    assert (tmp_path / "map.pgm").read_bytes().startswith(b"P5\n# CREATOR: mogaslam-gmapping-bridge")
    assert "resolution: 0.05" in (tmp_path / "map.yaml").read_text()


def test_a_run_is_made_by_gmapping_and_measured_like_any_other(gmapping):
    result = simulate({}, seed=2, **ROOM)
    assert result.pgm_bytes().startswith(b"P5\n# CREATOR: mogaslam-gmapping-bridge (openslam_gmapping)")
    assert result.stats["backend"].startswith("gmapping") and result.stats["platform"] == "turtlebot3"
    assert result.stats["nodes"] >= 3 and result.stats["scans"] > result.stats["scans_processed"] > 0
    assert len(result.estimated_path) == len(result.true_path) == result.stats["nodes"]
    assert result.objectives["n_e"] > 0 and 0 < result.objectives["eta"] < 1
    truth = result.ground_truth
    assert truth.ate_m < 0.3 and 0.5 < truth.occupied_precision <= 1 and truth.coverage > 0.3


def test_the_same_seed_gives_the_same_map(gmapping):
    """GMapping's sampling is drand48, seeded from the run's seed: runs repeat exactly."""
    few = {"particles": 20}  # any set repeats; fewer particles run faster
    first, again = simulate(few, seed=3, **ROOM), simulate(few, seed=3, **ROOM)
    assert first.map_pgm_zlib == again.map_pgm_zlib and first.estimated_path == again.estimated_path


def test_parameters_reach_gmapping_and_change_the_map(gmapping):
    default = simulate({}, seed=4, **ROOM)
    coarse = simulate({"delta": 0.1}, seed=4, **ROOM)
    assert (default.metrics.resolution_m, coarse.metrics.resolution_m) == (0.05, 0.1)
    short = simulate({"maxUrange": 1.0}, seed=4, **ROOM)  # only the first metre of each beam draws the map
    assert short.metrics.free_cells < 0.8 * default.metrics.free_cells


def test_an_unknown_or_malformed_parameter_is_refused_by_name(gmapping):
    with pytest.raises(ValueError, match=r"unknown GMapping parameter.*Vis/MinInliers"):
        simulate({"Vis/MinInliers": 3}, seed=1, **ROOM)
    with GmappingBridge(gmapping) as bridge, pytest.raises(GmappingFailed, match="unknown GMapping parameter: nope"):
        bridge._request(1, b"nope\t1")
    with pytest.raises(ValueError, match="setups 2 and 3"):
        simulate({}, seed=1, **{**ROOM, "mode": "replay"})
    with pytest.raises(ValueError, match="maps with the turtlebot3, not the turtlebot2"):
        simulate({}, seed=1, platform="turtlebot2", **ROOM)


def _fake(tmp_path: Path, script: str) -> GmappingInstall:
    bridge = tmp_path / "prefix" / "bin" / BRIDGE
    bridge.parent.mkdir(parents=True)
    bridge.write_text("#!/bin/sh\n" + textwrap.dedent(script))
    bridge.chmod(bridge.stat().st_mode | stat.S_IEXEC)
    return GmappingInstall(tmp_path / "prefix")


def test_a_crashing_bridge_is_a_failure_with_its_reason(gmapping, tmp_path):
    fake = _fake(tmp_path, "echo 'particles gone' >&2\nkill -SEGV $$\n")
    with GmappingBridge(fake) as bridge, pytest.raises(GmappingFailed, match=r"signal SIGSEGV.*particles gone"):
        _init(bridge)
    assert issubclass(GmappingFailed, RunFailed)


def test_a_hung_bridge_is_killed_at_its_deadline(gmapping):
    with GmappingBridge(gmapping, timeout_s=3) as bridge:
        os.kill(bridge._process.pid, signal.SIGSTOP)
        with pytest.raises(GmappingFailed, match="did not answer within 3 s"):
            _init(bridge)
        assert bridge._process.poll() is not None


def _study(**extra) -> dict:
    return {
        "name": "real GMapping",
        "setup": 3,
        "space": "gmapping",
        "population": 2,
        "generations": 1,
        "seed": 5,
        "runner": {
            "name": "gmapping_sim",
            "simulator": {"world": "qbot2_room", "odometry": "real", "time_cap_s": SHORT_S},
        },
        "evaluation_timeout_s": 300,
        "retries": 0,
        **extra,
    }


def test_a_study_on_real_gmapping_through_the_service_and_its_export(gmapping, processes):
    _, url = processes.api()
    processes.workers(2, url)
    offered = wait_until(lambda: httpx.get(f"{url}/workers").json(), 60, "workers")
    assert all("gmapping_sim" in w["runners"] for w in offered)
    study = post(f"{url}/studies", json=_study()).json()["id"]
    status = finish(url, study, timeout_s=600)
    assert status["status"] == "finished" and status["evaluations"]["failed"] == 0
    last = httpx.get(f"{url}/studies/{study}/generations/0").json()
    assert all(m["objectives"]["n_c"] > 0 and 0 < m["objectives"]["eta"] < 1 for m in last["members"])
    exported = httpx.get(f"{url}/studies/{study}/export", params={"format": "gmapping-params"})
    assert exported.status_code == 200 and "particles: " in exported.text and "maxUrange: 3.0" in exported.text
    wrong = httpx.get(f"{url}/studies/{study}/export", params={"format": "rtabmap-ini"})
    assert wrong.status_code == 409 and "format" in wrong.text  # valid, but the study tunes GMapping


def test_a_bridge_crash_in_a_study_is_recorded_and_the_worker_lives(gmapping, processes, tmp_path):
    fake = _fake(tmp_path, "kill -SEGV $$\n")
    _, url = processes.api()
    worker = processes.worker(MOGASLAM_GMAPPING_PREFIX=str(fake.prefix))
    wait_until(lambda: httpx.get(f"{url}/workers").json(), 60, "the worker")
    study = post(f"{url}/studies", json=_study()).json()["id"]
    status = finish(url, study, timeout_s=300)
    assert status["status"] == "failed" and worker.poll() is None
    assert "GMapping bridge exited with signal SIGSEGV" in status["reason"]


def test_gmapping_studies_are_checked_at_the_door(processes):
    _, url = processes.api()
    for change, says in (
        ({"space": "rtabmap"}, "gmapping_sim takes GMapping's parameters only"),
        ({"setup": 1}, "gmapping_sim runs setups 2 and 3"),
        ({"runner": {"name": "gmapping_sim", "simulator": {"platform": "turtlebot3", "odometry": "kobuki"}}},
         "odometry 'kobuki' is not the turtlebot3's"),
        ({"runner": {"name": "gmapping_sim", "simulator": {"odometry": "kobuki"}}},
         "odometry 'kobuki' is not the turtlebot3's"),
        ({"runner": {"name": "rtabmap_sim", "simulator": {"platform": "turtlebot3"}}, "space": "rtabmap"},
         "rtabmap_sim on the turtlebot3 maps from its LiDAR alone: Mem/RehearsalSimilarity, Kp/MaxDepth, "
         "Vis/MinInliers act(s) on camera images only"),
        ({"runner": {"name": "simulator", "simulator": {"platform": "turtlebot3"}}, "space": "rtabmap"},
         "runner simulator maps with the turtlebot2, not the turtlebot3"),
        ({"runner": {"name": "simulator"}, "space": "rtabmap-lidar"},
         "the simulator runner's mimic does not model Icp/MaxCorrespondenceDistance, Icp/VoxelSize"),
    ):  # fmt: skip
        refused = post(f"{url}/studies", json=_study(**change))
        assert refused.status_code == 422 and says in refused.text, refused.text


def test_the_lds_01_sees_all_around_within_its_range_and_noise():
    """The TurtleBot3's LiDAR in a world: 360 beams, a return only between 0.12 and 3.5 m, its range error about
    its datasheet's bound (σ = 2.5 % beyond 0.5 m)."""
    from slam_runner.sensors.scan import lidar_scan
    from slam_runner.world.model import load_world

    world = load_world("qbot2_room")
    plane = world.segments_at_height(LDS_01.height_m)
    pose = world.start_pose
    exact_lidar = dataclasses.replace(LDS_01, near_m=0.0, far_fraction=0.0)
    exact = lidar_scan(exact_lidar, pose, plane, np.random.default_rng(0))
    noisy = np.array([lidar_scan(LDS_01, pose, plane, np.random.default_rng(s)) for s in range(30)])
    assert exact.shape == (360,) and np.isfinite(exact).mean() > 0.5
    seen = np.isfinite(exact)
    assert (exact[seen] >= LDS_01.range_min_m).all() and (exact[seen] <= LDS_01.range_max_m).all()
    far = seen & (exact > 1.0) & np.isfinite(noisy).all(axis=0)
    relative = (noisy[:, far] - exact[far]) / exact[far]
    assert 0.015 < relative.std() < 0.035
    assert abs(np.degrees(LDS_01.bearings()[180] - LDS_01.bearings()[179]) - 1.0) < 1e-9
