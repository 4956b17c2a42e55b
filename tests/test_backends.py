"""The seam between runs and back-ends: both back-ends implement one protocol, one rule judges every closure,
and one builder makes every RunResult from what a back-end leaves."""

from __future__ import annotations

import inspect
import math

import numpy as np

from slam_runner.backends.base import Backend, BackendResult, Closure
from slam_runner.backends.mimic.backend import RtabmapMimic
from slam_runner.backends.rtabmap.backend import RtabmapBackend
from slam_runner.maps.occupancy import FREE, OCCUPIED, OccupancyMap
from slam_runner.runs.request import RunRequest
from slam_runner.runs.result import run_result
from slam_runner.truth.closures import WRONG_CLOSURE_M, WRONG_CLOSURE_RAD, is_wrong_closure
from slam_runner.world.model import load_world

PROTOCOL = [name for name, member in vars(Backend).items() if inspect.isfunction(member) and not name.startswith("_")]


def test_both_back_ends_implement_the_protocol_as_it_is_written():
    assert PROTOCOL == ["process", "estimate", "live_window", "finish"]
    for backend in (RtabmapMimic, RtabmapBackend):
        assert isinstance(backend.wants_images, bool) and isinstance(backend.wants_mimic_inputs, bool)
        for name in PROTOCOL:
            wanted = inspect.signature(getattr(Backend, name))
            assert list(inspect.signature(getattr(backend, name)).parameters) == list(wanted.parameters), name
    assert RtabmapBackend.wants_images and not RtabmapMimic.wants_images
    assert RtabmapMimic.wants_mimic_inputs and not RtabmapBackend.wants_mimic_inputs


def test_a_closure_is_wrong_beyond_20_cm_or_5_degrees():
    true = np.array([1.0, 0.5, 0.3])
    assert not is_wrong_closure(true, true)
    off = [np.array(d) for d in ([0.19, 0, 0], [0, 0.21, 0], [0, 0, math.radians(4.9)], [0, 0, math.radians(5.1)])]
    assert [is_wrong_closure(true + d, true) for d in off] == [False, True, False, True]
    assert not is_wrong_closure(np.array([0, 0, math.pi - 0.01]), np.array([0, 0, -math.pi + 0.01]))  # across ±π
    assert (WRONG_CLOSURE_M, round(math.degrees(WRONG_CLOSURE_RAD), 9)) == (0.2, 5.0)


def _map() -> OccupancyMap:
    grid = np.full((80, 80), FREE, np.int8)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = OCCUPIED
    return OccupancyMap(grid, 0.05, (0.0, 0.0, 0.0))


def _outcome(**changes) -> BackendResult:
    poses = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    fields = dict(
        node_ids=[4, 7, 9],
        estimated=poses,
        truth=poses,
        estimated_map=_map(),
        reference_map=_map(),
        local_grids=[(10.0, 90.0), (30.0, 70.0)],
        closures=[Closure(4, 9, "global", False), Closure(7, 9, "proximity", True), Closure(2, 9, "proximity", False)],
        closures_rejected=5,
        stats={"nodes": 3},
    )
    return BackendResult(**{**fields, **changes})


def _result(outcome: BackendResult):
    request = RunRequest({}, "qbot2_room", "noisy", "gazebo", 0, 12.0)
    return run_result(
        outcome, request, loaded=load_world("qbot2_room"), sim_time_s=12.0, stats={"stop_reason": "time cap"}
    )


def test_one_builder_counts_every_closure_and_lists_those_on_the_path_by_position():
    result = _result(_outcome())
    gt = result.ground_truth
    assert (gt.closures_accepted, gt.closures_rejected, gt.closures_wrong) == (3, 5, 1)
    assert result.closures == [(0, 2), (1, 2)]  # node 2 is not on the path: counted, not listed
    assert result.stats == {"stop_reason": "time cap", "nodes": 3, "global_accepted": 1, "proximity_accepted": 2}
    assert result.objectives["eta"] == 0.2  # the mean of the local grids' obstacle shares
    assert gt.ate_m == 0.0 and gt.exploration_time_s == 12.0


def test_a_back_end_that_reports_only_a_total_is_counted_by_it_and_its_own_map_file_is_kept():
    result = _result(_outcome(closures=[], closure_total=4, map_file=b"P5\n1 1\n255\n\x00"))
    assert result.ground_truth.closures_accepted == 4 and result.closures == []
    assert result.pgm_bytes() == b"P5\n1 1\n255\n\x00"
