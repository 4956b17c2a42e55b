"""Laser scans: the Kinect's depth image turned into one, as depthimage_to_laserscan does for the TurtleBot2, and a
360° LiDAR's (the TurtleBot3's LDS-01).

Each beam is one image column's bearing; its range is the distance to the nearest part cutting the scan
plane (0.30 m). A return exists only where the depth (the distance along the camera axis, z = r·cos θ) lies
in the camera's valid interval and r ≥ range_min; otherwise the beam is NaN, and NaN beams leave no free
space in the grid. The real Kinect's depth noise grows with z².
"""

from __future__ import annotations

import math

import numpy as np

from slam_runner.sensors.kernels import cast_rays, segments_meeting_box
from slam_runner.sensors.platform import SCAN_RANGE_MIN_M, CameraModel, Lidar

SCAN_BEAMS = 640
"""One beam per image column, the scan depthimage_to_laserscan gives RTAB-Map: every 4th column (160 beams) left
walls seen at grazing angles dotted in the mimic's map — beams 4 columns apart meet a wall 10–30 cm apart there —
where real RTAB-Map's are solid (n_e 64.5 against 8.5 in a straight corridor)."""


def depth_scan(
    camera: CameraModel,
    bearings: np.ndarray,
    pose: tuple[float, float, float],
    scan_plane: np.ndarray,
    rng: np.random.Generator,
) -> np.ndarray:
    """Ranges (m, float32, NaN = no return) of the beams at `bearings` (camera frame) from camera `pose`."""
    x, y, yaw = (float(v) for v in pose)
    reach = camera.depth_max_m / math.cos(camera.hfov_rad / 2) + 0.1
    nearby = segments_meeting_box(scan_plane, x - reach, y - reach, x + reach, y + reach)
    ranges = cast_rays(x, y, bearings + yaw, nearby, reach)
    depth = ranges * np.cos(bearings)
    if camera.depth_noise_per_m2 > 0:
        noise = rng.standard_normal(depth.shape)
        hit = np.isfinite(depth)
        depth[hit] += camera.depth_noise_per_m2 * depth[hit] ** 2 * noise[hit]
    valid = (depth > camera.depth_min_m) & (depth < camera.depth_max_m)
    ranges = depth / np.cos(bearings)
    ranges[~valid | (ranges < SCAN_RANGE_MIN_M)] = np.nan
    return ranges.astype(np.float32)


def lidar_scan(lidar: Lidar, pose: tuple[float, float, float], scan_plane: np.ndarray, rng: np.random.Generator):
    """Ranges (m, float32, NaN = no return) of a 360° LiDAR's beams from laser `pose`, with its range noise."""
    x, y, yaw = (float(v) for v in pose)
    reach = lidar.range_max_m + 0.1
    nearby = segments_meeting_box(scan_plane, x - reach, y - reach, x + reach, y + reach)
    ranges = cast_rays(x, y, lidar.bearings() + yaw, nearby, reach)
    noise = rng.standard_normal(ranges.shape)
    hit = np.isfinite(ranges)
    ranges[hit] += lidar.sigma_m(ranges[hit]) * noise[hit]
    ranges[~hit | (ranges < lidar.range_min_m) | (ranges > lidar.range_max_m)] = np.nan
    return ranges.astype(np.float32)


SCAN_HEIGHT_ROWS = 10  # depthimage_to_laserscan's scan_height in the TurtleBot launch files


def scan_from_depth(depth_mm: np.ndarray, camera: CameraModel, range_min_m: float) -> np.ndarray:
    """depthimage_to_laserscan on a depth image: one beam per column (bearing −atan((u − cx)/fx)), the smallest
    valid range r = √(x² + z²) over the middle `SCAN_HEIGHT_ROWS` rows; NaN where a column has none.

    Returns (W,) float32 ranges, beam i at image column i (left of the image = positive bearing)."""
    middle = depth_mm.shape[0] // 2
    band = depth_mm[middle - SCAN_HEIGHT_ROWS // 2 : middle + SCAN_HEIGHT_ROWS // 2].astype(np.float64) / 1000.0
    x = (np.arange(depth_mm.shape[1]) + 0.5 - camera.cx) / camera.fx  # axes: (column,) x/z of each column's ray
    ranges = band * np.sqrt(1.0 + x**2)
    ranges[(band <= 0) | (ranges < range_min_m)] = np.inf
    best = ranges.min(axis=0)
    best[~np.isfinite(best)] = np.nan
    return best.astype(np.float32)
