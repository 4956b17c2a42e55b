"""The pose graph: gtsam ISAM2 over odometry and loop-closure links, with RTAB-Map's OptimizeMaxError check.

Odometry links carry the demo launch's fixed variance (0.001); loop links carry their registration
covariance, unclamped (RGBD/LoopCovLimited=false), so a closure is stiff next to odometry. After new closures
are optimised, every link's error over its σ is checked as RTAB-Map 0.23 does (the largest translation
component, the yaw): if the worst ratio exceeds OptimizeMaxError the new closures are removed again.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import gtsam
import numpy as np

from slam_runner.se2 import between, compose, wrap

PRIOR_SIGMA = 1e-6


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
    _isam: gtsam.ISAM2 = field(default_factory=lambda: gtsam.ISAM2(gtsam.ISAM2Params()))
    _poses: list[np.ndarray] = field(default_factory=list)
    _links: list[Link] = field(default_factory=list)
    _neighbours: list[list[int]] = field(default_factory=list)  # per node, the nodes a kept link joins it to
    last_error_ratio: float = 0.0

    def __len__(self) -> int:
        return len(self._poses)

    @property
    def poses(self) -> np.ndarray:
        """(n, 3) current estimates in node order."""
        return np.array(self._poses) if self._poses else np.zeros((0, 3))

    def pose(self, node: int) -> np.ndarray:
        return self._poses[node]

    def add_node(self, node: int, odometry_link: Link | None, initial: np.ndarray) -> None:
        """A node, chained to the previous one by an odometry link (the first node is anchored at `initial`).

        Nodes are numbered 0, 1, 2, … in the order they are added, which is also gtsam's key order.
        """
        if node != len(self._poses):
            raise ValueError(f"nodes must be added in order: expected {len(self._poses)}, got {node}")
        graph, values = gtsam.NonlinearFactorGraph(), gtsam.Values()
        if odometry_link is None:
            noise = gtsam.noiseModel.Diagonal.Sigmas(np.full(3, PRIOR_SIGMA))
            graph.add(gtsam.PriorFactorPose2(node, gtsam.Pose2(*initial), noise))
        else:
            graph.add(self._factor(odometry_link))
        values.insert(node, gtsam.Pose2(*initial))
        self._isam.update(graph, values)
        self._poses.append(np.asarray(initial, dtype=float))
        self._neighbours.append([])
        if odometry_link is not None:
            self._keep(odometry_link)

    def odometry_link(self, source: int, to: int, measured: np.ndarray) -> Link:
        v = self.odometry_variance
        return Link(source, to, tuple(float(m) for m in measured), v, v)

    def try_closures(self, links: list[Link]) -> bool:
        """Add loop links, optimise, and keep them only if no link's error exceeds OptimizeMaxError σ."""
        graph = gtsam.NonlinearFactorGraph()
        for link in links:
            graph.add(self._factor(link))
        result = self._isam.update(graph, gtsam.Values())
        new_indices = list(result.getNewFactorsIndices())
        for _ in range(2):  # a large correction needs a few relinearisations to converge
            self._isam.update()
        estimate = gtsam.utilities.extractPose2(self._isam.calculateEstimate())
        ratio = self._worst_error_ratio(estimate, [*self._links, *links])
        self.last_error_ratio = ratio
        if self.optimize_max_error > 0 and ratio > self.optimize_max_error:
            self._isam.update(gtsam.NonlinearFactorGraph(), gtsam.Values(), new_indices)
            return False
        for link in links:
            self._keep(link)
        self._poses = list(estimate)
        return True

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

    def _worst_error_ratio(self, poses: np.ndarray, links: list[Link]) -> float:
        if not links:
            return 0.0
        src = np.array([link.source for link in links])
        dst = np.array([link.to for link in links])
        measured = np.array([link.measured for link in links])
        optimised = between(poses[src], poses[dst])
        # RTAB-Map's graph::computeMaxGraphErrors: the largest translation component's difference, and the yaw's
        linear = np.abs(measured[:, :2] - optimised[:, :2]).max(axis=1) / np.sqrt([lk.linear_variance for lk in links])
        angular = np.abs(wrap(optimised[:, 2] - measured[:, 2])) / np.sqrt([lk.angular_variance for lk in links])
        return float(max(linear.max(), angular.max()))

    @staticmethod
    def _factor(link: Link) -> gtsam.BetweenFactorPose2:
        sigmas = np.sqrt([link.linear_variance, link.linear_variance, link.angular_variance])
        return gtsam.BetweenFactorPose2(
            link.source, link.to, gtsam.Pose2(*link.measured), gtsam.noiseModel.Diagonal.Sigmas(sigmas)
        )

    def predict(self, node: int, delta: np.ndarray) -> np.ndarray:
        """Where a node `delta` (in `node`'s frame) beyond `node` would be."""
        return compose(self.pose(node), delta)
