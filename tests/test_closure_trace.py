"""Accepted closures traced: which nodes, how far off the truth, how far apart the places, the back-end's figures,
and what the two views had in common."""

from __future__ import annotations

import math

import numpy as np
import pytest

from slam_runner import simulate
from slam_runner.backends.rtabmap.backend import NodeFrame, _closure, closure_evidence
from slam_runner.backends.rtabmap.bridge import LoopLink
from slam_runner.runs.world_cache import world_and_bank
from slam_runner.sensors.platform import platform
from slam_runner.sensors.views import camera_pose, render_view, view_overlap
from slam_runner.truth.closures import WRONG_CLOSURE_M, closure_error, judge_closure


def _frame(node: int, truth: tuple[float, float, float]) -> NodeFrame:
    return NodeFrame(node, float(node), np.zeros(3), np.array(truth), np.zeros(0))


def test_a_closures_figures_are_those_of_the_frame_that_made_its_newer_node_and_named_its_older():
    last_ids = [1, 2, 3, 3, 4]
    per_frame = [
        {"Loop/Id/": 0.0},
        {"Loop/Id/": 0.0, "Loop/Visual_inliers/": 99.0},  # no loop: nothing recorded
        {"Loop/Id/": 1.0, "Loop/Visual_inliers/": 21.0, "Loop/Highest_hypothesis_value/": 0.13, "Other/": 5.0},
        {"Loop/Id/": 0.0},
        {"Loop/Id/": 2.0, "Loop/Visual_inliers/": 40.0},
    ]
    found = closure_evidence(last_ids, per_frame)
    assert found == {
        (3, 1): {"Loop/Visual_inliers/": 21.0, "Loop/Highest_hypothesis_value/": 0.13},
        (4, 2): {"Loop/Visual_inliers/": 40.0},
    }


def test_a_link_is_older_to_newer_whichever_way_rtabmap_stored_it_and_judged_by_the_one_rule():
    frames = {1: _frame(1, (0.0, 0.0, 0.0)), 7: _frame(7, (1.0, 0.0, 0.0))}
    evidence = {(7, 1): {"Loop/Visual_inliers/": 30.0}}
    right = LoopLink(source=1, target=7, kind=1, transform=np.array([1.0, 0.0, 0.0]))
    off = LoopLink(source=7, target=1, kind=2, transform=np.array([-1.0, 0.3, 0.0]))  # the truth is (-1, 0, 0)
    good, bad = _closure(right, frames, evidence), _closure(off, frames, evidence)
    assert (good.older, good.newer, good.kind, good.wrong) == (1, 7, "global", False)
    assert good.judgement.error_m == pytest.approx(0.0) and good.evidence == {"Loop/Visual_inliers/": 30.0}
    assert (bad.older, bad.newer, bad.kind, bad.wrong) == (1, 7, "proximity", True)
    assert bad.judgement.error_m == pytest.approx(0.3) and bad.judgement.error_m > WRONG_CLOSURE_M
    assert bad.judgement.offset_xy == pytest.approx((0.0, 0.3))  # node 1 put 0.3 m to the side of its true place


def test_a_closures_error_is_its_offset_from_the_truth_in_metres_and_radians():
    metres, radians = closure_error(np.array([1.0, 0.1, 0.1]), np.array([1.0, 0.0, 0.0]))
    assert metres == pytest.approx(0.1) and radians == pytest.approx(0.1)


def test_a_judgement_says_how_far_the_closure_moves_a_node_in_the_runs_frame():
    """A match that latched onto the twin of an object 1.2 m along +y: it puts the second node 1.2 m off."""
    first, second = np.array([0.0, 0.0, math.pi / 2]), np.array([0.0, 1.0, math.pi / 2])
    judged = judge_closure(np.array([2.2, 0.0, 0.0]), first, second)  # 2.2 m ahead instead of 1 m
    assert judged.wrong and judged.error_m == pytest.approx(1.2) and judged.error_rad == pytest.approx(0.0)
    assert judged.offset_xy == pytest.approx((0.0, 1.2))
    assert not judge_closure(np.array([1.0, 0.0, 0.0]), first, second).wrong


def test_two_views_of_one_place_overlap_and_two_facing_away_share_nothing():
    world, _ = world_and_bank("roboticslab")
    camera = platform("gazebo").require_camera("the Kinect")
    here, nearby, behind = np.zeros(3), np.array([0.3, 0.0, 0.1]), np.array([0.0, 0.0, math.pi])
    views = {
        name: render_view(world, camera, pose)
        for name, pose in (("here", here), ("nearby", nearby), ("behind", behind))
    }
    poses = {
        "here": camera_pose(world, here),
        "nearby": camera_pose(world, nearby),
        "behind": camera_pose(world, behind),
    }

    def overlap(a: str, b: str) -> float:
        return view_overlap(camera, poses[a], views[a], poses[b], views[b])

    assert overlap("here", "here") == pytest.approx(1.0)
    assert overlap("here", "nearby") > 0.8
    assert overlap("here", "behind") == 0.0


def test_the_mimics_closures_are_traced_on_the_path_with_the_figures_rtabmap_would_log():
    result = simulate({}, world="roboticslab", mode="noisy", odometry="kobuki", seed=6, backend="mimic")
    records = result.closure_records
    assert records and [(r.older, r.newer) for r in records] == result.closures
    assert any(r.kind == "global" for r in records) and any(r.kind == "proximity" for r in records)
    path = np.array(result.true_path)
    for r in records:
        e = r.evidence
        assert r.older < r.newer and 15 <= e["Loop/Visual_inliers/"] <= e["Loop/Visual_matches/"]  # Vis/MinInliers
        assert 0 <= e["Loop/Optimization_max_error_ratio/"] <= 3.0  # RGBD/OptimizeMaxError
        assert r.kind == "proximity" or e["Loop/Highest_hypothesis_value/"] >= 0.11  # Rtabmap/LoopThr
        assert r.apart_m == pytest.approx(float(np.hypot(*(path[r.older, :2] - path[r.newer, :2]))))
        assert r.wrong == (r.error_m > WRONG_CLOSURE_M or r.error_deg > 5)
        assert math.hypot(*r.offset_m) == pytest.approx(r.error_m)  # the same translation error, in the run's frame


def test_a_node_is_linked_to_another_once_however_many_frames_rehearsal_merges_into_it():
    """Rtabmap.cpp tries proximity only with nodes `!signature->hasLink(nearestId)`, and Memory::addLink keeps
    one link per pair: a frame merged into a node that already closed on a place adds no second closure there."""
    result = simulate({}, world="roboticslab", mode="noisy", odometry="gazebo", seed=1, backend="mimic")
    assert result.closures and len(set(result.closures)) == len(result.closures)
    assert result.stats["rehearsal_merged"] > 0


def test_in_twin_shelves_the_mimic_takes_one_twin_for_its_sibling_as_real_rtabmap_does():
    """The repeated-structure world: identical furniture shares its words, so a view of one twin registers
    against a node that saw the other — a global closure one spacing (0.9 m) off along the wall the twins stand
    on, registered on at least Vis/MinInliers (15), that the optimisation check passes (RGBD/OptimizeMaxError 3.0)."""
    result = simulate({}, world="twin_shelves", mode="noisy", odometry="kobuki", seed=0, backend="mimic")
    wrong = [r for r in result.closure_records if r.wrong]
    assert wrong and result.ground_truth.ate_m > 0.1
    for r in wrong:
        assert abs(math.hypot(*r.offset_m) - 0.9) < 0.1 and min(abs(r.offset_m[0]), abs(r.offset_m[1])) < 0.05
        assert r.evidence["Loop/Visual_inliers/"] >= 15 and r.evidence["Loop/Optimization_max_error_ratio/"] < 3.0
