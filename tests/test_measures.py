"""Truth measures (slam_runner.truth.measures): every one a loss, the source pair only where a source map is at hand,
and the reason a study cannot have one."""

from __future__ import annotations

from slam_runner.truth.groundtruth import GroundTruth, MapAgreement, SourceAgreement
from slam_runner.truth.measures import TRUTH_MEASURES, missing_need, run_measures

TRUTH = dict(
    ate_m=0.05, ate_aligned_m=0.02, final_error_m=0.1, occupied_precision=0.9, occupied_recall=0.8, free_iou=0.7,
    ghost_wall_cells=3, coverage=0.95, closures_accepted=4, closures_rejected=1, closures_wrong=1,
    exploration_time_s=100.0,
)  # fmt: skip


def test_every_measure_is_a_loss_of_its_ground_truth():
    measures = run_measures(GroundTruth(**TRUTH))
    assert measures == {
        "ate": 0.05,
        "ate_aligned": 0.02,
        "occupied_error": 1 - 0.9,
        "missed_occupied": 1 - 0.8,
        "free_iou_loss": 1 - 0.7,
        "wrong_closures": 1.0,
        "coverage_loss": 1 - 0.95,
        "broken_runs": 1.0,  # a wrong closure broke it
    }
    assert set(measures) | {"source_error", "source_missed"} == set(TRUTH_MEASURES)


def test_a_run_is_broken_by_a_wrong_closure_or_an_ate_above_10_cm():
    def broken(**change: float) -> float:
        return run_measures(GroundTruth(**{**TRUTH, **change}))["broken_runs"]

    assert broken(closures_wrong=0) == 0.0
    assert broken(closures_wrong=0, ate_m=0.11) == 1.0
    assert broken(closures_wrong=2, ate_m=0.01) == 1.0
    assert "broken_runs" not in run_measures(GroundTruth(**{**TRUTH, "ate_m": float("nan")}))  # no path, no verdict


def test_the_source_pair_is_the_aligned_agreement_with_the_source_map():
    aligned = MapAgreement(occupied_precision=0.85, occupied_recall=0.75, free_iou=0.6)
    source = SourceAgreement(occupied_precision=0.5, occupied_recall=0.4, free_iou=0.3, aligned=aligned)
    measures = run_measures(GroundTruth(**TRUTH, source_map=source))
    assert (measures["source_error"], measures["source_missed"]) == (1 - 0.85, 1 - 0.75)


def test_what_a_study_cannot_measure_says_why():
    assert missing_need("ate", "simulator", "roboticslab") is None
    assert missing_need("n_c", "my_robot", "roboticslab") is None  # a proxy: any runner
    assert "knows the truth" in missing_need("ate", "my_robot", "roboticslab")
    assert "has none" in missing_need("source_error", "simulator", "roboticslab")
    assert missing_need("source_error", "simulator", "tb3_office") is None  # built in, with its source map
    assert missing_need("source_error", "rtabmap_sim", "my_building") is None  # a worker's file: its worker says
    assert "an inline world" in missing_need("source_missed", "simulator", None)
