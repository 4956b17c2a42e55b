"""A node's local grid and the global update, as RTAB-Map 0.23.8 makes them (util3d::rayTrace,
occupancy2DFromLaserScan, OccupancyGrid::update)."""

from __future__ import annotations

import math

import numpy as np

from slam_runner.maps.grid import LogOddsGrid, local_grid_counts
from slam_runner.maps.local_grid import FREE, OBSTACLE, UNKNOWN, _ray_trace, local_grid
from slam_runner.sensors.platform import platform
from slam_runner.sensors.scan import SCAN_BEAMS


def _traced(start: tuple[int, int], end: tuple[int, int], obstacles: tuple[tuple[int, int], ...] = ()) -> set:
    grid = np.full((12, 12), UNKNOWN, dtype=np.int8)
    for col, row in obstacles:
        grid[row, col] = OBSTACLE
    _ray_trace(*start, *end, grid)
    rows, cols = np.nonzero(grid == FREE)
    return set(zip(cols.tolist(), rows.tolist(), strict=True))


def test_a_ray_clears_the_columns_up_to_its_end_as_rtabmaps_raytrace_does():
    # slope 2/5: each column's rows between the line's heights at its two sides; the end's own column left out
    assert _traced((1, 1), (6, 3)) == {(1, 1), (2, 1), (3, 1), (3, 2), (4, 2), (5, 2), (5, 3)}
    assert _traced((2, 1), (2, 5)) == {(2, 1), (2, 2), (2, 3), (2, 4)}  # steep: the axes swap
    assert _traced((6, 3), (1, 3)) == {(6, 3), (5, 3), (4, 3), (3, 3), (2, 3)}  # leftwards


def test_a_ray_stops_where_it_enters_another_returns_cell():
    assert _traced((1, 1), (8, 1), obstacles=((4, 1),)) == {(1, 1), (2, 1), (3, 1)}


def test_a_wall_seen_at_a_grazing_angle_stays_whole_with_a_beam_per_image_column():
    """A wall 1 m to the left of the Kinect looking along it: beyond 2 m its beams meet the wall at under 27°.
    With a beam per image column, as depthimage_to_laserscan gives RTAB-Map, the wall keeps every cell out to
    5.5 m; every 4th column (the mimic's scan before) left 44 % of them unknown: contours in n_e."""
    camera = platform("gazebo").require_camera("the Kinect")
    bearings = camera.beam_bearings(SCAN_BEAMS) + math.radians(30) - 1e-3  # the image's right edge on the heading
    ranges = (1.0 / np.sin(bearings)).astype(np.float32)  # the wall y = 1 m
    keep = (bearings > 0.05) & (ranges < 6.0)
    for y in (0.0, 0.025):  # on a cell boundary and mid-cell
        grid = LogOddsGrid(0.05, 10.0, sensor_x_m=0.0)
        grid.add_scan(np.array([0.0, y, 0.0]), bearings[keep], ranges[keep])
        occupancy = grid.to_map()
        rows = {math.floor((1.0 + y + d - occupancy.origin_m[1]) / 0.05) for d in (-1e-3, 1e-3)}  # on a boundary: 2
        cols = [math.floor((x - occupancy.origin_m[0]) / 0.05) for x in np.arange(2.025, 5.5, 0.05)]
        wall = occupancy.occupied[min(rows) : max(rows) + 1, cols].any(axis=0)
        assert wall.all(), f"{(~wall).sum()} of {wall.size} wall cells not occupied"
        assert not occupancy.free[max(rows) + 1 :, :].any()  # nothing behind the wall is cleared


def test_a_ray_past_a_nearer_return_clears_nothing_behind_it():
    """A table leg 1 m ahead and the wall 3 m ahead on a beam through the leg's cell: RTAB-Map's ray stops at
    the leg, so the floor behind the leg stays unknown on that line."""
    grid = LogOddsGrid(0.05, 5.0, sensor_x_m=0.0)
    grid.add_scan(np.array([0.01, 0.01, 0.0]), np.array([0.0, 0.012]), np.array([1.0, 3.0], np.float32))
    occupancy = grid.to_map()
    row = math.floor((0.01 - occupancy.origin_m[1]) / 0.05)
    behind = [math.floor((x - occupancy.origin_m[0]) / 0.05) for x in np.arange(1.1, 2.9, 0.05)]
    assert occupancy.occupied[row, math.floor((1.01 - occupancy.origin_m[0]) / 0.05)]
    assert not occupancy.free[row, behind].any()


def test_a_local_grid_keeps_the_points_and_the_empty_cells_lower_corners():
    points = np.array([[1.0, 0.0], [1.0, 0.2]])
    grid = local_grid(points, (0.0, 0.0), 0.05)
    assert np.array_equal(grid.hits, points)
    corners = grid.empty
    assert len(corners) > 20 and np.all(corners[:, 0] < 1.0)  # the rays end before their returns' cells
    steps = (corners - corners.min(axis=0)) / 0.05
    assert np.allclose(steps, np.round(steps))  # one lattice of cell corners
    assert local_grid_counts(np.array([0.0, 0.2]), np.array([1.0, 1.02], np.float32), 0.05, 0.0)[0] == 2


def test_the_global_update_counts_a_node_once_per_cell():
    """Two returns in one cell are one hit of that node; the same scan again from a second node is a second."""
    bearings, ranges = np.array([0.0, 0.001]), np.array([2.0, 2.001], np.float32)
    grid = LogOddsGrid(0.05, 5.0, sensor_x_m=0.0)
    pose = np.array([0.01, 0.01, 0.0])
    grid.add_scan(pose, bearings, ranges)
    once = grid.logodds.max()
    grid.add_scan(pose, bearings, ranges)
    assert math.isclose(once, math.log(0.7 / 0.3), rel_tol=1e-6)
    assert math.isclose(grid.logodds.max(), 2 * math.log(0.7 / 0.3), rel_tol=1e-6)
