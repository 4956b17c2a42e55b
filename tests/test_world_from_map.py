"""Worlds from real occupancy maps: free-form walls, `mogaslam world from-map`, runs that rebuild the map."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import REAL_MAPS, needs_real_maps

from slam_runner import simulate
from slam_runner.maps.files import MapFileError, encode_pgm, read_map_yaml
from slam_runner.maps.occupancy import OCCUPIED, UNKNOWN, OccupancyMap
from slam_runner.truth.groundtruth import agreement, path_alignment
from slam_runner.world.from_map import FromMapOptions, derive_world_file, world_from_map
from slam_runner.world.model import BUILTIN_WORLDS, WorldError, load_world

RESOLUTION_M = 0.05
ORIGIN = (-3.0, -2.0, 0.0)


def _write_map(folder: Path, grid: np.ndarray, name: str = "hand") -> Path:
    """A map_server pair (PGM + YAML) of a grid in ROS order (row 0 = lowest y)."""
    (folder / f"{name}.pgm").write_bytes(encode_pgm(OccupancyMap(grid, RESOLUTION_M, ORIGIN).to_image(), RESOLUTION_M))
    meta = {"image": f"{name}.pgm", "resolution": RESOLUTION_M, "origin": list(ORIGIN), "negate": 0}
    meta |= {"occupied_thresh": 0.65, "free_thresh": 0.196}
    (folder / f"{name}.yaml").write_text(yaml.safe_dump(meta))
    return folder / f"{name}.yaml"


def _cell(x_m: float, y_m: float) -> tuple[int, int]:
    return round((y_m - ORIGIN[1]) / RESOLUTION_M - 0.5), round((x_m - ORIGIN[0]) / RESOLUTION_M - 0.5)


def _hand_made() -> np.ndarray:
    """A 5 m x 4 m room (walls two cells thick) with an interior wall from (1, 0) to (1, 2.5), a 30 cm box,
    a one-cell speck and free floor inside; unknown outside. Room corners (-2, -1) and (3, 3)."""
    grid = np.full((120, 140), UNKNOWN, dtype=np.int8)  # axes: (row = y, col = x)
    (r0, c0), (r1, c1) = _cell(-2.0, -1.0), _cell(3.0, 3.0)
    grid[r0 : r1 + 1, c0 : c1 + 1] = OCCUPIED
    grid[r0 + 2 : r1 - 1, c0 + 2 : c1 - 1] = 0
    (wr0, wc), (wr1, _) = _cell(1.0, -1.0), _cell(1.0, 1.5)
    grid[wr0 : wr1 + 1, wc : wc + 2] = OCCUPIED
    (br, bc) = _cell(-1.0, 2.0)
    grid[br : br + 6, bc : bc + 6] = OCCUPIED
    sr, sc = _cell(2.0, 0.5)
    grid[sr, sc] = OCCUPIED
    return grid


def _distance_to_segments(points: np.ndarray, segments: list[tuple[tuple[float, float], tuple[float, float]]]):
    """Each point's distance (m) to the nearest of the segments."""
    best = np.full(len(points), np.inf)
    for (x0, y0), (x1, y1) in segments:
        a, d = np.array([x0, y0]), np.array([x1 - x0, y1 - y0])
        t = np.clip(((points - a) @ d) / max(d @ d, 1e-12), 0, 1)
        best = np.minimum(best, np.hypot(*(points - (a + t[:, None] * d)).T))
    return best


def test_a_hand_made_map_round_trips_to_its_walls(tmp_path):
    out = tmp_path / "room.yaml"
    summary = derive_world_file(_write_map(tmp_path, _hand_made()), out)
    world = load_world(out)
    assert summary["speckle_dropped"] == 1 and summary["furniture"] == 1
    (box,) = world.spec.objects
    assert box.at == pytest.approx((-0.875, 2.125), abs=0.03) and max(box.size_m) == pytest.approx(0.3, abs=0.05)
    derived = [segment for line in world.spec.wall_lines for segment in line.segments()]
    # every derived wall lies on a real wall (within the stated tolerance and half a cell: boundary cell centres)
    ends = np.array([p for segment in derived for p in segment])
    truth = [((-2, -1), (3, -1)), ((3, -1), (3, 3)), ((3, 3), (-2, 3)), ((-2, 3), (-2, -1)), ((1, -1), (1, 1.5))]
    thickness = 2 * RESOLUTION_M + 0.01  # the walls are two cells thick: their cells lie within that of the line
    assert _distance_to_segments(ends, truth).max() <= thickness + FromMapOptions().tolerance_m
    # and every real wall is covered by derived walls
    along = np.array([np.array(a) + f * (np.array(b) - a) for a, b in truth for f in np.linspace(0, 1, 40)])
    assert _distance_to_segments(along, derived).max() <= thickness
    x, y, _ = world.spec.start
    assert -1.9 < x < 2.9 and -0.9 < y < 2.9  # inside the room
    assert out.read_text().startswith("# A world derived from an occupancy map")
    assert yaml.safe_load(out.read_text())["source_map"] == "hand.yaml"


def test_a_derived_run_rebuilds_its_source_map(tmp_path):
    out = tmp_path / "room.yaml"
    derive_world_file(_write_map(tmp_path, _hand_made()), out)
    result = simulate({}, world=str(out), mode="noisy", odometry="kobuki", seed=1)
    source = result.ground_truth.source_map
    assert source is not None and source.tolerance_m == 0.10
    assert source.occupied_precision > 0.8 and source.occupied_recall > 0.8 and source.free_iou > 0.7
    assert result.stats["stop_reason"] == "no frontier left"


def test_agreement_of_a_map_with_itself_is_perfect_and_shifted_is_not():
    source = OccupancyMap(_hand_made(), RESOLUTION_M, ORIGIN)
    start = np.array([0.0, 0.0, 0.0])
    as_run = OccupancyMap(source.grid, RESOLUTION_M, (ORIGIN[0] - start[0], ORIGIN[1] - start[1], 0.0))
    same = agreement(as_run, source, start)
    assert (same.occupied_precision, same.occupied_recall, same.free_iou) == (1.0, 1.0, 1.0)
    moved = agreement(as_run, source, np.array([0.3, 0.0, 0.0]))  # the run's map 30 cm off: beyond tolerance
    assert moved.occupied_precision < 0.6 and moved.occupied_recall < 0.6


def test_a_map_turned_about_its_start_agrees_once_aligned_on_its_path():
    """The run's map frame is its first node: a first-node yaw error turns the whole map about the start. The
    aligned figures undo exactly the turn that fits the run's path onto the true path, so a map that is right
    but turned a quarter about the start (np.rot90: exact on cells) agrees perfectly once aligned, not as saved."""
    source = OccupancyMap(_hand_made(), RESOLUTION_M, ORIGIN)
    cols = source.grid.shape[1]
    # the estimate frame is the truth frame turned by +90°: a true point (x, y) reads (y, -x) in it
    turned = OccupancyMap(np.rot90(source.grid), RESOLUTION_M, (ORIGIN[1], -(ORIGIN[0] + cols * RESOLUTION_M), 0.0))
    true_path = np.array([[0.0, 0.0, 0.0], [1.0, 0.5, 0.3], [2.0, -0.5, 1.0], [-1.0, 2.0, 2.0]])
    estimated_path = np.column_stack([true_path[:, 1], -true_path[:, 0], true_path[:, 2] - np.pi / 2])
    alignment = path_alignment(estimated_path, true_path)
    assert np.allclose(alignment, [0.0, 0.0, np.pi / 2])
    result = agreement(turned, source, np.zeros(3), alignment)
    assert result.occupied_precision < 0.5 and result.occupied_recall < 0.5  # as saved: a quarter turn off
    aligned = result.aligned
    assert aligned is not None and (aligned.occupied_precision, aligned.occupied_recall) == (1.0, 1.0)
    assert aligned.free_iou == 1.0


@needs_real_maps
@pytest.mark.parametrize("name", ["tb3_office_raw", "tb3_office_edited", "tb3_world"])
def test_every_real_map_derives_a_world_that_loads_and_explores(tmp_path, name):
    """40 simulated seconds each. The GIMP-edited office draws its furniture and walls mid-grey, which
    map_server reads as unknown: they become walls (unknown next to free is closed), but the source has almost
    no occupied cells to agree with, so only the two raw maps are held to a precision."""
    out = tmp_path / f"{name}.yaml"
    summary = derive_world_file(REAL_MAPS / f"{name}.yaml", out)
    world = load_world(out)
    assert summary["wall_lines"] > 0 and len(world.parts) > 4
    assert (
        world.source_map_path is not None and world.source_map_path.resolve() == (REAL_MAPS / f"{name}.yaml").resolve()
    )
    result = simulate({}, world=str(out), mode="noisy", odometry="kobuki", seed=0, time_cap_s=40)
    assert result.stats["nodes"] > 10 and result.ground_truth.coverage > 0.05
    source = result.ground_truth.source_map
    assert source is not None and source.occupied_recall > 0.1  # 40 s explore part of a building
    if name != "tb3_office_edited":
        assert source.occupied_precision > 0.5


@needs_real_maps
def test_tb3_world_is_rebuilt_to_target_and_the_office_is_a_built_in_world(tmp_path):
    """The issue's target, on one seed (the README has eight: 7 of 8 reach it aligned; seed 0 closes on an
    identical pillar): precision and recall >= 0.8 with the defaults and Kobuki odometry."""
    derived = REAL_MAPS / "tb3_world.yaml"
    world, _ = world_from_map(read_map_yaml(derived), "tb3_world")
    assert world["time_cap_s"] == 300.0
    out = tmp_path / "tb3_world.yaml"
    derive_world_file(derived, out)
    result = simulate({}, world=str(out), mode="noisy", odometry="kobuki", seed=1)
    aligned = result.ground_truth.source_map.aligned
    assert aligned.occupied_precision >= 0.8 and aligned.occupied_recall >= 0.8
    office = load_world("tb3_office")
    assert office.source_map_path is not None and office.source_map_path.is_file()
    assert office.spec.time_cap_s is not None and office.spec.time_cap_s > 600  # a building takes longer


def test_corrupt_empty_and_unwallable_maps_are_clear_errors(tmp_path):
    garbage = tmp_path / "garbage.yaml"
    (tmp_path / "garbage.pgm").write_bytes(b"P5\n12 not-a-number\n255\n")
    garbage.write_text("image: garbage.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    with pytest.raises(MapFileError, match=r"garbage\.(yaml|pgm)"):
        derive_world_file(garbage, tmp_path / "out.yaml")
    empty = _write_map(tmp_path, np.full((40, 40), UNKNOWN, dtype=np.int8), "empty")
    with pytest.raises(MapFileError, match="no free cells"):
        derive_world_file(empty, tmp_path / "out.yaml")
    open_floor = _write_map(tmp_path, np.zeros((40, 40), dtype=np.int8), "open")
    with pytest.raises(MapFileError, match="no occupied cells"):
        derive_world_file(open_floor, tmp_path / "out.yaml", FromMapOptions(close_unknown=False))
    assert not (tmp_path / "out.yaml").exists()  # nothing half-written


@needs_real_maps
def test_the_cli_derives_runs_and_fails_in_one_line(tmp_path):
    cli = [sys.executable, "-m", "mogaslam.cli"]
    world = tmp_path / "tb3.yaml"
    made = subprocess.run(
        [*cli, "world", "from-map", str(REAL_MAPS / "tb3_world.yaml"), "--out", str(world)],
        capture_output=True,
        text=True,
    )
    assert made.returncode == 0, made.stderr
    assert "wall lines" in made.stdout and "start (" in made.stdout
    flags = ["--world", str(world), "--mode", "noisy", "--odometry", "kobuki", "--seed", "1"]
    run = subprocess.run(
        [*cli, "run", *flags, "--out", str(tmp_path / "run")],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stderr
    assert "as saved  occupied precision" in run.stdout and "aligned   occupied precision" in run.stdout
    assert "nodes" in run.stdout
    assert (tmp_path / "run" / "source_vs_run.png").read_bytes()[:4] == b"\x89PNG"
    for bad, message in [
        ([str(tmp_path / "missing.yaml"), "--out", str(world)], "cannot read"),
        ([str(REAL_MAPS / "tb3_world.yaml"), "--out", str(tmp_path / "no" / "dir.yaml")], "no directory"),
        ([str(REAL_MAPS / "tb3_world.yaml"), "--out", str(world), "--tolerance", "0"], "tolerance_m must be positive"),
        ([str(REAL_MAPS / "tb3_world.yaml"), "--out", str(world), "--wall-features", "5000"], "within 0–2000"),
    ]:
        failed = subprocess.run([*cli, "world", "from-map", *bad], capture_output=True, text=True)
        assert failed.returncode == 2 and message in failed.stderr, failed.stderr
        assert "Traceback" not in failed.stderr and len(failed.stderr.strip().splitlines()) == 1


def _free_form(**changes) -> dict:
    world = {
        "name": "corridor",
        "start": [1.0, 0.6, 0.0],
        "textures": {"paint": {"features_per_m2": 20}},
        "wall_lines": [
            {"points": [[0, 0], [6, 0], [6, 4], [4.8, 4], [4.8, 1.2], [0, 1.2]], "closed": True, "texture": "paint"}
        ],
    }
    return world | changes


def test_a_free_form_world_is_seen_like_any_other(tmp_path):
    path = tmp_path / "corridor.yaml"
    path.write_text(yaml.safe_dump(_free_form()))
    result = simulate({}, world=str(path), mode="noisy", odometry="gazebo", seed=0)
    assert result.ground_truth.coverage > 0.6 and result.ground_truth.occupied_recall > 0.8
    assert result.ground_truth.source_map is None  # hand-written: no source map to agree with
    assert result.stats["words_per_frame"] > 20  # the walls carry visual words


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"wall_lines": []}, "a world needs walls"),
        ({"wall_lines": [{"points": [[1, 1]]}]}, "wall_lines.0.points"),
        ({"wall_lines": [{"points": [[1, 1], [1, 1]]}]}, "at least two distinct points"),
        ({"wall_lines": [{"points": [[0, 0], [1e6, 0]], "texture": "paint"}]}, "beyond"),
        ({"wall_lines": [{"points": [[0, 0], [4, 0]], "thickness_m": -1}]}, "wall_lines.0.thickness_m"),
        ({"wall_lines": [{"points": [[0, 0], [4, 2]], "texture": "marble"}]}, "marble"),
        ({"start": [50.0, 50.0, 0.0]}, "outside the wall lines"),
        ({"wall_lines": [{"points": [[0, 0], [150, 0], [150, 4]], "texture": "paint"}]}, "at most 100 m per side"),
    ],
)
def test_bad_free_form_worlds_name_the_field(tmp_path, changes, message):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(_free_form(**changes)))
    with pytest.raises(WorldError, match=message):
        load_world(path)


def test_every_example_study_is_a_valid_spec():
    from api.schemas import StudyCreate

    examples = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.yaml"))
    assert any(p.name == "office_dc.yaml" for p in examples)
    derived = {"my_building.yaml": "my_building"}  # a world its comment has the user derive from their map first
    for path in examples:
        spec = StudyCreate.model_validate(yaml.safe_load(path.read_text()))
        world = spec.runner.simulator.world
        assert world in BUILTIN_WORLDS or derived.get(path.name) == world
        assert path.name not in derived or "mogaslam world from-map" in path.read_text()


def test_the_kinect_renderer_and_the_visual_words_see_free_form_walls(tmp_path):
    from slam_runner.sensors.features import build_feature_bank, observe
    from slam_runner.sensors.kinect import render_rgbd
    from slam_runner.sensors.platform import platform

    path = tmp_path / "corridor.yaml"
    path.write_text(yaml.safe_dump(_free_form()))
    world = load_world(path)
    camera = platform("gazebo").camera
    # from (1, 0.6) looking +x along the 1.2 m corridor, the far wall's inner face is at x = 6 − 0.075
    frame = render_rgbd(world, camera, np.array([1.0, 0.6, 0.0]), np.random.default_rng(0))
    centre_mm = int(frame.depth_mm[frame.depth_mm.shape[0] // 2, frame.depth_mm.shape[1] // 2])
    assert centre_mm == pytest.approx((6.0 - 0.075 - 1.0) * 1000, abs=15)
    assert frame.bgr.std() > 5  # textured, not a blank wall
    seen = observe(build_feature_bank(world), camera, (1.0, 0.6, 0.0), world.segments, np.random.default_rng(0))
    assert seen.word.size > 20 and float(np.median(seen.depth)) < 5.0


@pytest.mark.parametrize("mode", ["trinary", "scale", "raw", "negate"])
def test_every_map_server_mode_is_read_as_map_server_reads_it(tmp_path, mode):
    """The hand-made room written the way each mode reads it (raw: grid values as grey; negate: inverted).
    Scale mode reads unknown grey as nearly free (cost 1), so nothing outside is walled off, but the room's
    walls, its box and its speck are the same and the start stays indoors."""
    grid = _hand_made()
    reference = derive_world_file(_write_map(tmp_path, grid, "reference"), tmp_path / "reference.yaml")
    path = _write_map(tmp_path, grid)
    meta = yaml.safe_load(path.read_text())
    if mode == "raw":
        image = np.flipud(np.where(grid == UNKNOWN, 255, grid)).astype(np.uint8)  # -1 is 255 as a uint8 grey
        (tmp_path / "hand.pgm").write_bytes(encode_pgm(image, RESOLUTION_M))
        meta["mode"] = "raw"
    elif mode == "negate":
        image = 255 - OccupancyMap(grid, RESOLUTION_M, ORIGIN).to_image()
        (tmp_path / "hand.pgm").write_bytes(encode_pgm(image, RESOLUTION_M))
        meta["negate"] = 1
    else:
        meta["mode"] = mode
    path.write_text(yaml.safe_dump(meta))
    summary = derive_world_file(path, tmp_path / "hand-world.yaml")
    derived, expected = load_world(tmp_path / "hand-world.yaml"), load_world(tmp_path / "reference.yaml")
    if mode != "scale":
        assert summary == reference and derived.spec.wall_lines == expected.spec.wall_lines
    assert (summary["furniture"], summary["speckle_dropped"]) == (1, 1)
    assert derived.spec.start == expected.spec.start
