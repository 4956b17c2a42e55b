"""The seam between a run and a SLAM back-end: what a back-end is given, what it answers, what it leaves.

A run (runs.closed_loop, runs.mimic's replay, a recording) drives any back-end the same way: one `Frame` per 1 Hz
keyframe to `process`, `estimate` for the map-frame pose the navigation sees, `live_window` for the map the
explorer plans on, and one `finish()` at the end. Whatever the back-end, `finish` gives a `BackendResult`, from
which runs.result builds every RunResult — so the objectives, the ground truth and the report read all back-ends
alike.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar, Literal, Protocol

import numpy as np

from slam_runner.maps.occupancy import OccupancyMap
from slam_runner.sensors.frame import Frame
from slam_runner.truth.closures import Judgement

ClosureKind = Literal["global", "proximity"]


@dataclass(frozen=True)
class Closure:
    """One accepted loop closure between two nodes (by the back-end's node ids), judged against the truth."""

    older: int
    newer: int
    kind: ClosureKind
    wrong: bool
    judgement: Judgement | None = None
    """How far the closure's transform is off the truth, where the nodes' true poses are known."""
    evidence: dict[str, float] = field(default_factory=dict)
    """The back-end's own figures for this closure, under RTAB-Map's statistic names (truth.closures.ClosureRecord)."""


@dataclass(frozen=True)
class BackendResult:
    """What a finished back-end leaves: its graph's nodes with estimated and true poses, the maps, η's local
    grids, its accepted closures and its own statistics."""

    node_ids: list[int]
    estimated: np.ndarray
    """(n, 3) optimised poses of `node_ids`, oldest first."""
    truth: np.ndarray
    """(n, 3) the same nodes' true poses, in the start's frame."""
    estimated_map: OccupancyMap
    """The map of the nodes' scans at the estimated poses: what ground truth compares with the world."""
    reference_map: OccupancyMap
    """The same scans at the true poses, on `estimated_map`'s canvas: the best map those scans can make."""
    local_grids: list[tuple[float, float]]
    """Per node, its local grid's (obstacle, empty) cells: the thesis's η is the mean of obstacle / both."""
    closures: list[Closure]
    closures_rejected: int
    stats: dict[str, float | int | str]
    map_file: bytes | None = None
    """The back-end's own PGM of the objective map, kept as it wrote it (its header names the writer)."""
    closure_total: int | None = None
    """A back-end that reports only how many closures it accepted, not which (rtabmap-reprocess)."""

    @property
    def closures_accepted(self) -> int:
        return len(self.closures) if self.closure_total is None else self.closure_total


class Backend(Protocol):
    """A SLAM back-end driven one keyframe at a time (the mimic, real RTAB-Map through its bridge)."""

    wants_images: ClassVar[bool]
    """Whether `process` needs the frame's rendered RGB-D images (rendering costs more than the rest of a frame)."""
    wants_mimic_inputs: ClassVar[bool]
    """Whether `process` reads a Kinect frame's simulated scan and visual words (the mimic's own inputs;
    real RTAB-Map makes both from the images). A LiDAR's frame always carries its scan."""

    def process(self, frame: Frame) -> None:
        """One keyframe: the back-end adds a node, merges it, or drops it, and may close loops."""

    def estimate(self, odom: np.ndarray) -> np.ndarray:
        """The map-frame pose at odometry reading `odom` (what /map → base_link gives the navigation)."""

    def live_window(self) -> OccupancyMap | None:
        """The live map as the explorer plans on it (10 cm cells, cropped); None before there is one."""

    def finish(self) -> BackendResult:
        """The end of the run: the graph, the maps and the statistics (called once, after the last frame)."""
