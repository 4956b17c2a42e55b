"""explore_lite on the live map, and a navfn-like planner (hrnr/m-explore, turtlebot_navigation).

Frontiers: unknown cells with a free 4-neighbour in the free region reachable from the robot, grouped with
8-connectivity, kept if at least min_frontier_size (0.75 m) long. Cost, as explore_lite computes it (with its
resolution quirk): potential_scale·distance·0.05 − gain_scale·size. The cheapest frontier not near a
blacklisted goal is planned to; a frontier that cannot be planned to is blacklisted. The planner is a
cost-weighted shortest path (skimage MCP) over free cells: unknown is impassable (allow_unknown false),
cells within 0.20 m of an obstacle are lethal, and inflation cost decays as exp(−5·(d − 0.2)) out to 0.5 m.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage
from skimage.graph import MCP_Geometric

from slam_runner.maps.occupancy import OccupancyMap

POTENTIAL_SCALE = 3.0
GAIN_SCALE = 1.0
EXPLORE_LITE_RESOLUTION_QUIRK = 0.05
MIN_FRONTIER_SIZE_M = 0.75
BLACKLIST_RADIUS_M = 0.25  # 5 cells of the 5 cm map
LETHAL_RADIUS_M = 0.20
INFLATION_RADIUS_M = 0.5
GOAL_TOLERANCE_M = 0.6  # how far from the frontier point the planner may stop (in free space)

FOUR = ndimage.generate_binary_structure(2, 1)
EIGHT = ndimage.generate_binary_structure(2, 2)


@dataclass(frozen=True)
class Plan:
    goal: np.ndarray  # the frontier point (x, y), metres
    path: np.ndarray  # (K, 2) waypoints, metres, robot first


@dataclass
class Explorer:
    blacklist: list[np.ndarray] = field(default_factory=list)

    def plan(self, live: OccupancyMap, robot_xy: np.ndarray) -> Plan | None:
        """The next exploration goal and a path to it, or None when no reachable frontier is left.

        Planned from the robot's cell; when that fails and the cell is not free space (the estimate sits on an
        unknown or occupied cell, or off the map: a real back-end's map can lag the robot, a correction can move
        it), planned again from the nearest free cell — frontiers unreachable only from the robot's cell are
        not blacklisted."""
        res, (ox, oy, _) = live.resolution_m, live.origin_m
        robot = np.floor((robot_xy - (ox, oy)) / res).astype(int)[::-1]  # (row, col)
        rows, cols = live.grid.shape
        inside = bool(0 <= robot[0] < rows and 0 <= robot[1] < cols)
        if inside:
            kept = len(self.blacklist)
            plan = self._plan_from(live, robot)
            if plan is not None or live.free[tuple(robot)]:
                return plan
            del self.blacklist[kept:]
        nearest = self._nearest_free(live.free, robot)
        return None if nearest is None else self._plan_from(live, nearest)

    def _plan_from(self, live: OccupancyMap, start: np.ndarray) -> Plan | None:
        occupied, free = live.occupied, live.free
        res, (ox, oy, _) = live.resolution_m, live.origin_m
        region = self._reachable(free, start)
        if region is None:
            return None
        unknown = ~(occupied | free)
        frontier = unknown & ndimage.binary_dilation(region, FOUR)
        labels, count = ndimage.label(frontier, EIGHT)
        if count == 0:
            return None
        clearance = ndimage.distance_transform_edt(~occupied) * res
        costs = self._costs(region, clearance)
        costs[tuple(start)] = 1.0  # the robot's own cell is always a valid start
        mcp = MCP_Geometric(costs, fully_connected=True)
        cumulative, _ = mcp.find_costs([tuple(start)])
        for goal_cell in self._ranked_frontiers(labels, count, start, res):
            goal_xy = (goal_cell[::-1] + 0.5) * res + (ox, oy)
            if any(np.hypot(*(goal_xy - b)) < BLACKLIST_RADIUS_M for b in self.blacklist):
                continue
            target = self._nearest_reachable(cumulative, goal_cell, res)
            if target is None:
                self.blacklist.append(goal_xy)
                continue
            path_cells = np.array(mcp.traceback(tuple(target)), dtype=float)
            return Plan(goal=goal_xy, path=(path_cells[:, ::-1] + 0.5) * res + (ox, oy))
        return None

    @staticmethod
    def _nearest_free(free: np.ndarray, cell: np.ndarray) -> np.ndarray | None:
        """The free cell nearest `cell` (which may lie outside the grid), nearest row then column of equals."""
        cells = np.argwhere(free)
        if cells.size == 0:
            return None
        distance = np.hypot(*(cells - cell).T)
        return cells[int(np.argmin(distance))]

    def reject(self, plan: Plan) -> None:
        """explore_lite's blacklist: the goal was aborted or made no progress."""
        self.blacklist.append(plan.goal)

    @staticmethod
    def _reachable(free: np.ndarray, start: np.ndarray) -> np.ndarray | None:
        labels, _ = ndimage.label(free, FOUR)
        label = labels[tuple(start)]
        if label == 0:  # the robot's cell is not free yet: take the nearest free component
            if not free.any():
                return None
            _, (ri, ci) = ndimage.distance_transform_edt(~free, return_indices=True)
            label = labels[ri[tuple(start)], ci[tuple(start)]]
        return labels == label

    @staticmethod
    def _costs(region: np.ndarray, clearance: np.ndarray) -> np.ndarray:
        inflation = np.where(clearance < INFLATION_RADIUS_M, 10.0 * np.exp(-5.0 * (clearance - LETHAL_RADIUS_M)), 0.0)
        costs = 1.0 + inflation
        costs[~region | (clearance < LETHAL_RADIUS_M)] = np.inf
        return costs

    @staticmethod
    def _ranked_frontiers(labels: np.ndarray, count: int, start: np.ndarray, res: float) -> list[np.ndarray]:
        """Frontier cells nearest each frontier's centroid, cheapest frontier first."""
        index = np.arange(1, count + 1)
        sizes = ndimage.sum_labels(np.ones_like(labels), labels, index)
        ranked = []
        for label, size in zip(index, sizes, strict=True):
            if size * res < MIN_FRONTIER_SIZE_M:
                continue
            cells = np.argwhere(labels == label)
            distance = np.hypot(*(cells - start).T).min() * res
            centroid = cells.mean(axis=0)
            middle = cells[np.argmin(np.hypot(*(cells - centroid).T))]
            cost = POTENTIAL_SCALE * distance * EXPLORE_LITE_RESOLUTION_QUIRK - GAIN_SCALE * size * res
            ranked.append((cost, label, middle))
        ranked.sort(key=lambda item: (item[0], item[1]))
        return [middle for _, _, middle in ranked]

    @staticmethod
    def _nearest_reachable(cumulative: np.ndarray, goal: np.ndarray, res: float) -> np.ndarray | None:
        radius = int(np.ceil(GOAL_TOLERANCE_M / res))
        r0, c0 = np.maximum(goal - radius, 0)
        window = cumulative[r0 : goal[0] + radius + 1, c0 : goal[1] + radius + 1]
        reachable = np.argwhere(np.isfinite(window))
        if reachable.size == 0:
            return None
        cells = reachable + np.array([r0, c0])
        distance = np.hypot(*(cells - goal).T)
        within = distance * res <= GOAL_TOLERANCE_M
        if not within.any():
            return None
        cells, distance = cells[within], distance[within]
        return cells[np.lexsort((cells[:, 1], cells[:, 0], distance))[0]]
