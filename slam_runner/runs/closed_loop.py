"""A closed-loop mapping run: the robot explores on the live SLAM map, so parameters change the route.

Time steps: control at 5 Hz (move_base's controller_frequency), frames to the back-end at the platform's rate
(1 Hz, Rtabmap/DetectionRate, for the Kinect; 5 Hz, the scan rate, for a LiDAR), explore_lite's planner every 3 s
(planner_frequency 0.33). The robot moves within its platform's body limits. The robot's true motion
and the sensors use the world; the navigation sees only the SLAM estimate (map → odom → base_link).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import cv2
import numpy as np
from scipy import ndimage

from slam_runner.backends.base import Backend
from slam_runner.runs.explorer import Explorer, Plan
from slam_runner.runs.follower import PathFollower
from slam_runner.se2 import between, wrap
from slam_runner.sensors.features import FeatureBank
from slam_runner.sensors.frame import Frame
from slam_runner.sensors.platform import Platform
from slam_runner.sensors.rig import Sensors
from slam_runner.stopwatch import Stopwatch
from slam_runner.world.model import World

CONTROL_DT_S = 0.2
STEPS_PER_PLAN = 15
PROGRESS_TIMEOUT_S = 30.0
FINAL_STILL_S = 3.0
CLEARANCE_RESOLUTION_M = 0.02
PHYSICS_STREAM, SENSOR_STREAM, IMAGE_STREAM = 1, 2, 4


@dataclass
class Trace:
    frames: list[Frame] = field(default_factory=list)
    truth_path: list[np.ndarray] = field(default_factory=list)
    sim_time_s: float = 0.0
    stop_reason: str = ""
    goals: int = 0
    blacklisted: int = 0
    collisions: int = 0
    keyframe_wall_s: list[float] = field(default_factory=list)
    """Wall seconds from each keyframe to the next (the last: to the run's end): the run's cost along its length."""
    watch: Stopwatch = field(default_factory=Stopwatch)
    """render, backend and plan seconds, summed."""

    def summary(self) -> dict[str, float | int | str]:
        """How the exploration went, as a run's statistics."""
        return {"stop_reason": self.stop_reason, "goals": self.goals, "blacklisted": self.blacklisted,
                "collisions": self.collisions}  # fmt: skip


class Clearance:
    """Distance (m) from any point to the nearest obstacle below the robot's height, from a 2 cm raster."""

    def __init__(self, world: World, robot_height_m: float) -> None:
        x_min, y_min, x_max, y_max = world.floor_extent
        margin = world.spec.walls.thickness_m + 0.2
        self.origin = np.array([x_min - margin, y_min - margin])
        shape = (
            int((y_max - y_min + 2 * margin) / CLEARANCE_RESOLUTION_M),
            int((x_max - x_min + 2 * margin) / CLEARANCE_RESOLUTION_M),
        )
        blocked = np.zeros(shape, dtype=np.uint8)
        for polygon in world.obstacles_below(robot_height_m):
            cv2.fillPoly(blocked, [self._cells(polygon)], 1, shift=3)
        inside = np.zeros_like(blocked)
        floor = [(x_min, y_min), (x_max, y_min), (x_max, y_max), (x_min, y_max)]
        cv2.fillPoly(inside, [self._cells(floor)], 1, shift=3)
        blocked |= 1 - inside  # beyond the floor is off the world
        self.metres = ndimage.distance_transform_edt(1 - blocked) * CLEARANCE_RESOLUTION_M

    def _cells(self, polygon: list[tuple[float, float]]) -> np.ndarray:
        """Polygon vertices as cv2 fixed-point (3 fractional bits) raster coordinates."""
        return np.round((np.array(polygon) - self.origin) / CLEARANCE_RESOLUTION_M * 8).astype(np.int32)

    def at(self, x: float, y: float) -> float:
        col, row = ((np.array([x, y]) - self.origin) / CLEARANCE_RESOLUTION_M).astype(int)
        if not (0 <= row < self.metres.shape[0] and 0 <= col < self.metres.shape[1]):
            return 0.0
        return float(self.metres[row, col])


class Odometry:
    """Integrates measured wheel distance and gyro heading with the platform's errors, drawn per step index
    from the physical seed so a parameter change never shifts the noise of unrelated steps."""

    def __init__(self, platform: Platform, rng: np.random.Generator, max_steps: int) -> None:
        m = platform.odometry
        self.model = m
        self.scale = 1 + m.scale_sigma * rng.standard_normal()
        self.gyro_scale = 1 + m.gyro_scale_sigma * rng.standard_normal()
        self.gyro_bias = m.gyro_bias_sigma_radps * rng.standard_normal()
        self.noise = rng.standard_normal((max_steps, 2))  # axes: (step, [distance, heading])
        self.pose = np.zeros(3)

    def step(self, index: int, distance_m: float, turn_rad: float) -> None:
        n = self.noise[min(index, len(self.noise) - 1)]
        d = distance_m * (self.scale + self.model.distance_noise * n[0])
        dtheta = (
            turn_rad * self.gyro_scale
            + self.gyro_bias * CONTROL_DT_S
            + self.model.gyro_noise_radps * math.sqrt(CONTROL_DT_S) * n[1]
        )
        mid = self.pose[2] + dtheta / 2
        self.pose = np.array(
            [self.pose[0] + d * math.cos(mid), self.pose[1] + d * math.sin(mid), float(wrap(self.pose[2] + dtheta))]
        )


def _move(pose: np.ndarray, v: float, w: float, dt: float) -> np.ndarray:
    """Exact unicycle motion along an arc."""
    x, y, theta = pose
    if abs(w) < 1e-9:
        return np.array([x + v * dt * math.cos(theta), y + v * dt * math.sin(theta), theta])
    r = v / w
    new_theta = theta + w * dt
    return np.array(
        [
            x + r * (math.sin(new_theta) - math.sin(theta)),
            y - r * (math.cos(new_theta) - math.cos(theta)),
            float(wrap(new_theta)),
        ]
    )


def explore(
    world: World,
    platform: Platform,
    bank: FeatureBank,
    backend: Backend,
    physical_seed: int,
    time_cap_s: float,
) -> Trace:
    """Run the robot until no frontier is left or `time_cap_s` of simulated time; returns what happened."""
    trace = Trace()
    clearance = Clearance(world, platform.body.height_m)
    per_keyframe = round(1 / (platform.keyframe_hz * CONTROL_DT_S))  # control steps between two frames
    sensors = Sensors(world, platform, bank)
    start = sensors.start
    max_steps = int(time_cap_s / CONTROL_DT_S) + int(FINAL_STILL_S / CONTROL_DT_S) + 2
    odometry = Odometry(platform, np.random.default_rng([physical_seed, PHYSICS_STREAM]), max_steps)
    explorer, follower = Explorer(), PathFollower(CONTROL_DT_S, platform.body)
    wants_images, mimic_inputs = backend.wants_images, backend.wants_mimic_inputs
    true_pose = start.copy()
    plan: Plan | None = None
    best_distance, last_progress_s = math.inf, 0.0
    step, keyframe = 0, 0
    watch, keyframe_starts = trace.watch, []

    def sense() -> None:
        nonlocal keyframe
        keyframe_starts.append(time.perf_counter())
        rng = np.random.default_rng([physical_seed, SENSOR_STREAM, keyframe])
        image_rng = np.random.default_rng([physical_seed, IMAGE_STREAM, keyframe]) if wants_images else None
        with watch.timing("render"):
            frame = sensors.frame(true_pose, step * CONTROL_DT_S, odometry.pose.copy(), rng, image_rng, mimic_inputs)
        keyframe += 1
        with watch.timing("backend"):
            backend.process(frame)
        trace.frames.append(replace(frame, rgbd=None))  # images are big and the recording never keeps them

    while True:
        t = step * CONTROL_DT_S
        if step % per_keyframe == 0:
            sense()
        if step % STEPS_PER_PLAN == 0:
            estimate = backend.estimate(odometry.pose)
            with watch.timing("plan"):
                window = backend.live_window()
                new_plan = explorer.plan(window, estimate[:2]) if window is not None else None
            if new_plan is None:
                trace.stop_reason = "no frontier left"
                break
            if plan is None or np.hypot(*(new_plan.goal - plan.goal)) > 0.25:
                trace.goals += 1
                best_distance, last_progress_s = math.inf, t
            plan = new_plan
        if t >= time_cap_s:
            trace.stop_reason = "time cap"
            break
        estimate = backend.estimate(odometry.pose)
        v, w, arrived = follower.command(plan, estimate)
        if plan is not None:
            distance = float(np.hypot(*(plan.goal - estimate[:2])))
            if distance < best_distance - 0.05:
                best_distance, last_progress_s = distance, t
            elif arrived or t - last_progress_s > PROGRESS_TIMEOUT_S:
                explorer.reject(plan)  # reached (its frontier stays) or stuck: explore_lite moves on
                trace.blacklisted += not arrived
                plan = None
        moved = _move(true_pose, v, w, CONTROL_DT_S)
        if clearance.at(moved[0], moved[1]) < platform.body.radius_m:
            moved = np.array([true_pose[0], true_pose[1], moved[2]])  # bumper: no translation
            trace.collisions += 1
            follower.v = 0.0
            v = 0.0
        odometry.step(step, v * CONTROL_DT_S, float(wrap(moved[2] - true_pose[2])))
        true_pose = moved
        trace.truth_path.append(between(start, true_pose))
        step += 1
    for _ in range(int(FINAL_STILL_S / CONTROL_DT_S)):  # the robot waits while the map is saved
        if step % per_keyframe == 0:
            sense()
        step += 1
    trace.sim_time_s = step * CONTROL_DT_S
    trace.keyframe_wall_s = np.diff([*keyframe_starts, time.perf_counter()]).tolist()
    return trace
