"""The pieces between the simulated robot and real RTAB-Map that need no RTAB-Map: the rendered Kinect, the scan
made from its depth image, the thesis's η on local grids, and maps moved between canvases."""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from slam_runner.backends.rtabmap.backend import live_window_of
from slam_runner.backends.rtabmap.bridge import GridMap
from slam_runner.maps.grid import LogOddsGrid, assemble, local_grid_counts, local_map_eta
from slam_runner.maps.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyMap, on_canvas, planning_window
from slam_runner.sensors.kinect import _noise, render_kernel, render_rgbd, scene_of, sensor_images
from slam_runner.sensors.platform import CAMERA_HEIGHT_M, CAMERA_OFFSET_X_M, platform
from slam_runner.sensors.scan import scan_from_depth
from slam_runner.world.model import load_world

GAZEBO, KOBUKI = platform("gazebo").camera, platform("kobuki").camera


def test_depth_of_a_wall_ahead_is_its_distance_along_the_axis():
    world = load_world("roboticslab")  # interior [0, 6]²: the east wall's inner face is at x = 6
    frame = render_rgbd(world, GAZEBO, np.array([3.0, 3.0, 0.0]), np.random.default_rng(0))
    centre = frame.depth_mm[240, 320]
    assert centre == pytest.approx(3000, abs=2)  # 3 m straight ahead, in millimetres
    assert frame.bgr.shape == (480, 640, 3) and frame.depth_mm.dtype == np.uint16


def test_rendering_is_deterministic_and_noise_follows_the_seed():
    world = load_world("roboticslab")
    pose = np.array([2.0, 2.5, 0.7])
    a, b = (render_rgbd(world, KOBUKI, pose, np.random.default_rng(5)) for _ in range(2))
    c = render_rgbd(world, KOBUKI, pose, np.random.default_rng(6))
    assert np.array_equal(a.depth_mm, b.depth_mm) and np.array_equal(a.bgr, b.bgr)
    assert not np.array_equal(a.depth_mm, c.depth_mm)  # the Kinect's noise is drawn from the seed
    g1, g2 = (render_rgbd(world, GAZEBO, pose, np.random.default_rng(s)) for s in (5, 6))
    assert np.array_equal(g1.depth_mm, g2.depth_mm)  # Gazebo's camera has none


def _raw_view(world_name: str, pose: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    s = scene_of(load_world(world_name))
    return render_kernel(
        s.edges, s.edge_part, s.edge_s0, s.edge_shade, s.part_z, s.part_texture, s.part_seed, s.part_frame,
        s.texture, s.colour, s.ceiling_m, *pose, CAMERA_HEIGHT_M, GAZEBO.fx, GAZEBO.fx, GAZEBO.cx, GAZEBO.cy,
        GAZEBO.width_px, GAZEBO.height_px,
    )  # fmt: skip


def test_columns_rendered_in_parallel_are_the_columns_rendered_alone():
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        alone = _raw_view("tb3_office", (0.5, 2.4, 0.3))
        numba.set_num_threads(max(2, threads))
        parallel = _raw_view("tb3_office", (0.5, 2.4, 0.3))
    finally:
        numba.set_num_threads(threads)
    assert all(np.array_equal(a, b) for a, b in zip(alone, parallel, strict=True))


def test_a_noiseless_frame_is_numpys_rounding_of_the_render():
    """Gazebo's camera: depth in mm (round half to even, 0 outside 0.4–5 m) and BGR8 (clip(v·255 + 0.5)) as the
    NumPy expressions the renderer used before computing them in its kernel give them, pixel for pixel."""
    image, depth = _raw_view("roboticslab", (2.0, 2.5, 0.7))
    valid = (depth > GAZEBO.depth_min_m) & (depth < GAZEBO.depth_max_m)
    expected_mm = np.where(valid, np.round(depth * 1000.0), 0).astype(np.uint16)
    expected_bgr = np.clip(image * 255.0 + 0.5, 0, 255).astype(np.uint8)
    bgr, depth_mm = sensor_images(image, depth, np.uint64(0), 0.0, 0.0, GAZEBO.depth_min_m, GAZEBO.depth_max_m)
    assert np.array_equal(depth_mm, expected_mm) and np.array_equal(bgr, expected_bgr)
    assert 0 < valid.mean() < 1  # both sides of the range are in the view


def test_pixel_noise_is_a_unit_normal_per_pixel_and_channel():
    draws = np.array([_noise(np.uint64(5), pixel, channel) for pixel in range(40_000) for channel in range(2)])
    assert abs(draws.mean()) < 0.02 and draws.std() == pytest.approx(1.0, abs=0.02)
    assert np.abs(draws).max() <= 2 * math.sqrt(3)  # four uniform slices, centred and scaled: at most ±3.46
    assert np.corrcoef(draws[0::2], draws[1::2])[0, 1] == pytest.approx(0.0, abs=0.03)  # channels independent


def test_identical_objects_look_identical():
    """The two bookshelves share one layout: the same view of each gives the same pixels (aliasing)."""
    world = load_world("roboticslab")  # bookshelves at (0.18, 2.6) and (0.18, 3.8), both facing east
    views = [render_rgbd(world, GAZEBO, np.array([1.2, y, math.pi]), np.random.default_rng(0)) for y in (2.6, 3.8)]
    middle = (slice(200, 280), slice(280, 360))  # the shelf fills the centre of both views
    assert views[0].bgr[middle].std() > 10  # textured, not a flat colour
    assert np.array_equal(views[0].bgr[middle], views[1].bgr[middle])


def test_the_scan_is_depthimage_to_laserscan_of_the_depth_image():
    depth = np.full((480, 640), 2000, np.uint16)  # a flat wall 2 m ahead
    depth[:, :10] = 0  # no return in the first columns
    ranges = scan_from_depth(depth, GAZEBO, range_min_m=0.45)
    x = (np.arange(640) + 0.5 - GAZEBO.cx) / GAZEBO.fx
    assert np.allclose(ranges[10:], 2.0 * np.sqrt(1 + x[10:] ** 2), atol=1e-6)
    assert np.isnan(ranges[:10]).all()


def test_local_map_eta_counts_hit_points_and_empty_cells_as_rtabmap_does():
    bearings = np.linspace(-0.5, 0.5, 160)
    ranges = np.full(160, 2.0, np.float32)
    ranges[:20] = np.nan  # no returns
    obstacles, empty = local_grid_counts(bearings, ranges, 0.05, 0.0)
    assert obstacles == 140  # the hit points, not their cells
    fan_m2 = 0.5 * 2.0**2 * (bearings[-1] - bearings[20])
    assert empty * 0.05**2 == pytest.approx(fan_m2, rel=0.15)  # the traced free cells fill the fan
    assert local_map_eta([(10, 90), (30, 70), (0, 0)]) == pytest.approx(0.2)  # empty local maps are skipped


def test_rtabmap_grid_is_pooled_to_the_explorers_resolution():
    cells = np.full((40, 40), UNKNOWN, np.int8)
    cells[10:30, 10:30] = FREE
    cells[15, 15] = OCCUPIED
    live = live_window_of(GridMap(cells=cells, x_min_m=-1.0, y_min_m=-1.0, cell_m=0.05))
    assert live.resolution_m == pytest.approx(0.10)
    assert (live.grid == OCCUPIED).sum() == 1  # an occupied 5 cm cell makes its 10 cm cell occupied
    assert (live.grid == FREE).sum() == 10 * 10 - 1
    ox, oy, _ = live.origin_m
    assert (ox, oy) == pytest.approx((-1.0 + 2 * 0.10, -1.0 + 2 * 0.10))  # cropped to known cells plus a margin


def test_the_planning_window_of_a_patch_does_not_depend_on_the_unknown_canvas_around_it():
    """Only the known part of the live canvas is pooled: the same patch on a tight canvas and on a large one
    (offset by whole 10 cm cells, as the live map's canvas is) gives the same cells at the same place."""
    rng = np.random.default_rng(7)
    patch = rng.choice(np.array([UNKNOWN, FREE, 10, 50, OCCUPIED], np.int8), size=(36, 22))
    tight = OccupancyMap(patch, 0.05, (1.0, -2.0, 0.0))
    canvas = np.full((400, 300), UNKNOWN, np.int8)
    canvas[120 : 120 + 36, 64 : 64 + 22] = patch
    large = OccupancyMap(canvas, 0.05, (1.0 - 64 * 0.05, -2.0 - 120 * 0.05, 0.0))
    a, b = planning_window(tight, 0.10), planning_window(large, 0.10)
    assert a.resolution_m == b.resolution_m == pytest.approx(0.10)
    known = a.grid != UNKNOWN
    rows, cols = np.nonzero(known)
    shift_cols = round((a.origin_m[0] - b.origin_m[0]) / 0.10)
    shift_rows = round((a.origin_m[1] - b.origin_m[1]) / 0.10)
    assert np.array_equal(b.grid[rows + shift_rows, cols + shift_cols], a.grid[rows, cols])
    assert (b.grid != UNKNOWN).sum() == known.sum()
    assert (b.grid == OCCUPIED).sum() > 0 and (b.grid == FREE).sum() > 0


def test_a_map_moves_onto_another_canvas_cell_for_cell():
    small = OccupancyMap(np.full((2, 3), OCCUPIED, np.int8), 0.05, (0.10, 0.05, 0.0))
    big = OccupancyMap(np.full((10, 10), UNKNOWN, np.int8), 0.05, (0.0, 0.0, 0.0))
    placed = on_canvas(small, big)
    assert placed.grid.shape == (10, 10) and placed.origin_m == big.origin_m
    assert np.argwhere(placed.grid == OCCUPIED).tolist() == [[r, c] for r in (1, 2) for c in (2, 3, 4)]
    with pytest.raises(ValueError, match="resolutions differ"):
        on_canvas(OccupancyMap(np.zeros((2, 2), np.int8), 0.1), big)


@pytest.mark.parametrize("wall_m", [2.005, 2.025, 2.045])
@pytest.mark.parametrize("yaw", [0.0, math.pi / 2])
def test_a_scan_clears_only_the_cells_its_rays_cross(wall_m, yaw):
    """RTAB-Map ray-traces free space: nothing behind a wall is cleared, wherever in its cells the wall lies (a
    polygon through the returns, drawn half a cell off, cleared cells behind walls on the +x and +y sides, and
    the explorer then saw frontiers in them). The fan is mostly free: RTAB-Map keeps a local grid's empty cells as
    their lower corners, and a corner that lands on a global cell boundary (this scan's sensor sits on one) may
    fall into the neighbour's cell, leaving a cell of the fan unknown."""
    grid = LogOddsGrid(0.05, 5.0, sensor_x_m=CAMERA_OFFSET_X_M)
    bearings = np.linspace(-0.5, 0.5, 160)
    ranges = (wall_m / np.cos(bearings)).astype(np.float32)  # a wall `wall_m` ahead of the sensor
    base = np.array([-CAMERA_OFFSET_X_M * math.cos(yaw), -CAMERA_OFFSET_X_M * math.sin(yaw), yaw])
    grid.add_scan(base, bearings, ranges)  # the sensor at the origin, facing +x or +y
    occupancy = grid.to_map()

    def ahead_m(mask: np.ndarray) -> np.ndarray:
        rows, cols = np.nonzero(mask)
        x_m, y_m = (occupancy.origin_m[i] + (c + 0.5) * occupancy.resolution_m for i, c in ((0, cols), (1, rows)))
        return x_m * math.cos(yaw) + y_m * math.sin(yaw)

    wall_cell_m = (math.floor(wall_m / 0.05) + 0.5) * 0.05
    assert ahead_m(occupancy.free).max() < wall_cell_m  # the fan up to the wall, nothing beyond it
    assert occupancy.free.sum() > 0.8 * wall_m**2 * math.tan(0.5) / 0.05**2
    assert np.allclose(ahead_m(occupancy.occupied), wall_cell_m)  # the wall's own cells, and only those


def test_a_reused_map_is_a_fresh_one_and_a_changed_scan_is_recomputed():
    """Replay's reference maps come from a cache, and η's counts are cached per scan: both are keyed by the arrays'
    contents, so a scan changed in place (or another scan at the same address) is never served what an earlier
    one gave."""
    rng = np.random.default_rng(3)
    bearings = np.linspace(-0.5, 0.5, 160)
    scans = [rng.uniform(0.5, 4.0, 160).astype(np.float32) for _ in range(6)]
    poses = rng.uniform(-2, 2, (6, 3))
    X = CAMERA_OFFSET_X_M  # the scanner's offset
    for _ in range(2):  # the second pass is served from the cache
        reused_map = assemble(poses, scans, bearings, 0.05, 6.0, sensor_x_m=X, reuse=True)
        fresh_map = assemble(poses, [s.copy() for s in scans], bearings, 0.05, 6.0, sensor_x_m=X)
        assert np.array_equal(reused_map.grid, fresh_map.grid)
    assert not reused_map.grid.flags.writeable  # shared between candidates: nobody may change it
    scans[0][:40] = np.nan  # the same array, changed in place: the map changes too
    changed = assemble(poses, scans, bearings, 0.05, 6.0, sensor_x_m=X, reuse=True)
    fresh_map = assemble(poses, [s.copy() for s in scans], bearings, 0.05, 6.0, sensor_x_m=X)
    assert np.array_equal(changed.grid, fresh_map.grid)
    assert not np.array_equal(changed.grid, reused_map.grid)
    poses[1, 0] += 0.3  # keyed by the poses too
    moved = assemble(poses, scans, bearings, 0.05, 6.0, sensor_x_m=X, reuse=True)
    assert np.array_equal(moved.grid, assemble(poses, scans, bearings, 0.05, 6.0, sensor_x_m=X).grid)

    ranges = np.full(160, 2.0, np.float32)
    before = local_grid_counts(bearings, ranges, 0.05, 0.0)
    ranges[:80] = np.nan
    after = local_grid_counts(bearings, ranges, 0.05, 0.0)
    assert after[0] == 80 and before[0] == 160 and after[1] < before[1]
