"""What two keyframes really saw: their Kinect views re-rendered at their true poses, and how much of one view the
other shows — the test that tells a wrong closure between two look-alike places (nothing in common) from one
place mis-registered (the same surfaces, a wrong transform).

A run's true path is in its start's frame (sensors.rig); the views are rendered from the world's own start pose
on, with Gazebo's camera (no noise): what the scene looked like, not the noise RTAB-Map got with it.
"""

from __future__ import annotations

import numpy as np

from slam_runner.se2 import compose
from slam_runner.sensors.frame import RgbdFrame
from slam_runner.sensors.platform import CAMERA_HEIGHT_M, CAMERA_OFFSET_X_M, CameraModel
from slam_runner.world.model import World

OVERLAP_STRIDE_PX = 8  # every 8th pixel of each 8th row: 4,800 points a view, plenty for a share
DEPTH_AGREEMENT = 0.05  # a point is seen from the other camera when its depth there agrees within 5 % (+ 2 cm)


def camera_pose(world: World, true_pose: np.ndarray) -> np.ndarray:
    """The optical centre's world pose (x, y, yaw) of the base at `true_pose` on a run's true path."""
    base = compose(np.array(world.start_pose, dtype=float), np.asarray(true_pose, dtype=float))
    return compose(base, np.array([CAMERA_OFFSET_X_M, 0.0, 0.0]))


def render_view(world: World, camera: CameraModel, true_pose: np.ndarray) -> RgbdFrame:
    """The Kinect's noiseless view of `world` from the base at `true_pose` (a run's true path)."""
    from slam_runner.sensors.kinect import render_rgbd  # numba: loaded only by whoever renders

    noiseless = CameraModel(camera.hfov_rad, camera.depth_min_m, camera.depth_max_m, 0.0, 0.0)
    return render_rgbd(world, noiseless, camera_pose(world, true_pose), np.random.default_rng(0))


def view_overlap(
    camera: CameraModel, pose_a: np.ndarray, view_a: RgbdFrame, pose_b: np.ndarray, view_b: RgbdFrame
) -> float:
    """The share of view b's surface points (sampled) that camera a sees too, unoccluded: 0 for two views with
    nothing in common, near 1 for the same view. Poses are the cameras' world poses (camera_pose)."""
    points = _surface_points(camera, pose_b, view_b.depth_mm)
    if len(points) == 0:
        return 0.0
    x, y, yaw = pose_a
    dx, dy = points[:, 0] - x, points[:, 1] - y
    forward = np.cos(yaw) * dx + np.sin(yaw) * dy
    left = -np.sin(yaw) * dx + np.cos(yaw) * dy
    ahead = forward > camera.depth_min_m
    u = np.full(len(points), -1)
    v = np.full(len(points), -1)
    u[ahead] = np.floor(camera.cx - camera.fx * left[ahead] / forward[ahead]).astype(int)
    v[ahead] = np.floor(camera.cy + camera.fx * (CAMERA_HEIGHT_M - points[ahead, 2]) / forward[ahead]).astype(int)
    inside = ahead & (u >= 0) & (u < camera.width_px) & (v >= 0) & (v < camera.height_px)
    seen = np.zeros(len(points), dtype=bool)
    depth_there = view_a.depth_mm[v[inside], u[inside]] / 1000.0
    agree = np.abs(depth_there - forward[inside]) <= DEPTH_AGREEMENT * forward[inside] + 0.02
    seen[np.flatnonzero(inside)[agree & (depth_there > 0)]] = True
    return float(seen.mean())


def _surface_points(camera: CameraModel, pose: np.ndarray, depth_mm: np.ndarray) -> np.ndarray:
    """(N, 3) world points (x, y, height) of a view's sampled pixels with a valid depth."""
    rows, cols = np.mgrid[0 : camera.height_px : OVERLAP_STRIDE_PX, 0 : camera.width_px : OVERLAP_STRIDE_PX]
    z = depth_mm[rows, cols].astype(float) / 1000.0
    valid = z > 0
    z, u, v = z[valid], cols[valid] + 0.5, rows[valid] + 0.5
    right, down = (u - camera.cx) / camera.fx * z, (v - camera.cy) / camera.fx * z
    x, y, yaw = pose
    c, s = np.cos(yaw), np.sin(yaw)
    return np.column_stack([x + c * z + s * right, y + s * z - c * right, CAMERA_HEIGHT_M - down])
