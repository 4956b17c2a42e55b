"""The robot's sensors at a keyframe: the Kinect's scan, its visual words and, when asked, its rendered images."""

from __future__ import annotations

import numpy as np

from slam_runner.se2 import between, compose
from slam_runner.sensors.features import FeatureBank, observe
from slam_runner.sensors.frame import Frame, RgbdFrame
from slam_runner.sensors.platform import CAMERA_OFFSET_X_M, CameraModel, Platform
from slam_runner.sensors.scan import SCAN_BEAMS, depth_scan
from slam_runner.world.model import World


class Sensors:
    """What the robot senses at a keyframe in `world`: the Kinect's scan, its visual words and, for a back-end that
    wants them, its rendered images (slam_runner.sensors.kinect); the noise comes from the rngs the caller gives."""

    def __init__(self, world: World, platform: Platform, bank: FeatureBank) -> None:
        self.world, self.platform, self.bank = world, platform, bank
        self.scan_plane = world.segments_at_height(0.30)
        self.occluders = world.segments
        self.bearings = platform.camera.beam_bearings(SCAN_BEAMS)
        self.start = np.array(world.start_pose)

    def frame(
        self,
        true_pose: np.ndarray,
        t_s: float,
        odom: np.ndarray,
        rng: np.random.Generator,
        image_rng: np.random.Generator | None = None,
    ) -> Frame:
        """The keyframe of the robot's base at world `true_pose`; images only given an `image_rng`."""
        camera = self.platform.camera
        camera_pose = compose(true_pose, np.array([CAMERA_OFFSET_X_M, 0.0, 0.0]))
        return Frame(
            t_s=t_s,
            odom=odom,
            truth=between(self.start, true_pose),
            ranges=depth_scan(camera, self.bearings, camera_pose, self.scan_plane, rng),
            observation=observe(self.bank, camera, camera_pose, self.occluders, rng),
            rgbd=_render(self.world, camera, camera_pose, image_rng) if image_rng is not None else None,
        )


def _render(world: World, camera: CameraModel, camera_pose: np.ndarray, rng: np.random.Generator) -> RgbdFrame:
    """The Kinect renderer, imported only by runs whose back-end wants images (the mimic's never load it)."""
    from slam_runner.sensors.kinect import render_rgbd

    return render_rgbd(world, camera, camera_pose, rng)
