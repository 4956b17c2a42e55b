"""The robot platform a run simulates: its body and navigation limits, its odometry and its sensor.

A TurtleBot2 (the thesis's robot, QBot2 dimensions) with a Kinect, in two odometry modes chosen by name:
- `gazebo`: the thesis's simulation. Kobuki Gazebo plugin odometry (wheel distance plus a gyro with
  σ ≈ 2e-6 rad/s and no bias: near-perfect apart from slip) and Gazebo's Kinect (60° FOV, no noise, depth
  valid only in (0.4, 5.0) m because gazebo_ros_openni_kinect cuts it there).
- `kobuki`: a real Kobuki and Kinect v1: 2 % wheel-distance noise, a per-run scale error, a gyro bias
  drifting ~0.5–1°/min; 57° FOV, depth valid in (0.5, 6.0) m with σ_z = 1.425e-3·z² m (Khoshelham 2012).

A TurtleBot3 Burger (ROBOTIS e-manual) with its LDS-01 360° LiDAR, `odometry` gazebo (the diff-drive plugin's
near-perfect odometry) or real (its wheel encoders and IMU heading, with the same kinds of error as a Kobuki's).
"""

from __future__ import annotations

import dataclasses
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
class Body:
    """The robot's footprint and height (what it collides with) and its navigation stack's motion limits."""

    radius_m: float
    height_m: float
    max_speed_mps: float
    max_turn_rate_radps: float
    max_accel_mps2: float
    max_angular_accel_radps2: float


TURTLEBOT2 = Body(
    ROBOT_RADIUS_M, ROBOT_HEIGHT_M, MAX_SPEED_MPS, MAX_TURN_RATE_RADPS, MAX_ACCEL_MPS2, MAX_ANGULAR_ACCEL_RADPS2
)
TURTLEBOT3_BURGER = Body(
    radius_m=0.105,  # 138 × 178 mm footprint: half its diagonal
    height_m=0.192,
    max_speed_mps=0.22,
    max_turn_rate_radps=2.84,
    max_accel_mps2=2.5,  # turtlebot3_navigation's DWA acc_lim_x
    max_angular_accel_radps2=3.2,  # acc_lim_theta
)


@dataclass(frozen=True)
class Lidar:
    """A planar 360° laser: `beams` evenly spaced, counter-clockwise, the middle one straight ahead; a return
    only between range_min and range_max; range error σ = accuracy / 2 (the datasheet's bound as 2σ): `near_m`
    below 0.5 m, `far_fraction` of the range beyond."""

    beams: int
    range_min_m: float
    range_max_m: float
    rate_hz: float
    x_m: float
    """Where it sits ahead of the base (negative: behind)."""
    height_m: float
    near_m: float
    far_fraction: float

    @property
    def increment_rad(self) -> float:
        return 2 * math.pi / self.beams

    def bearings(self) -> np.ndarray:
        """Beam bearings (rad, left positive), symmetric about straight ahead, as slam_gmapping lays them out."""
        return (np.arange(self.beams) - (self.beams - 1) / 2) * self.increment_rad

    def sigma_m(self, ranges: np.ndarray) -> np.ndarray:
        return np.where(ranges < 0.5, self.near_m / 2, self.far_fraction / 2 * ranges)


LDS_01 = Lidar(
    beams=360,
    range_min_m=0.12,
    range_max_m=3.5,
    rate_hz=5.0,
    x_m=-0.032,
    height_m=0.172,
    near_m=0.015,
    far_fraction=0.05,
)


@dataclass(frozen=True)
class Platform:
    name: str
    """The odometry mode (gazebo, kobuki, real)."""
    odometry: OdometryModel
    camera: CameraModel | None = None
    lidar: Lidar | None = None
    robot: str = "turtlebot2"
    body: Body = TURTLEBOT2
    keyframe_hz: float = 1.0
    """How often the back-end gets a frame: RTAB-Map's DetectionRate for the Kinect, the LiDAR's own rate."""

    def require_camera(self, who: str) -> CameraModel:
        if self.camera is None:
            raise ValueError(f"{who} needs a camera: the {self.robot} has none (use the turtlebot2)")
        return self.camera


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
TB3_GAZEBO = Platform(
    name="gazebo",
    odometry=GAZEBO.odometry,
    lidar=LDS_01,
    robot="turtlebot3",
    body=TURTLEBOT3_BURGER,
    keyframe_hz=LDS_01.rate_hz,
)
TB3_REAL = dataclasses.replace(TB3_GAZEBO, name="real", odometry=KOBUKI.odometry)
"""A real TurtleBot3: wheel encoders and the IMU's heading, with the kinds and sizes of error of a Kobuki's."""

PLATFORMS = {("turtlebot2", p.name): p for p in (GAZEBO, KOBUKI)} | {
    ("turtlebot3", p.name): p for p in (TB3_GAZEBO, TB3_REAL)
}
ROBOTS = ("turtlebot2", "turtlebot3")


def platform(odometry: str, robot: str = "turtlebot2") -> Platform:
    """The `robot` with `odometry` (turtlebot2: gazebo or kobuki; turtlebot3: gazebo or real)."""
    if robot not in ROBOTS:
        raise ValueError(f"unknown platform {robot!r}; known: {', '.join(ROBOTS)}")
    try:
        return PLATFORMS[(robot, odometry)]
    except KeyError:
        known = ", ".join(name for r, name in PLATFORMS if r == robot)
        raise ValueError(f"unknown odometry model {odometry!r} for the {robot}; known: {known}") from None
