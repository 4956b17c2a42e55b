"""The robot's sensors at a keyframe: the Kinect's scan, its visual words and, when asked, its rendered images;
or a LiDAR's scan."""

from __future__ import annotations

import numpy as np

from slam_runner.se2 import between, compose
from slam_runner.sensors.features import FeatureBank, Observation, observe
from slam_runner.sensors.frame import Frame, RgbdFrame
from slam_runner.sensors.platform import CAMERA_OFFSET_X_M, CameraModel, Platform
from slam_runner.sensors.scan import SCAN_BEAMS, depth_scan, lidar_scan
from slam_runner.world.model import World

NO_SCAN = np.zeros(0)
NO_FEATURES = Observation(
    word=np.zeros(0, np.int64), uv=np.zeros((0, 2)), xyz=np.zeros((0, 3)), depth=np.zeros(0), response=np.zeros(0)
)


class Sensors:
    """What the robot senses at a keyframe in `world`: the Kinect's scan, its visual words and, for a back-end that
    wants them, its rendered images (slam_runner.sensors.kinect); the noise comes from the rngs the caller gives."""

    def __init__(self, world: World, platform: Platform, bank: FeatureBank) -> None:
        self.world, self.platform, self.bank = world, platform, bank
        lidar = platform.lidar
        self.scan_plane = world.segments_at_height(lidar.height_m if lidar else 0.30)
        self.occluders = world.segments
        self.bearings = lidar.bearings() if lidar else platform.require_camera("the Kinect").beam_bearings(SCAN_BEAMS)
        self.start = np.array(world.start_pose)

    def frame(
        self,
        true_pose: np.ndarray,
        t_s: float,
        odom: np.ndarray,
        rng: np.random.Generator,
        image_rng: np.random.Generator | None = None,
        mimic_inputs: bool = True,
    ) -> Frame:
        """The keyframe of the robot's base at world `true_pose`; images only given an `image_rng`; the simulated
        scan and visual words (`rng`'s draws) only with `mimic_inputs`, else an empty scan and no words."""
        if self.platform.lidar is not None:
            return self._lidar_frame(true_pose, t_s, odom, rng)
        camera = self.platform.require_camera("the Kinect")
        camera_pose = compose(true_pose, np.array([CAMERA_OFFSET_X_M, 0.0, 0.0]))
        return Frame(
            t_s=t_s,
            odom=odom,
            truth=between(self.start, true_pose),
            ranges=depth_scan(camera, self.bearings, camera_pose, self.scan_plane, rng) if mimic_inputs else NO_SCAN,
            observation=observe(self.bank, camera, camera_pose, self.occluders, rng) if mimic_inputs else NO_FEATURES,
            rgbd=_render(self.world, camera, camera_pose, image_rng) if image_rng is not None else None,
        )

    def _lidar_frame(self, true_pose: np.ndarray, t_s: float, odom: np.ndarray, rng: np.random.Generator) -> Frame:
        """A LiDAR's frame: its scan, and no visual words (a LiDAR-only back-end has no use for them)."""
        lidar = self.platform.lidar
        assert lidar is not None
        laser_pose = compose(true_pose, np.array([lidar.x_m, 0.0, 0.0]))
        return Frame(
            t_s=t_s,
            odom=odom,
            truth=between(self.start, true_pose),
            ranges=lidar_scan(lidar, laser_pose, self.scan_plane, rng),
            observation=NO_FEATURES,
        )


def _render(world: World, camera: CameraModel, camera_pose: np.ndarray, rng: np.random.Generator) -> RgbdFrame:
    """The Kinect renderer, imported only by runs whose back-end wants images (the mimic's never load it)."""
    from slam_runner.sensors.kinect import render_rgbd

    return render_rgbd(world, camera, camera_pose, rng)
