"""The client side of mogaslam-rtabmap-bridge (cpp/main.cpp): backends.bridge_process frames the messages, keeps the
deadlines and kills a bridge that fails; here RTAB-Map's requests and replies. With `sessions=True` the bridge
serves one run after another (a fresh Rtabmap at each INIT) and backends.bridge_pool keeps it between runs."""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from slam_runner.backends.bridge_process import DEFAULT_REPLY_TIMEOUT_S, BridgeProcess
from slam_runner.backends.rtabmap.locate import BRIDGE, RtabmapInstall
from slam_runner.process import RunFailed
from slam_runner.sensors.frame import RgbdFrame
from slam_runner.stopwatch import Stopwatch

INIT, FRAME, FINISH, MAP = 1, 2, 3, 4
FRAME_HEAD = struct.Struct("<i4d d4d3d3i3df")
POSE = np.dtype([("id", "<i4"), ("x", "<f8"), ("y", "<f8"), ("yaw", "<f8")])
LINK = np.dtype([("from", "<i4"), ("to", "<i4"), ("type", "<i4"), ("x", "<f8"), ("y", "<f8"), ("yaw", "<f8")])


class BridgeFailed(RunFailed):
    """The bridge crashed, hung, or refused a request; the message says which and why."""


@dataclass(frozen=True)
class GridMap:
    """RTAB-Map's global occupancy grid: int8 -1/0/100, row 0 at the lowest y (ROS order)."""

    cells: np.ndarray
    x_min_m: float
    y_min_m: float
    cell_m: float


@dataclass(frozen=True)
class FrameReply:
    added: bool
    last_id: int
    local_grid: tuple[int, int, int] | None
    """(obstacle, empty, ground) cells of the node this frame created, or None if it created none."""
    poses: dict[int, np.ndarray]
    grid: GridMap | None
    stats: dict[str, float]


@dataclass(frozen=True)
class LoopLink:
    source: int
    target: int
    kind: int
    """RTAB-Map's Link::Type: 1 global closure, 2 proximity by space, 3 proximity by time, ..."""
    transform: np.ndarray
    """(x, y, yaw) of `target` in `source`'s frame."""


@dataclass(frozen=True)
class FinishReply:
    poses: dict[int, np.ndarray]
    links: list[LoopLink]
    """Every link that is not a neighbour (odometry) link."""


@dataclass(frozen=True)
class SensorFrame:
    stamp_s: float
    odom: np.ndarray  # (3,) x, y, yaw
    odom_variance: float
    fx: float
    fy: float
    cx: float
    cy: float
    camera_xyz: tuple[float, float, float]  # base_link → camera, metres
    laser_xyz: tuple[float, float, float]  # base_link → the scan's frame
    scan_range_max_m: float
    scan_xy: np.ndarray  # (N, 2) float32 points in the scan's frame
    rgbd: RgbdFrame | None
    """The camera's images; None for a LiDAR's frame (the scan alone, no camera: RTAB-Map's LiDAR-only mode)."""


class Bridge(BridgeProcess):
    """mogaslam-rtabmap-bridge: RTAB-Map's INIT, FRAME and FINISH."""

    NAME = "RTAB-Map bridge"
    failure = BridgeFailed

    def __init__(
        self, install: RtabmapInstall, timeout_s: float = DEFAULT_REPLY_TIMEOUT_S, *, sessions: bool = False
    ) -> None:
        super().__init__(install.binary(BRIDGE), install.env(), timeout_s, ("--sessions",) if sessions else ())
        self.sessions = sessions
        self.finished = False
        self.watch = Stopwatch()
        """encode, exchange (the pipe both ways and the bridge's work), decode: summed over the session."""

    # --- requests ----------------------------------------------------------------------------------------

    def init(self, parameters: dict[str, str], database: Path | None = None) -> str:
        """Start RTAB-Map with `parameters`; answers its version. A name or value holding a tab or a line break is
        refused: it could smuggle another line (another parameter, or the bridge's own options) into INIT."""
        for name, value in parameters.items():
            if any(c in f"{name}{value}" for c in "\t\r\n") or name.startswith("bridge/"):
                raise ValueError(f"parameter {name!r}: names and values must be plain, one-line text")
        lines = [f"{name}\t{value}" for name, value in parameters.items()]
        lines.append(f"bridge/database\t{database or ''}")
        self.watch = Stopwatch()
        return self._request(INIT, "\n".join(lines).encode()).decode()

    def frame(self, f: SensorFrame, want_map: bool = False) -> FrameReply:
        """One keyframe through Rtabmap::process; the global grid with the reply only if `want_map` (else
        `global_grid` when the explorer needs it)."""
        with self.watch.timing("encode"):
            payload = _frame_payload(f, want_map)
        with self.watch.timing("exchange"):
            reply = self._request(FRAME, payload)
        with self.watch.timing("decode"):
            return _parse_frame_reply(reply)

    def global_grid(self) -> GridMap:
        """RTAB-Map's global occupancy grid as the last frame left it."""
        with self.watch.timing("exchange"):
            reply = self._request(MAP, b"")
        with self.watch.timing("decode"):
            return _parse_grid(memoryview(reply), 0)[0]

    def finish(self, truth: dict[int, np.ndarray], out_dir: Path) -> FinishReply:
        rows = np.array([(i, *map(float, p)) for i, p in truth.items()], dtype=POSE)
        payload = struct.pack("<i", len(rows)) + rows.tobytes() + str(out_dir).encode()
        body = memoryview(self._request(FINISH, payload))
        poses, offset = _parse_poses(body, 0)
        (count,) = struct.unpack_from("<i", body, offset)
        links = np.frombuffer(body, dtype=LINK, count=count, offset=offset + 4)
        if not self.sessions:
            self.wait_exit()
        self.finished = True
        return FinishReply(
            poses=poses,
            links=[_link(row) for row in links],
        )


def _frame_payload(f: SensorFrame, want_map: bool) -> bytes:
    height, width = f.rgbd.depth_mm.shape if f.rgbd is not None else (0, 0)
    head = FRAME_HEAD.pack(
        int(want_map), f.stamp_s, *map(float, f.odom), f.odom_variance, f.fx, f.fy, f.cx, f.cy,
        *f.camera_xyz, width, height, len(f.scan_xy), *f.laser_xyz, f.scan_range_max_m,
    )  # fmt: skip
    parts = [head, np.ascontiguousarray(f.scan_xy, dtype="<f4").tobytes()]
    if f.rgbd is not None:
        parts.append(np.ascontiguousarray(f.rgbd.bgr, dtype=np.uint8).tobytes())
        parts.append(np.ascontiguousarray(f.rgbd.depth_mm, dtype="<u2").tobytes())
    return b"".join(parts)


def _link(row: np.void) -> LoopLink:
    return LoopLink(int(row["from"]), int(row["to"]), int(row["type"]), np.array([row["x"], row["y"], row["yaw"]]))


def _parse_poses(body: memoryview, offset: int) -> tuple[dict[int, np.ndarray], int]:
    (count,) = struct.unpack_from("<i", body, offset)
    rows = np.frombuffer(body, dtype=POSE, count=count, offset=offset + 4)
    poses = {int(r["id"]): np.array([r["x"], r["y"], r["yaw"]]) for r in rows}
    return poses, offset + 4 + count * POSE.itemsize


def _parse_grid(body: memoryview, offset: int) -> tuple[GridMap, int]:
    rows, cols, x_min, y_min, cell = struct.unpack_from("<2i3f", body, offset)
    offset += 20
    cells = np.frombuffer(body, dtype=np.int8, count=rows * cols, offset=offset).reshape(rows, cols).copy()
    grid = GridMap(cells=cells, x_min_m=float(x_min), y_min_m=float(y_min), cell_m=float(cell))
    return grid, offset + rows * cols


def _parse_frame_reply(data: bytes) -> FrameReply:
    body = memoryview(data)
    added, last_id, obstacles, empty, ground = struct.unpack_from("<5i", body, 0)
    poses, offset = _parse_poses(body, 20)
    (has_map,) = struct.unpack_from("<i", body, offset)
    offset += 4
    grid = None
    if has_map:
        grid, offset = _parse_grid(body, offset)
    (length,) = struct.unpack_from("<Q", body, offset)
    text = bytes(body[offset + 8 : offset + 8 + length]).decode(errors="replace")
    stats = {}
    for line in text.splitlines():
        name, _, value = line.partition("\t")
        try:
            stats[name] = float(value)
        except ValueError:
            continue
    local = (obstacles, empty, ground) if obstacles >= 0 else None
    return FrameReply(added=bool(added), last_id=last_id, local_grid=local, poses=poses, grid=grid, stats=stats)
