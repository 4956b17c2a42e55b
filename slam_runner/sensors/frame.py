"""The frame: what one 1 Hz keyframe gives a back-end, the contract every back-end and recording shares.

It lives apart from the renderer so that a run whose back-end wants no images never loads it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from slam_runner.sensors.features import Observation


@dataclass(frozen=True)
class RgbdFrame:
    """One Kinect frame: BGR8 (H, W, 3) and depth in millimetres (H, W) uint16, 0 where invalid."""

    bgr: np.ndarray
    depth_mm: np.ndarray


@dataclass(frozen=True)
class Frame:
    """One keyframe: time, odometry and true base poses (x, y, yaw), scan ranges, visual observation."""

    t_s: float
    odom: np.ndarray
    truth: np.ndarray
    ranges: np.ndarray
    observation: Observation
    rgbd: RgbdFrame | None = None
    """The Kinect's rendered images, for a back-end that wants them (real RTAB-Map); never recorded."""
