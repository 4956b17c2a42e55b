"""One run as it was asked for: the value `simulate` hands every back-end's run function, and the result builder
reads the run's identity from."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from slam_runner.runs.recording import Recording
from slam_runner.runs.setups import Mode, physical_seed
from slam_runner.sensors.platform import Platform, platform


@dataclass(frozen=True)
class RunRequest:
    params: dict[str, float | int | bool]
    """The candidate's values, by the back-end's parameter names."""
    world: str
    mode: Mode
    odometry: str
    seed: int
    time_cap_s: float
    recording: Recording | None = None
    """Setup 1's frames for the mimic (made on demand if None)."""
    recording_seed: int = 0
    robot: str = "turtlebot2"
    started: float = field(default_factory=time.perf_counter)
    """When the run was asked for (perf_counter): its duration counts from here."""

    @property
    def physical_seed(self) -> int:
        """The seed of the world's own noise (fixed in setup 2)."""
        return physical_seed(self.mode, self.seed)

    @property
    def platform(self) -> Platform:
        return platform(self.odometry, self.robot)
