"""Reading RTAB-Map's output database (backends.rtabmap.database) without RTAB-Map: databases written here in
its layout (an `Admin` row with `compressData2` matrices, a `Node` table), and the ways one can be wrong."""

from __future__ import annotations

import sqlite3
import struct
import zlib

import numpy as np
import pytest

from slam_runner.backends.rtabmap.database import read_saved_graph
from slam_runner.process import RunFailed

CV_8SC1, CV_32SC1, CV_32FC1 = 1, 4, 5


def compressed(matrix: np.ndarray, cv_type: int) -> bytes:
    """RTAB-Map's compressData2: zlib of the values, then rows, cols and type as int32s."""
    rows, cols = matrix.shape
    return zlib.compress(matrix.tobytes()) + struct.pack("<3i", rows, cols, cv_type)


def transform(x: float, y: float, yaw: float) -> list[float]:
    c, s = np.cos(yaw), np.sin(yaw)
    return [c, -s, 0, x, s, c, 0, y, 0, 0, 1, 0]


def write_database(path, *, grid=None, poses=None, map_blob=None, resolution=0.05):
    grid = np.array([[-1, 0, 100], [0, 0, -1]], np.int8) if grid is None else grid
    poses = {1: (0.0, 0.0, 0.0), 2: (1.0, 0.5, np.pi / 2)} if poses is None else poses
    ids = np.array([list(poses)], np.int32)
    flat = np.array([[v for p in poses.values() for v in transform(*p)]], np.float32)
    with sqlite3.connect(path) as db:
        db.execute(
            "CREATE TABLE Admin (version TEXT, opt_ids BLOB, opt_poses BLOB, opt_map BLOB, "
            "opt_map_x_min FLOAT, opt_map_y_min FLOAT, opt_map_resolution FLOAT)"
        )
        db.execute("CREATE TABLE Node (id INTEGER, stamp FLOAT)")
        blob = compressed(grid, CV_8SC1) if map_blob is None else map_blob
        db.execute(
            "INSERT INTO Admin VALUES ('0.23.8', ?, ?, ?, -2.5, -1.0, ?)",
            (compressed(ids, CV_32SC1), compressed(flat, CV_32FC1), blob, resolution),
        )
        db.executemany("INSERT INTO Node VALUES (?, ?)", [(i, 1e6 + i) for i in poses])


def test_the_map_poses_and_stamps_come_back_as_saved(tmp_path):
    path = tmp_path / "output.db"
    write_database(path)
    saved = read_saved_graph(path)
    assert saved.occupancy.grid.tolist() == [[-1, 0, 100], [0, 0, -1]]  # row 0 the lowest y, as RTAB-Map's
    assert saved.occupancy.origin_m == (-2.5, -1.0, 0.0) and saved.occupancy.resolution_m == pytest.approx(0.05)
    assert np.allclose(saved.poses[2], [1.0, 0.5, np.pi / 2], atol=1e-6) and np.allclose(saved.poses[1], 0)
    assert saved.stamps == {1: 1e6 + 1, 2: 1e6 + 2}


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        ({"map_blob": b""}, "saved no 2D map"),
        ({"map_blob": b"\x00" * 20}, "does not decompress"),
        ({"map_blob": zlib.compress(b"\x00" * 5) + struct.pack("<3i", 2, 3, CV_8SC1)}, "holds 5 values"),
        ({"map_blob": zlib.compress(b"\x00" * 6) + struct.pack("<3i", 2, 3, 6)}, "OpenCV type 6"),
        ({"poses": {}}, "no optimised poses"),
    ],
)
def test_a_damaged_database_is_a_failed_run_saying_what_is_wrong(tmp_path, damage, message):
    path = tmp_path / "output.db"
    if damage.get("poses") == {}:
        write_database(path, poses={1: (0, 0, 0)})
        with sqlite3.connect(path) as db:
            db.execute("UPDATE Admin SET opt_ids = NULL, opt_poses = NULL")
    else:
        write_database(path, **damage)
    with pytest.raises(RunFailed, match=message):
        read_saved_graph(path)


def test_a_missing_or_foreign_file_is_a_failed_run(tmp_path):
    with pytest.raises(RunFailed, match=r"wrote no output\.db"):
        read_saved_graph(tmp_path / "output.db")
    (tmp_path / "output.db").write_text("not a database")
    with pytest.raises(RunFailed, match="not a readable RTAB-Map database"):
        read_saved_graph(tmp_path / "output.db")
