"""The path follower: pure pursuit within the robot's speed and acceleration limits, rotation in place when the
path lies behind, and the final turn to the goal's yaw that explore_lite asks for."""

from __future__ import annotations

import math

import numpy as np

from slam_runner.runs.explorer import Plan
from slam_runner.runs.follower import PathFollower
from slam_runner.sensors.platform import MAX_ACCEL_MPS2, MAX_SPEED_MPS, MAX_TURN_RATE_RADPS

DT_S = 0.2


def _plan(*points: tuple[float, float]) -> Plan:
    path = np.array(points, dtype=float)
    return Plan(goal=path[-1], path=path)


def test_without_a_plan_the_robot_stays_still():
    follower = PathFollower(DT_S)
    assert follower.command(None, np.zeros(3)) == (0.0, 0.0, False)


def test_a_path_ahead_is_driven_at_up_to_full_speed_reached_within_the_acceleration_limit():
    follower = PathFollower(DT_S)
    plan = _plan(*[(x, 0.0) for x in np.arange(0.0, 5.0, 0.05)])
    speeds = [follower.command(plan, np.zeros(3))[0] for _ in range(30)]
    steps = np.diff([0.0, *speeds])
    assert (steps <= MAX_ACCEL_MPS2 * DT_S + 1e-12).all()
    assert math.isclose(speeds[-1], MAX_SPEED_MPS, rel_tol=1e-9)
    assert abs(follower.w) < 1e-9  # straight ahead: no turn


def test_a_path_behind_is_turned_to_in_place():
    follower = PathFollower(DT_S)
    plan = _plan((0.0, 0.0), (-1.0, 0.1), (-2.0, 0.2))
    for _ in range(20):
        v, w, _ = follower.command(plan, np.zeros(3))
        assert v == 0.0
    assert math.isclose(w, MAX_TURN_RATE_RADPS)  # the target is to the left: positive, at the turn-rate cap


def test_at_the_goal_it_turns_to_yaw_zero_and_then_says_it_arrived():
    follower = PathFollower(DT_S)
    plan = _plan((0.0, 0.0), (0.05, 0.0))
    pose = np.array([0.05, 0.0, 1.0])
    v, w, arrived = follower.command(plan, pose)
    assert v == 0.0 and w < 0 and not arrived  # turning right, towards yaw 0
    follower = PathFollower(DT_S)
    assert follower.command(plan, np.array([0.05, 0.0, 0.1]))[2]  # within the yaw tolerance: arrived
