import json
import subprocess
import sys

import numpy as np
import pytest

from slam_runner import Recording, make_recording, simulate
from slam_runner.backends.mimic.likelihood import adjusted_likelihood, loop_hypothesis, predict
from slam_runner.maps.files import decode_pgm
from slam_runner.world.model import WorldError, load_world

SEEDS = range(6)


def median_ate(params: dict, odometry: str = "kobuki") -> float:
    """The typical run's ATE: a median, so that one broken run (a wrong closure, which any parameter may tip
    into or out of a run) does not decide a parameter's effect."""
    runs = [simulate(params, mode="noisy", odometry=odometry, seed=s) for s in SEEDS]
    return float(np.median([run.ground_truth.ate_m for run in runs]))


def test_identical_inputs_give_a_byte_identical_map_also_in_another_process():
    kwargs = {"world": "roboticslab", "mode": "noisy", "odometry": "kobuki", "seed": 4}
    a = simulate({"Vis/MinInliers": 12}, **kwargs)
    b = simulate({"Vis/MinInliers": 12}, **kwargs)
    assert a.pgm_bytes() == b.pgm_bytes()
    code = (
        "import sys; from slam_runner import simulate; "
        "sys.stdout.buffer.write(simulate({'Vis/MinInliers': 12}, world='roboticslab', mode='noisy', "
        "odometry='kobuki', seed=4).pgm_bytes())"
    )
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, check=True).stdout
    assert other == a.pgm_bytes()


def test_a_different_seed_in_noisy_mode_gives_a_different_map():
    a = simulate({}, mode="noisy", odometry="kobuki", seed=1)
    b = simulate({}, mode="noisy", odometry="kobuki", seed=2)
    assert a.pgm_bytes() != b.pgm_bytes()
    assert a.true_path != b.true_path


def test_deterministic_mode_fixes_the_world_noise_and_lets_parameters_change_the_route():
    a = simulate({}, mode="deterministic", odometry="kobuki", seed=1)
    b = simulate({}, mode="deterministic", odometry="kobuki", seed=1)
    c = simulate({"Kp/MaxDepth": 0.3}, mode="deterministic", odometry="kobuki", seed=1)
    assert a.pgm_bytes() == b.pgm_bytes()
    assert c.true_path != a.true_path  # no closures → a different estimate → a different route


@pytest.mark.parametrize("depth", [0.1, 0.3, 0.4])
def test_kp_max_depth_at_or_below_0_4_m_yields_no_visual_loop_closures(depth):
    for odometry in ("gazebo", "kobuki"):
        result = simulate({"Kp/MaxDepth": depth}, mode="noisy", odometry=odometry, seed=3)
        assert result.ground_truth.closures_accepted == 0
        assert result.stats["bad_signatures"] == result.stats["frames"]
    assert simulate({}, mode="noisy", odometry="kobuki", seed=3).ground_truth.closures_accepted > 0


def test_kp_max_depth_zero_means_no_limit():
    for odometry in ("gazebo", "kobuki"):
        unlimited = simulate({"Kp/MaxDepth": 0.0}, mode="noisy", odometry=odometry, seed=2)
        beyond_range = simulate({"Kp/MaxDepth": 10.0}, mode="noisy", odometry=odometry, seed=2)
        assert unlimited.pgm_bytes() == beyond_range.pgm_bytes()
        assert unlimited.ground_truth == beyond_range.ground_truth


def test_with_kobuki_odometry_depth_moves_the_error_and_the_inlier_gate_and_rehearsal_barely_do():
    """As real RTAB-Map on the rendered images: a closure carries ~100 inliers or more, so a gate of 10–20
    rarely decides one, while a short Kp/MaxDepth leaves nothing to close on (bench/calibrate.py)."""
    depth = median_ate({"Kp/MaxDepth": 1.0}) - median_ate({"Kp/MaxDepth": 4.0})
    inliers = abs(median_ate({"Vis/MinInliers": 20}) - median_ate({"Vis/MinInliers": 10}))
    rehearsal = abs(median_ate({"Mem/RehearsalSimilarity": 0.0}) - median_ate({"Mem/RehearsalSimilarity": 1.0}))
    assert depth > 0.01  # a centimetre or more of ATE across the range (4.7 cm over these seeds)
    assert inliers < 0.5 * depth and rehearsal < 0.2 * depth


def test_replay_rebuilds_the_back_end_only_and_the_recording_travels_as_json():
    recording = make_recording("roboticslab", "gazebo", seed=1)
    again = Recording.model_validate_json(recording.model_dump_json())
    assert again == recording and again.frames > 10
    a = simulate({"Kp/MaxDepth": 1.0}, mode="replay", recording=again, seed=0)
    b = simulate({"Kp/MaxDepth": 4.0}, mode="replay", recording=recording, seed=0)
    assert a.true_path[0] == b.true_path[0] and a.ground_truth.exploration_time_s == b.ground_truth.exploration_time_s
    assert a.ground_truth.closures_accepted < b.ground_truth.closures_accepted
    with pytest.raises(ValueError, match="recording is of roboticslab/gazebo"):
        simulate({}, mode="replay", odometry="kobuki", recording=recording)


def test_the_map_is_the_room():
    result = simulate({}, mode="deterministic", odometry="gazebo", seed=0)
    image = decode_pgm(result.pgm_bytes())
    assert image.shape == (400, 400) and set(np.unique(image)) <= {0, 205, 254}
    gt = result.ground_truth
    assert gt.coverage > 0.9 and gt.occupied_precision > 0.95 and gt.occupied_recall > 0.9
    assert 30 < result.metrics.coverage_m2 < 45  # a 6 m × 6 m room (36 m²) plus wall cells
    assert result.stats["stop_reason"] == "no frontier left"


def test_unknown_parameters_and_modes_are_clear_errors():
    with pytest.raises(ValueError, match="unknown RTAB-Map parameter"):
        simulate({"Vis/MinInlier": 10})
    with pytest.raises(ValueError, match="unknown mode"):
        simulate({}, mode="fast")
    with pytest.raises(ValueError, match="unknown odometry model"):
        simulate({}, odometry="perfect")


def test_a_user_world_file_runs_and_a_bad_one_is_a_clear_error(tmp_path):
    good = tmp_path / "corridor.yaml"
    good.write_text(
        "name: corridor\ninterior_m: [8.0, 2.5]\nstart: [1.0, 1.25, 0]\n"
        "textures: {brick: {features_per_m2: 40, tile_m: 0.9}, wood: {features_per_m2: 50}}\n"
        "objects:\n  - {kind: box, at: [6.0, 0.4], size_m: [0.8, 0.5], height_m: 1.0, texture: wood}\n"
    )
    result = simulate({}, world=str(good), mode="noisy", seed=1)
    assert result.world == str(good) and result.metrics.coverage_m2 > 10
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\ninterior_m: [4, 4]\nstart: [9, 9, 0]\ntextures: {brick: {features_per_m2: 9}}\n")
    with pytest.raises(WorldError, match=r"bad\.yaml.*outside the interior"):
        load_world(bad)
    bad.write_text(
        "name: x\ninterior_m: [4, 4]\nstart: [1, 1, 0]\ntextures: {}\n"
        "objects: [{kind: sofa, at: [1, 1], texture: cloth}]\n"
    )
    with pytest.raises(WorldError, match=r"bad\.yaml"):
        load_world(bad)
    with pytest.raises(WorldError, match="no such world"):
        load_world(tmp_path / "missing.yaml")


def test_identical_objects_look_identical_and_tables_are_legs_at_the_scan_plane():
    from slam_runner.sensors.features import build_feature_bank

    world = load_world("roboticslab")
    bank = build_feature_bank(world)
    # the two bookshelves share their words; the three tables share theirs
    shelves = [p for p in world.parts if "books" in p.layout]
    assert len({p.layout for p in shelves}) == 1 and len(shelves) == 2
    assert len(np.unique(bank.word)) < bank.word.size
    plane = world.segments_at_height(0.30)
    tops = [p for p in world.parts if p.layout.endswith("/top")]
    assert all(p.z_min > 0.30 for p in tops) and plane.shape[0] < world.segments.shape[0]


def test_run_command_writes_the_four_files(tmp_path):
    out = tmp_path / "run"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "mogaslam.cli",
            "run",
            "--world",
            "roboticslab",
            "--mode",
            "deterministic",
            "--odometry",
            "kobuki",
            "--seed",
            "1",
            "--param",
            "Vis/MinInliers=12",
            "--out",
            str(out),
        ],
        check=True,
        capture_output=True,
    )
    assert {p.name for p in out.iterdir()} == {"map.pgm", "map.yaml", "map.png", "metrics.json"}
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["params"] == {"Vis/MinInliers": 12} and "ate_m" in metrics["ground_truth"]
    assert (out / "map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_likelihood_adjustment_is_rtabmaps_over_the_nodes_that_share_a_word():
    """Rtabmap::adjustLikelihood: mean and deviation (n − 1) of the non-zero scores only; the rest count 1."""
    score = np.array([0.0, 0.0, 0.0, 0.0, 0.2, 0.2, 0.2, 0.8])
    likelihood, virtual = adjusted_likelihood(score)
    mean, std = 0.35, 0.3  # of 0.2, 0.2, 0.2, 0.8 (over all eight: 0.8 would weigh 3.1, the new place 1.7)
    assert likelihood == pytest.approx([1, 1, 1, 1, 1, 1, 1, (0.8 - (std - 1e-4)) / mean])
    assert virtual == pytest.approx(mean / std + 1)
    assert adjusted_likelihood(np.zeros(3))[1] == 2.0  # nothing shared: RTAB-Map's fallback


def test_the_loop_hypothesis_is_the_likeliest_node_valued_as_all_loop_hypotheses_together():
    """RTAB-Map 0.23.8 compares 1 − P(virtual place) with Rtabmap/LoopThr, not the likeliest node's own share."""
    posterior = np.array([0.02, 0.06, 0.04])  # no node alone reaches 0.11; together they are 0.12
    assert loop_hypothesis(posterior, 0.88, 0.11) == (1, pytest.approx(0.12))
    assert loop_hypothesis(posterior, 0.90, 0.11) == (None, pytest.approx(0.10))
    assert loop_hypothesis(np.array([0.5]), 0.5, 0.11) == (None, 0.5)  # a single hypothesis is rejected


def test_the_bayes_prediction_keeps_every_places_mass_and_normalises_its_column_as_rtabmap_does():
    """BayesFilter::normalize: a place's column sums to 1 − 0.1 over its neighbours, 0.1 to the new place."""
    end, middle = np.zeros(12), np.zeros(12)
    end[0], middle[6] = 1.0, 1.0
    assert predict(end, 0.0)[0][:3] == pytest.approx([0.36, 0.30, 0.16])  # one-sided: 0.9 already
    assert predict(middle, 0.0)[0][5:8] == pytest.approx(np.array([0.30, 0.36, 0.30]) * 0.9 / 1.44, rel=1e-3)
    previous = 0.3 * end + 0.3 * middle
    predicted, virtual = predict(previous, 0.4)
    assert predicted.sum() + virtual == pytest.approx(1.0)
    assert virtual == pytest.approx(0.4 * 0.9 + 0.6 * 0.1)
