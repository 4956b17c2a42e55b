"""The explorer plans from the robot's cell, and from the nearest free cell when the estimate is off free space."""

from __future__ import annotations

import numpy as np

from slam_runner.maps.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyMap
from slam_runner.runs.explorer import Explorer

RESOLUTION_M = 0.1


def _corridor() -> OccupancyMap:
    """A 3.9 m x 1 m free corridor (walls above, below and at its left end) open at its right end onto unknown
    space; the map's origin at (0, 0), so cell (row, col) centres at ((col + 0.5) / 10, (row + 0.5) / 10) m."""
    grid = np.full((30, 60), UNKNOWN, dtype=np.int8)  # axes: (row = y, col = x)
    grid[8:22, 5:45] = OCCUPIED
    grid[10:20, 6:45] = FREE  # the corridor's free floor; unknown from column 45 on: the frontier
    return OccupancyMap(grid, RESOLUTION_M, (0.0, 0.0, 0.0))


def test_a_robot_on_free_floor_plans_to_the_frontier():
    plan = Explorer().plan(_corridor(), np.array([1.0, 1.5]))
    assert plan is not None and plan.goal[0] > 4.4  # the corridor's open end
    assert np.allclose(plan.path[0], [1.05, 1.55])  # from the robot's own cell


def test_an_estimate_on_unknown_cells_plans_from_the_nearest_free_cell_and_blacklists_nothing():
    """An estimate 0.6 m left of the corridor's floor, beyond its end wall (a real back-end's map lagging the
    robot): from its own cell nothing is reachable, which before ended the exploration ("no frontier left")."""
    explorer = Explorer()
    plan = explorer.plan(_corridor(), np.array([0.05, 1.5]))
    assert plan is not None and plan.goal[0] > 4.4
    assert np.allclose(plan.path[0], [0.65, 1.55])  # column 6, the free cell nearest the estimate
    assert explorer.blacklist == []


def test_an_estimate_off_the_map_plans_from_the_nearest_free_cell():
    plan = Explorer().plan(_corridor(), np.array([-2.0, 1.5]))
    assert plan is not None and plan.goal[0] > 4.4 and np.allclose(plan.path[0], [0.65, 1.55])


def test_no_free_cell_is_no_plan():
    empty = OccupancyMap(np.full((10, 10), UNKNOWN, dtype=np.int8), RESOLUTION_M, (0.0, 0.0, 0.0))
    assert Explorer().plan(empty, np.array([0.5, 0.5])) is None
