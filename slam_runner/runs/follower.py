"""The path follower: how move_base's local planner drives the robot along the explorer's plan."""

from __future__ import annotations

import math

import numpy as np

from slam_runner.runs.explorer import Plan
from slam_runner.se2 import wrap
from slam_runner.sensors.platform import TURTLEBOT2, Body

LOOKAHEAD_M = 0.35
XY_GOAL_TOLERANCE_M = 0.15
YAW_GOAL_TOLERANCE_RAD = 0.3


class PathFollower:
    """Pure pursuit with rotate-in-place (heading error > 45°), the DWA speed and acceleration limits, then a
    turn to the goal's yaw 0 as explore_lite asks."""

    def __init__(self, control_dt_s: float, body: Body = TURTLEBOT2) -> None:
        self.dt_s = control_dt_s  # the control period: how much speed the acceleration limits allow per command
        self.body = body
        self.v = 0.0
        self.w = 0.0

    def command(self, plan: Plan | None, pose: np.ndarray) -> tuple[float, float, bool]:
        """(v, ω, arrived) for the estimated pose."""
        v_goal, w_goal, arrived = 0.0, 0.0, False
        if plan is not None:
            path = plan.path
            to_end = path[-1] - pose[:2]
            if np.hypot(*to_end) < XY_GOAL_TOLERANCE_M:
                heading_error = float(wrap(0.0 - pose[2]))
                arrived = abs(heading_error) < YAW_GOAL_TOLERANCE_RAD
                w_goal = 0.0 if arrived else float(np.clip(2.0 * heading_error, -1.0, 1.0))
            else:
                distance = np.hypot(path[:, 0] - pose[0], path[:, 1] - pose[1])
                closest = int(np.argmin(distance))
                ahead = np.flatnonzero(distance[closest:] >= LOOKAHEAD_M)
                target = path[closest + ahead[0]] if ahead.size else path[-1]
                alpha = float(wrap(math.atan2(target[1] - pose[1], target[0] - pose[0]) - pose[2]))
                if abs(alpha) > math.pi / 4:
                    w_goal = math.copysign(min(self.body.max_turn_rate_radps, 2.5 * abs(alpha)), alpha)
                else:
                    v_goal = self.body.max_speed_mps * math.cos(alpha) * min(1.0, np.hypot(*to_end) / 0.5 + 0.2)
                    w_goal = 2.0 * v_goal * math.sin(alpha) / LOOKAHEAD_M
        b = self.body
        dv, dw = b.max_accel_mps2 * self.dt_s, b.max_angular_accel_radps2 * self.dt_s
        self.v = float(np.clip(v_goal, self.v - dv, self.v + dv))
        self.w = float(
            np.clip(np.clip(w_goal, -b.max_turn_rate_radps, b.max_turn_rate_radps), self.w - dw, self.w + dw)
        )
        return self.v, self.w, arrived
