"""numba kernels for the hot loops: casting scan beams, testing sight lines, a camera's view of the features.

Segments are rows (x0, y0, x1, y1[, z_min, z_max]) in world metres. Compiled once and cached on disk.
"""

from __future__ import annotations

import numba
import numpy as np


def segments_meeting_box(segments: np.ndarray, x_min: float, y_min: float, x_max: float, y_max: float) -> np.ndarray:
    """The rows of `segments` whose bounding box meets the box, in their order: an exact pre-filter for the
    kernels below (a crossing within reach lies in the box), which makes a building cost what its nearby
    walls cost, not all of them."""
    xs, ys = segments[:, [0, 2]], segments[:, [1, 3]]
    keep = (xs.max(axis=1) >= x_min) & (xs.min(axis=1) <= x_max) & (ys.max(axis=1) >= y_min) & (ys.min(axis=1) <= y_max)
    return np.ascontiguousarray(segments[keep])


@numba.njit(cache=True, inline="always")
def _crossing(ox: float, oy: float, dx: float, dy: float, segment: np.ndarray) -> tuple[float, float]:
    """Where the line (ox, oy) + t·(dx, dy) meets the segment: (t along the line, u along the segment in [0, 1]);
    t = −1 for parallel lines."""
    x0, y0 = segment[0], segment[1]
    ex, ey = segment[2] - x0, segment[3] - y0
    denom = dx * ey - dy * ex
    if abs(denom) < 1e-12:
        return -1.0, -1.0
    wx, wy = x0 - ox, y0 - oy
    return (wx * ey - wy * ex) / denom, (wx * dy - wy * dx) / denom


@numba.njit(cache=True, fastmath=False)
def cast_rays(ox: float, oy: float, angles: np.ndarray, segments: np.ndarray, max_range: float) -> np.ndarray:
    """Distance from (ox, oy) along each world-frame bearing to the nearest segment, inf if none within reach."""
    ranges = np.full(angles.shape[0], np.inf)
    for i in range(angles.shape[0]):
        dx, dy = np.cos(angles[i]), np.sin(angles[i])
        best = max_range
        for k in range(segments.shape[0]):
            t, u = _crossing(ox, oy, dx, dy, segments[k])
            if 0.0 < t < best and 0.0 <= u <= 1.0:
                best = t
        if best < max_range:
            ranges[i] = best
    return ranges


@numba.njit(cache=True)
def occluded(cx: float, cy: float, cz: float, points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """For each 3D point, whether a part blocks the sight line from the camera (cx, cy, cz).

    2.5D test: a segment blocks when the sight line crosses it in the plane at a height within its
    [z_min, z_max]. Crossings within the last 1 % of the line (the point's own face) do not count.
    """
    blocked = np.zeros(points.shape[0], dtype=np.bool_)
    for i in range(points.shape[0]):
        dx, dy, dz = points[i, 0] - cx, points[i, 1] - cy, points[i, 2] - cz
        for k in range(segments.shape[0]):
            t, u = _crossing(cx, cy, dx, dy, segments[k])
            if 0.0 < t < 0.99 and 0.0 <= u <= 1.0:
                z = cz + dz * t
                if segments[k, 4] <= z <= segments[k, 5]:
                    blocked[i] = True
                    break
    return blocked


@numba.njit(cache=True)
def in_view(
    points: np.ndarray, normals: np.ndarray, x: float, y: float, yaw: float, height: float,
    depth_min: float, depth_max: float, tan_h: float, tan_v: float, min_facing: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The points (N, 3) a camera at (x, y, height) looking along `yaw` has in its frustum and facing it:
    (indices, forward m, left m, cos of the incidence angle), each (K,). A normal (N, 2) of (0, 0) is a floor
    point, seen at any angle."""
    c, s = np.cos(yaw), np.sin(yaw)
    index = np.empty(points.shape[0], dtype=np.int64)
    forward = np.empty(points.shape[0])
    left = np.empty(points.shape[0])
    facing = np.empty(points.shape[0])
    k = 0
    for i in range(points.shape[0]):
        dx, dy = points[i, 0] - x, points[i, 1] - y
        f = dx * c + dy * s
        if not (depth_min < f < depth_max):
            continue
        lft = -dx * s + dy * c
        if abs(lft) > f * tan_h or abs(points[i, 2] - height) > f * tan_v:
            continue
        nx, ny = normals[i, 0], normals[i, 1]
        cosine = 1.0
        if nx != 0.0 or ny != 0.0:
            cosine = -(nx * dx + ny * dy) / max(np.sqrt(dx * dx + dy * dy), 1e-9)
            if cosine <= min_facing:
                continue
        index[k], forward[k], left[k], facing[k] = i, f, lft, cosine
        k += 1
    return index[:k], forward[:k], left[:k], facing[:k]


def warm_up() -> None:
    """Compile (or load from cache) every kernel, so the first run pays no compile time."""
    seg = np.array([[1.0, -1.0, 1.0, 1.0, 0.0, 1.0]])
    cast_rays(0.0, 0.0, np.zeros(1), np.ascontiguousarray(seg[:, :4]), 5.0)
    occluded(0.0, 0.0, 0.3, np.array([[2.0, 0.0, 0.3]]), seg)
    in_view(np.array([[2.0, 0.0, 0.3]]), np.array([[-1.0, 0.0]]), 0.0, 0.0, 0.0, 0.3, 0.4, 5.0, 0.6, 0.4, 0.2)
