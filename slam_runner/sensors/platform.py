"""The robot platform a run simulates: TurtleBot2/QBot2 dimensions, its odometry and its Kinect.

Two platforms, chosen by the run's `odometry` name:
- `gazebo`: the thesis's simulation. Kobuki Gazebo plugin odometry (wheel distance plus a gyro with
  σ ≈ 2e-6 rad/s and no bias: near-perfect apart from slip) and Gazebo's Kinect (60° FOV, no noise, depth
  valid only in (0.4, 5.0) m because gazebo_ros_openni_kinect cuts it there).
- `kobuki`: a real Kobuki and Kinect v1: 2 % wheel-distance noise, a per-run scale error, a gyro bias
  drifting ~0.5–1°/min; 57° FOV, depth valid in (0.5, 6.0) m with σ_z = 1.425e-3·z² m (Khoshelham 2012).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# Thesis Table 2 (QBot2) and the TurtleBot navigation stack's limits
ROBOT_RADIUS_M = 0.175
ROBOT_HEIGHT_M = 0.42  # TurtleBot2 with its Kinect: parts reaching below this are obstacles
WHEEL_SEPARATION_M = 0.235
MAX_SPEED_MPS = 0.5  # DWA max_vel_x
MAX_TURN_RATE_RADPS = 1.9  # turtlebot_navigation limits the rotation well below 5 rad/s in practice
MAX_ACCEL_MPS2 = 1.0
MAX_ANGULAR_ACCEL_RADPS2 = 2.0

CAMERA_HEIGHT_M = 0.30  # the scan plane (cam_pz 0.287 above base_link, itself ~1 cm up)
CAMERA_OFFSET_X_M = -0.087  # the camera sits 8.7 cm behind the robot's centre
SCAN_RANGE_MIN_M = 0.45  # depthimage_to_laserscan range_min in turtlebot launches


@dataclass(frozen=True)
class CameraModel:
    hfov_rad: float
    depth_min_m: float
    depth_max_m: float
    depth_noise_per_m2: float
    """σ_z = depth_noise_per_m2 · z² (0: noise-free, as Gazebo's Kinect)."""
    pixel_noise_px: float = 0.5
    width_px: int = 640
    height_px: int = 480

    @property
    def fx(self) -> float:
        return self.width_px / (2 * math.tan(self.hfov_rad / 2))

    @property
    def vfov_rad(self) -> float:
        return 2 * math.atan(self.height_px / 2 / self.fx)

    @property
    def cx(self) -> float:
        return self.width_px / 2

    @property
    def cy(self) -> float:
        return self.height_px / 2

    def beam_bearings(self, beams: int) -> np.ndarray:
        """Scan bearings (rad, left positive) of `beams` evenly spaced image columns, as depthimage_to_laserscan."""
        columns = np.linspace(0.5, self.width_px - 0.5, beams)
        return -np.arctan((columns - self.cx) / self.fx)


@dataclass(frozen=True)
class OdometryModel:
    distance_noise: float
    """σ of the wheel-distance error, as a fraction of the distance travelled in a step."""
    scale_sigma: float
    """σ of a per-run wheel-radius (scale) error."""
    gyro_noise_radps: float
    """σ of the white gyro rate noise."""
    gyro_bias_sigma_radps: float
    """σ of the per-run gyro bias."""
    gyro_scale_sigma: float


@dataclass(frozen=True)
class Platform:
    name: str
    odometry: OdometryModel
    camera: CameraModel


GAZEBO = Platform(
    name="gazebo",
    odometry=OdometryModel(
        distance_noise=0.002, scale_sigma=0.002, gyro_noise_radps=2e-6, gyro_bias_sigma_radps=0.0, gyro_scale_sigma=0.0
    ),
    camera=CameraModel(hfov_rad=math.radians(60), depth_min_m=0.4, depth_max_m=5.0, depth_noise_per_m2=0.0),
)
KOBUKI = Platform(
    name="kobuki",
    odometry=OdometryModel(
        distance_noise=0.02,
        scale_sigma=0.01,
        gyro_noise_radps=0.006,
        gyro_bias_sigma_radps=math.radians(0.75) / 60,
        gyro_scale_sigma=0.01,
    ),
    camera=CameraModel(hfov_rad=math.radians(57), depth_min_m=0.5, depth_max_m=6.0, depth_noise_per_m2=1.425e-3),
)
PLATFORMS = {p.name: p for p in (GAZEBO, KOBUKI)}


def platform(name: str) -> Platform:
    try:
        return PLATFORMS[name]
    except KeyError:
        raise ValueError(f"unknown odometry model {name!r}; known: {', '.join(PLATFORMS)}") from None
