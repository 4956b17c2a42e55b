"""Which robots each back-end maps with, the first its default: the mimic a TurtleBot2's Kinect, real RTAB-Map a
TurtleBot2's Kinect or a TurtleBot3's LiDAR (its LiDAR-only mode), GMapping a TurtleBot3's LiDAR."""

from __future__ import annotations

ROBOTS_OF_BACKEND: dict[str, tuple[str, ...]] = {
    "mimic": ("turtlebot2",),
    "rtabmap": ("turtlebot2", "turtlebot3"),
    "gmapping": ("turtlebot3",),
}
ROBOT_OF_BACKEND = {backend: robots[0] for backend, robots in ROBOTS_OF_BACKEND.items()}
"""Each back-end's robot when none is named."""
BACKENDS: tuple[str, ...] = tuple(ROBOTS_OF_BACKEND)


def robot_problem(backend: str, robot: str | None) -> str | None:
    """Why `backend` cannot map with `robot`, or None (None: the back-end's own)."""
    robots = ROBOTS_OF_BACKEND[backend]
    if robot is None or robot in robots:
        return None
    return f"maps with the {' or the '.join(robots)}, not the {robot}"
