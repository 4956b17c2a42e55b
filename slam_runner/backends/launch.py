"""rtabmap_ros demo_turtlebot_mapping.launch as the thesis ran it: every value real RTAB-Map is given, and the
defaults of the mimic's parameters (backends.mimic.params), stored once.

Every value is set explicitly, because RTAB-Map 0.23's library defaults differ from the 0.19/0.20 releases
the thesis ran (ROS Kinetic/Melodic). The launch file is identical in rtabmap_ros 0.19.3–0.20.23 (the design
notes quote it); rtabmap_ros's CoreWrapper, with `subscribe_scan`, builds the grid from the scan.
"""

from __future__ import annotations

import re

NAME_PATTERN = re.compile(r"^[A-Z][A-Za-z0-9]{0,31}/[A-Za-z0-9_]{1,63}$")
"""RTAB-Map's `Group/Name`: never a leading '-', bounded, so a name can never become a command-line option."""

DEMO_TURTLEBOT_MAPPING: dict[str, str] = {
    # demo_turtlebot_mapping.launch
    "RGBD/ProximityBySpace": "true",
    "RGBD/OptimizeFromGraphEnd": "false",
    "Kp/MaxDepth": "4.0",
    "Reg/Strategy": "0",  # visual registration
    "Icp/CorrespondenceRatio": "0.3",
    "Vis/MinInliers": "15",
    "Vis/InlierDistance": "0.1",
    "RGBD/AngularUpdate": "0.1",
    "RGBD/LinearUpdate": "0.1",
    "RGBD/ProximityPathMaxNeighbors": "0",
    "Rtabmap/TimeThr": "0",
    "Mem/RehearsalSimilarity": "0.30",
    "Reg/Force3DoF": "true",
    "GridGlobal/MinSize": "20",
    "Mem/IncrementalMemory": "true",
    "Mem/InitWMWithAllNodes": "false",
    # CoreWrapper with subscribe_scan: the local grids come from the scan (0.19's Grid/FromDepth=false is
    # 0.23's Grid/Sensor=0), with no range limit; the map node publishes grids, so local grids are made.
    "Grid/Sensor": "0",
    "Grid/RangeMax": "0",
    "RGBD/CreateOccupancyGrid": "true",
    "Grid/CellSize": "0.05",
    "Grid/3D": "false",
    "Grid/RayTracing": "false",
    "Grid/Scan2dUnknownSpaceFilled": "false",
    # 0.19's library defaults where 0.23 might differ: GFTT/BRIEF features (Kp/DetectorStrategy 6, the
    # default of builds with OpenCV's xfeatures2d, as ROS's were), the registration's own features likewise.
    "Kp/DetectorStrategy": "6",
    "Vis/FeatureType": "6",
    "Kp/MaxFeatures": "500",
    "Vis/MaxFeatures": "1000",
    "Kp/BadSignRatio": "0.5",
    "Kp/NndrRatio": "0.8",
    # The vocabulary searched with FLANN's randomised kd-trees (the library default, as 0.19 ran): mogaslam's build
    # shuffles them from rand() as 0.19's FLANN did (0.23.8's uses std::random_device, so no two runs agreed;
    # backends.rtabmap.patches), and the bridge seeds rand() per run. Registration matches its few hundred
    # features exactly (brute force): as cheap, and no tree at all. The ratio test is the same.
    "Kp/NNStrategy": "1",
    "Vis/CorNNType": "3",
    "Kp/IncrementalDictionary": "true",
    "Vis/EstimationType": "1",  # 3D->2D PnP
    "Vis/PnPReprojError": "2",
    "Vis/Iterations": "300",
    "Vis/CorType": "0",  # descriptor matching
    "Vis/CorNNDR": "0.8",
    "Mem/STMSize": "10",
    "Mem/RehearsalWeightIgnoredWhileMoving": "false",
    "Mem/DepthAsMask": "true",
    "Mem/NotLinkedNodesKept": "true",
    "Rtabmap/LoopThr": "0.11",
    "Rtabmap/MemoryThr": "0",
    "RGBD/NeighborLinkRefining": "false",
    "RGBD/LoopCovLimited": "false",
    "RGBD/OptimizeMaxError": "3.0",
    "RGBD/LocalRadius": "10",
    "RGBD/ProximityMaxPaths": "3",
    "RGBD/ProximityPathFilteringRadius": "1",
    "RGBD/ProximityAngle": "45",
    "Bayes/VirtualPlacePriorThr": "0.9",
    "Optimizer/Iterations": "20",
    # The only optimiser this build has (g2o and GTSAM are off; the thesis's ROS binary used GTSAM or g2o).
    "Optimizer/Strategy": "0",
}
"""RTAB-Map 0.23 name → value, as the thesis's launch file and ROS node configured RTAB-Map."""

TURTLEBOT3_SCAN: dict[str, str] = {
    # rtabmap_demos/launch/turtlebot3/turtlebot3_scan.launch.py (introlab/rtabmap_ros; wheel odometry, its
    # icp_odometry off): RTAB-Map on a TurtleBot3's LiDAR alone, every value it sets.
    "Reg/Strategy": "1",  # ICP registration of the scans, for neighbour links and closures alike
    "Reg/Force3DoF": "true",
    "RGBD/NeighborLinkRefining": "true",  # odometry links corrected by ICP
    "Grid/RangeMin": "0.2",  # "ignore laser scan points on the robot itself"
    "Optimizer/GravitySigma": "0",  # no IMU constraints: the robot is planar
    # What rtabmap_slam's node does with subscribe_scan and no camera: the local grids from the scan (it sets
    # Grid/Sensor 0 itself, with a warning), and it makes them because it publishes the map.
    "Grid/Sensor": "0",
    "RGBD/CreateOccupancyGrid": "true",
    # As for the TurtleBot2: the only optimiser this build has.
    "Optimizer/Strategy": "0",
}
"""RTAB-Map's LiDAR-only TurtleBot3 launch; every other parameter keeps the library's default. Without images there
are no visual words: loops close only by proximity in space (ICP between scans of nearby nodes, RTAB-Map's
default RGBD/ProximityBySpace)."""

LAUNCH_OF_ROBOT: dict[str, dict[str, str]] = {"turtlebot2": DEMO_TURTLEBOT_MAPPING, "turtlebot3": TURTLEBOT3_SCAN}
"""The launch real RTAB-Map runs with on each robot."""

ODOMETRY_VARIANCE = 0.001
"""odom_tf_linear_variance and odom_tf_angular_variance of the demo launch."""


def rtabmap_text(value: float | int | bool | str) -> str:
    """A value as RTAB-Map's parameter text: true/false, whole numbers without a point, other floats as Python
    writes them (every consumer — the bridge, rtabmap-reprocess's argv, exported INI/YAML files — parses these)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return str(value)
