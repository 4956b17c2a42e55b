"""The mimic's pose graph: odometry chains, a loop closure that corrects drift, and RTAB-Map's OptimizeMaxError
check that throws out a closure the graph cannot agree with."""

from __future__ import annotations

import math

import numpy as np
import pytest

from slam_runner.backends.mimic.posegraph import Link, PoseGraph
from slam_runner.se2 import between, compose

STEP = np.array([1.0, 0.0, math.pi / 2])  # a 1 m square: forward, turn left


def _square(graph: PoseGraph, steps: int, drift: np.ndarray) -> None:
    """Odometry around the square, each step off by `drift`."""
    graph.add_node(0, None, np.zeros(3))
    for node in range(1, steps + 1):
        measured = compose(STEP, drift)
        graph.add_node(node, graph.odometry_link(node - 1, node, measured), graph.predict(node - 1, measured))


def test_odometry_alone_integrates_the_links():
    graph = PoseGraph()
    _square(graph, 4, np.zeros(3))
    assert len(graph) == 5
    assert np.allclose(graph.poses[4], [0, 0, 0], atol=1e-9)  # around the square and back home
    assert np.allclose(graph.poses[2], [1, 1, -math.pi], atol=1e-9) or np.allclose(graph.poses[2], [1, 1, math.pi])


def test_a_true_loop_closure_pulls_the_drifted_end_home():
    graph = PoseGraph()
    _square(graph, 4, np.array([0.03, 0.0, 0.02]))
    drifted = np.hypot(*graph.poses[4][:2])
    stiff = 1e-6  # a registration's covariance is far below odometry's, as in RTAB-Map
    assert graph.try_closures([Link(0, 4, (0.0, 0.0, 0.0), stiff, stiff)])
    assert np.hypot(*graph.poses[4][:2]) < drifted / 10
    assert graph.last_error_ratio <= graph.optimize_max_error


def test_a_closure_the_graph_cannot_agree_with_is_rejected_and_leaves_the_poses():
    graph = PoseGraph(optimize_max_error=3.0)
    _square(graph, 4, np.zeros(3))
    before = graph.poses.copy()
    wrong = Link(0, 4, (2.0, 0.0, 0.0), 1e-6, 1e-6)  # "node 4 is 2 m ahead of node 0": it is at node 0
    assert not graph.try_closures([wrong])
    assert graph.last_error_ratio > 3.0
    assert np.array_equal(graph.poses, before)
    assert graph.try_closures([Link(0, 4, (0.0, 0.0, 0.0), 1e-6, 1e-6)])  # the graph is still whole afterwards


def test_with_the_check_off_any_closure_is_kept():
    graph = PoseGraph(optimize_max_error=0.0)
    _square(graph, 4, np.zeros(3))
    assert graph.try_closures([Link(0, 4, (2.0, 0.0, 0.0), 1e-6, 1e-6)])
    assert np.allclose(between(graph.poses[0], graph.poses[4])[:2], [2, 0], atol=0.05)


def test_nodes_come_in_order():
    graph = PoseGraph()
    graph.add_node(0, None, np.zeros(3))
    with pytest.raises(ValueError, match="expected 1, got 2"):
        graph.add_node(2, graph.odometry_link(0, 2, STEP), STEP)


def test_graph_depth_counts_the_nodes_on_a_path_and_a_kept_closure_is_a_shortcut():
    """RGBD/ProximityMaxGraphDepth: a node is within depth d if a path of at most d nodes joins them."""
    graph = PoseGraph()
    _square(graph, 6, np.zeros(3))
    assert graph.within_depth(6, 1) == {6}
    assert graph.within_depth(6, 3) == {4, 5, 6}
    assert graph.within_depth(6, 2) == {5, 6}
    assert graph.try_closures([Link(2, 6, (0.0, 0.0, 0.0), 1e-6, 1e-6)])  # node 6 is back where node 2 was
    assert graph.within_depth(6, 2) == {2, 5, 6}
    assert graph.within_depth(6, 3) == {1, 2, 3, 4, 5, 6}
