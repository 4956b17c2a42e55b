"""Which robot each back-end maps with: the Kinect's back-ends (the mimic, real RTAB-Map) a TurtleBot2, GMapping a
TurtleBot3's LiDAR."""

from __future__ import annotations

ROBOT_OF_BACKEND = {"mimic": "turtlebot2", "rtabmap": "turtlebot2", "gmapping": "turtlebot3"}
BACKENDS: tuple[str, ...] = tuple(ROBOT_OF_BACKEND)
