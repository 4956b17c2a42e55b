import json
import shutil
import subprocess
import sys

import cv2
import numpy as np
import pytest
from conftest import REAL_MAPS, needs_real_maps

from slam_runner.maps.files import MapFileError, decode_pgm, encode_pgm, grid_from_image, read_map, write_map
from slam_runner.maps.metrics import contour_count, corner_count, map_metrics
from slam_runner.maps.occupancy import OccupancyMap


def free_map(size: int = 60) -> np.ndarray:
    return np.zeros((size, size), dtype=np.int8)


def test_one_filled_square_has_four_corners_one_contour():
    grid = free_map()
    grid[20:30, 20:30] = 100
    m = map_metrics(OccupancyMap(grid, 0.05))
    assert (m.n_c, m.n_e) == (4, 1)
    assert m.eta_canvas == pytest.approx(100 / 3600)
    assert m.coverage_m2 == pytest.approx(3600 * 0.05**2)


def test_a_closed_room_has_eight_corners_and_two_contours():
    grid = free_map()
    grid[10:50, 10:50] = 100
    grid[15:45, 15:45] = 0  # 5-cell walls: outer and inner corners stay apart
    m = map_metrics(OccupancyMap(grid, 0.05))
    assert (m.n_c, m.n_e) == (8, 2)  # outer and hole border
    assert m.occupied_cells == 40 * 40 - 30 * 30


def test_empty_and_unknown_maps_look_perfect_to_the_proxies_but_not_to_coverage():
    unknown = np.full((50, 50), -1, dtype=np.int8)
    m = map_metrics(OccupancyMap(unknown, 0.05))
    assert (m.n_c, m.n_e, m.eta_canvas, m.coverage_m2) == (0, 0, 0.0, 0.0)
    assert m.eta_known == 0.0


def test_eta_known_divides_by_known_cells():
    grid = np.full((10, 10), -1, dtype=np.int8)
    grid[:5] = 0
    grid[0, :5] = 100
    m = map_metrics(OccupancyMap(grid, 0.1))
    assert m.eta_canvas == 0.05 and m.eta_known == pytest.approx(5 / 50)


def test_separate_blobs_count_separately():
    mask = np.zeros((32, 32), bool)
    mask[2:8, 2:8] = mask[12:18, 20:27] = mask[21:29, 5:10] = True
    assert contour_count(mask) == 3
    image = np.where(mask, 0, 254).astype(np.uint8)
    assert corner_count(image) == 12
    assert corner_count(np.full((20, 20), 254, np.uint8)) == 0


def test_pgm_round_trip_and_map_saver_values(tmp_path):
    grid = np.full((8, 12), -1, dtype=np.int8)
    grid[2:6, 2:10] = 0
    grid[2, 2:10] = 100
    occupancy = OccupancyMap(grid, 0.05, (-1.0, -2.0, 0.0))
    yaml_path = write_map(occupancy, tmp_path)
    image = decode_pgm((tmp_path / "map.pgm").read_bytes())
    assert set(np.unique(image)) == {0, 205, 254}
    assert image[-3, 2] == 0  # grid row 2 (low y) is image row 5 of 8: rows flip
    again = read_map(yaml_path)
    assert (again.grid == grid).all() and again.origin_m == (-1.0, -2.0, 0.0) and again.resolution_m == 0.05


def test_map_server_modes_and_negate():
    image = np.array([[0, 100, 205, 254, 255]], dtype=np.uint8)
    assert grid_from_image(image).tolist() == [[100, -1, -1, 0, 0]]
    assert grid_from_image(image, negate=True).tolist() == [[0, -1, 100, 100, 100]]
    scale = grid_from_image(image, mode="scale")[0]
    assert scale[0] == 100 and scale[3] == 0 and 1 <= scale[1] <= 99 and scale[1] > scale[2]
    assert grid_from_image(np.array([[0, 50, 100, 255]], np.uint8), mode="raw").tolist() == [[0, 50, 100, -1]]


def test_ascii_and_16_bit_pgms():
    assert decode_pgm(b"P2\n# c\n3 1\n255\n0 205 254\n").tolist() == [[0, 205, 254]]
    data = b"P5 2 1 65535\n" + np.array([0, 65535], ">u2").tobytes()
    assert decode_pgm(data).tolist() == [[0, 255]]
    assert encode_pgm(np.zeros((2, 2), np.uint8), 0.05).startswith(b"P5\n")


@pytest.mark.parametrize(
    ("content", "problem"),
    [
        (b"P5\n10 10\n255\n" + b"\x00" * 20, "truncated PGM: 20 of 100"),
        (b"P6\n1 1\n255\n\x00\x00\x00", "not a greyscale PGM"),
        (b"P5\n", "truncated PGM header"),
        (b"P5\nx y\n255\n", "non-numeric"),
    ],
)
def test_corrupt_pgms_name_the_file_and_problem(tmp_path, content, problem):
    path = tmp_path / "bad.pgm"
    path.write_bytes(content)
    with pytest.raises(MapFileError, match=problem) as info:
        read_map(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize(
    ("yaml_text", "problem"),
    [
        ("image: map.pgm\norigin: [0, 0, 0]\n", "missing required field 'resolution'"),
        ("image: map.pgm\nresolution: 0.05\norigin: [0, 0]\n", "origin"),
        ("image: nothere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", "not found"),
        ("- just\n- a list\n", "not a map_server YAML"),
        ("image: [unclosed\n", "not valid YAML"),
        ("image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nmode: fancy\n", "unknown map mode"),
    ],
)
def test_bad_yaml_is_a_clear_error(tmp_path, yaml_text, problem):
    write_map(OccupancyMap(free_map(5), 0.05), tmp_path)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml_text)
    with pytest.raises(ValueError, match=problem):
        read_map(path)


@needs_real_maps
def test_real_maps_load_with_their_foreign_image_paths(tmp_path):
    raw = read_map(REAL_MAPS / "tb3_office_raw.yaml")  # absolute image path from another machine
    assert raw.grid.shape == (384, 384) and raw.resolution_m == 0.05 and raw.origin_m[:2] == (-10.0, -10.0)
    edited = read_map(REAL_MAPS / "tb3_office_edited.yaml")
    assert edited.grid.shape == (1337, 1202)
    # an absolute path that does not exist falls back to the same name beside the YAML
    shutil.copy(REAL_MAPS / "tb3_world.pgm", tmp_path / "turtlebot3_world.pgm")
    (tmp_path / "w.yaml").write_text(
        (REAL_MAPS / "tb3_world.yaml")
        .read_text()
        .replace("image: turtlebot3_world.pgm", "image: /nowhere/turtlebot3_world.pgm")
    )
    assert read_map(tmp_path / "w.yaml").grid.shape == (384, 384)


def _harris_regions_on_whole_image(image: np.ndarray) -> int:
    """n_c as defined, on every pixel of the image (corner_count looks only near the known pixels)."""
    response = cv2.cornerHarris(image.astype(np.float32), 2, 3, 0.04)
    if response.max() <= 0:
        return 0
    return cv2.connectedComponents((response > 0.01 * response.max()).astype(np.uint8), connectivity=8)[0] - 1


def test_corners_counted_near_the_known_cells_are_those_of_the_whole_image():
    """Structure anywhere, also against the canvas's edges and corners, and maps of one value."""
    rng = np.random.default_rng(5)
    for trial in range(300):
        image = np.full((int(rng.integers(8, 90)), int(rng.integers(8, 90))), 205, np.uint8)
        for _ in range(int(rng.integers(0, 6))):
            r, c = rng.integers(0, image.shape[0]), rng.integers(0, image.shape[1])
            h, w = rng.integers(1, 30, 2)
            image[r : r + h, c : c + w] = rng.choice([0, 254, 100])
        if trial % 7 == 0:
            image[rng.random(image.shape) < 0.05] = 0  # speckle
        assert corner_count(image) == _harris_regions_on_whole_image(image), trial
    for value in (0, 205, 254):
        assert corner_count(np.full((30, 40), value, np.uint8)) == 0


@needs_real_maps
@pytest.mark.parametrize("name", ["tb3_office_raw", "tb3_office_edited", "tb3_world"])
def test_real_maps_corners_are_those_of_the_whole_image(name: str):
    image = read_map(REAL_MAPS / f"{name}.yaml").to_image()
    assert corner_count(image) == _harris_regions_on_whole_image(image) > 0


@needs_real_maps
def test_real_maps_metrics_are_sane_and_editing_improves_the_proxies():
    raw = map_metrics(read_map(REAL_MAPS / "tb3_office_raw.yaml"))
    edited = map_metrics(read_map(REAL_MAPS / "tb3_office_edited.yaml"))
    world = map_metrics(read_map(REAL_MAPS / "tb3_world.yaml"))
    assert raw.occupied_cells + raw.free_cells + raw.unknown_cells == 384 * 384
    assert 100 < raw.coverage_m2 < 200 and abs(edited.coverage_m2 - raw.coverage_m2) < 10  # the same office
    assert edited.n_c < raw.n_c and edited.n_e < raw.n_e and edited.eta_known < raw.eta_known
    assert 0 < world.eta_canvas < 0.05 and world.n_c > 0 and world.n_e > 0


@needs_real_maps
def test_metrics_command_prints_json():
    out = subprocess.run(
        [sys.executable, "-m", "mogaslam.cli", "metrics", str(REAL_MAPS / "tb3_office_raw.yaml"), "--json"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    metrics = json.loads(out)
    assert {"n_c", "n_e", "eta_canvas", "coverage_m2"} <= set(metrics)


def test_metrics_command_reports_bad_files_without_a_traceback(tmp_path):
    bad = tmp_path / "x.pgm"
    bad.write_bytes(b"nonsense")
    result = subprocess.run([sys.executable, "-m", "mogaslam.cli", "metrics", str(bad)], capture_output=True, text=True)
    assert result.returncode == 2 and "x.pgm" in result.stderr and "Traceback" not in result.stderr
