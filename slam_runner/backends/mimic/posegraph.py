"""The pose graph: odometry and loop-closure links, optimised by TORO as RTAB-Map 0.23.8 does, with its
OptimizeMaxError check.

Odometry links carry the demo launch's fixed variance (0.001); loop links carry their registration
covariance, unclamped (RGBD/LoopCovLimited=false), so a closure is stiff next to odometry. Between closures a new
node's pose is the last optimised pose plus odometry (RTAB-Map's map correction). When closures are added the
whole graph is optimised as Rtabmap::optimizeGraph does it: its initial poses recomputed from the root along the
odometry links (Optimizer::getConnectedGraph, neighbours first), then TORO (`toro`, Optimizer/Iterations). Every
link's error over its σ is then checked as RTAB-Map 0.23 does (the largest translation component, the yaw): if
the worst ratio exceeds OptimizeMaxError the new closures are removed again and the poses stay as they were.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from slam_runner.backends.mimic import toro
from slam_runner.se2 import between, compose, inverse, wrap

OPTIMIZER_EPSILON = 1e-5
"""Optimizer/Epsilon: the launch leaves it, and RTAB-Map 0.23.8 built without g2o or GTSAM defaults it to 1e-5
(Parameters.h)."""


@dataclass(frozen=True)
class Link:
    """A constraint: node `to`'s pose in node `source`'s frame, with linear and angular variances."""

    source: int
    to: int
    measured: tuple[float, float, float]
    linear_variance: float
    angular_variance: float


@dataclass
class PoseGraph:
    odometry_variance: float = 0.001
    optimize_max_error: float = 3.0
    iterations: int = 20
    _poses: list[np.ndarray] = field(default_factory=list)
    _odometry: list[Link | None] = field(default_factory=list)  # per node, the odometry link that reached it
    _links: list[Link] = field(default_factory=list)
    _neighbours: list[list[int]] = field(default_factory=list)  # per node, the nodes a kept link joins it to
    last_error_ratio: float = 0.0
    """The last check's worst translation error over its σ (RTAB-Map's Loop/Optimization_max_error_ratio)."""
    last_angular_error_ratio: float = 0.0
    """… and yaw error over its σ (Loop/Optimization_max_ang_error_ratio); either above OptimizeMaxError refuses."""

    def __len__(self) -> int:
        return len(self._poses)

    @property
    def poses(self) -> np.ndarray:
        """(n, 3) current estimates in node order."""
        return np.array(self._poses) if self._poses else np.zeros((0, 3))

    def pose(self, node: int) -> np.ndarray:
        return self._poses[node]

    def add_node(self, node: int, odometry_link: Link | None, initial: np.ndarray) -> None:
        """A node at `initial`, chained to an earlier one by an odometry link (the first node, without one, is the
        root: it stays where it is put). Nodes are numbered 0, 1, 2, … in the order they are added."""
        if node != len(self._poses):
            raise ValueError(f"nodes must be added in order: expected {len(self._poses)}, got {node}")
        self._poses.append(np.asarray(initial, dtype=float))
        self._odometry.append(odometry_link)
        self._neighbours.append([])
        if odometry_link is not None:
            self._keep(odometry_link)

    def odometry_link(self, source: int, to: int, measured: np.ndarray) -> Link:
        v = self.odometry_variance
        return Link(source, to, tuple(float(m) for m in measured), v, v)

    def try_closures(self, links: list[Link]) -> bool:
        """Add loop links, optimise, and keep them only if no link's error exceeds OptimizeMaxError σ."""
        candidate = [*self._links, *links]
        estimate = self._optimised(candidate)
        self.last_error_ratio, self.last_angular_error_ratio = _worst_error_ratios(estimate, candidate)
        worst = max(self.last_error_ratio, self.last_angular_error_ratio)
        if self.optimize_max_error > 0 and worst > self.optimize_max_error:
            return False
        for link in links:
            self._keep(link)
        self._poses = list(estimate)
        return True

    def _optimised(self, links: list[Link]) -> np.ndarray:
        """TORO over `links` from the odometry chain's poses; links handed over older node first, as
        Memory::getMetricConstraints collects them (by the older node, then the newer)."""
        ordered = sorted((_older_first(lk) for lk in links), key=lambda lk: (lk.source, lk.to))
        edges = np.array([(lk.source, lk.to) for lk in ordered], dtype=np.int64).reshape(-1, 2)
        measured = np.array([lk.measured for lk in ordered], dtype=float).reshape(-1, 3)
        information = np.zeros((len(ordered), 3, 3))
        for k, lk in enumerate(ordered):
            information[k] = np.diag([1 / lk.linear_variance, 1 / lk.linear_variance, 1 / lk.angular_variance])
        return toro.optimise(self._odometry_chain(), edges, measured, information, self.iterations, OPTIMIZER_EPSILON)

    def _odometry_chain(self) -> np.ndarray:
        """Every node's pose by odometry alone from the root (a node no odometry link reached keeps its own)."""
        chain = np.array(self._poses, dtype=float)
        for node, link in enumerate(self._odometry):
            if link is not None:
                chain[node] = compose(chain[link.source], np.array(link.measured))
        return chain

    def within_depth(self, node: int, depth: int) -> set[int]:
        """The nodes a path of at most `depth` nodes joins to `node`, over every kept link (RTAB-Map's
        RGBD/ProximityMaxGraphDepth test, Rtabmap.cpp: the path from the current node, `path.size() <= depth`).
        RTAB-Map's path is A*'s metrically shortest; this is the one of fewest links, which is never longer."""
        reached, frontier = {node}, [node]
        for _ in range(depth - 1):
            frontier = [n for f in frontier for n in self._neighbours[f] if n not in reached]
            if not frontier:
                break
            reached.update(frontier)
        return reached

    def _keep(self, link: Link) -> None:
        self._links.append(link)
        self._neighbours[link.source].append(link.to)
        self._neighbours[link.to].append(link.source)

    def predict(self, node: int, delta: np.ndarray) -> np.ndarray:
        """Where a node `delta` (in `node`'s frame) beyond `node` would be."""
        return compose(self.pose(node), delta)


def _older_first(link: Link) -> Link:
    if link.source < link.to:
        return link
    measured = inverse(np.array(link.measured))
    return Link(link.to, link.source, tuple(float(m) for m in measured), link.linear_variance, link.angular_variance)


def _worst_error_ratios(poses: np.ndarray, links: list[Link]) -> tuple[float, float]:
    """RTAB-Map's graph::computeMaxGraphErrors: over the links, the largest translation component's difference
    and the yaw's, each over the link's σ."""
    if not links:
        return 0.0, 0.0
    src = np.array([link.source for link in links])
    dst = np.array([link.to for link in links])
    measured = np.array([link.measured for link in links])
    optimised = between(poses[src], poses[dst])
    linear = np.abs(measured[:, :2] - optimised[:, :2]).max(axis=1) / np.sqrt([lk.linear_variance for lk in links])
    angular = np.abs(wrap(optimised[:, 2] - measured[:, 2])) / np.sqrt([lk.angular_variance for lk in links])
    return float(linear.max()), float(angular.max())
