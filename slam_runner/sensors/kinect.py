"""The Kinect's RGB and depth images of a world, rendered so that real RTAB-Map can run on them.

The world is vertical prisms (slam_runner.world.model); the camera is a pinhole at the scan height looking along the
robot's heading, exactly the camera model the rest of the simulator uses (`platform.CameraModel`: 640×480,
fx from the field of view, principal point at the centre). Every image column is one 2D ray through the world;
a prism the ray crosses is seen, row by row, on its side (the ray's height at entry lies in [z_min, z_max]),
on its top (the ray descends onto it) or on its underside (a table top seen from below); else the floor or the
ceiling.

Textures are procedural and deterministic: a surface is a lattice of cells (side 1/√features_per_m2, from the
world's texture table) each holding one rectangle of its own grey level and tint on a background, so the
texture's feature density sets how many corners a detector finds there. A part's texture is seeded by its
layout key, so identical objects (the three tables, the two bookshelves) look identical, and a tiled texture
(brick) repeats most cells every `tile_m`: perceptual aliasing is in the pixels, as in the thesis's Gazebo world.

Depth is the distance along the optical axis (what a Kinect reports), zero outside the camera's valid range
(Gazebo: 0.4–5 m), with the platform's noise σ_z = k·z² where k > 0 (a real Kinect, whose colour has pixel noise
too; Gazebo's has none). Columns render in parallel (numba prange); each pixel is computed as it would be alone.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np

from slam_runner.sensors.frame import RgbdFrame
from slam_runner.sensors.platform import CAMERA_HEIGHT_M, CameraModel
from slam_runner.world.model import World

FLOOR_CELL_M = 0.6  # large low-contrast floor tiles: a few corners, as Gazebo's plain ground
LIGHT = np.array([0.36, 0.6, 0.71])  # a fixed light direction: faces of different orientation differ in shade
RGB_NOISE_GREY_LEVELS = 1.5  # a real camera's pixel noise (σ, 8-bit levels); Gazebo renders none
SIDE, TOP, BOTTOM, FLOOR, CEILING = 0, 1, 2, 3, 4


@dataclass(frozen=True)
class Scene:
    """A world flattened into the arrays the render kernel reads (built once per world)."""

    edges: np.ndarray  # (E, 4) x0, y0, x1, y1 of every part's footprint edge, metres
    edge_part: np.ndarray  # (E,) the part an edge belongs to
    edge_s0: np.ndarray  # (E,) texture coordinate (m along the part's perimeter) at the edge's start
    edge_shade: np.ndarray  # (E,) lighting factor of the edge's face
    part_z: np.ndarray  # (P, 2) z_min, z_max
    part_texture: np.ndarray  # (P,) texture index
    part_seed: np.ndarray  # (P,) uint64 texture seed from the part's layout key
    part_frame: np.ndarray  # (P, 4) x, y, cos(yaw), sin(yaw) of the part's own frame (top/bottom coordinates)
    texture: np.ndarray  # (T + 2, 4) cell_m, tile_cells (0 = no tiling), tile_repeat, contrast; floor, ceiling last
    colour: np.ndarray  # (T + 2, 3) base BGR in [0, 1]
    ceiling_m: float


def _colour_of(name: str) -> np.ndarray:
    """A stable, moderately saturated BGR colour for a texture name."""
    h = zlib.crc32(name.encode()) / 2**32
    hue = 2 * math.pi * h
    rgb = 0.55 + 0.25 * np.cos(hue + np.array([0.0, 2.1, 4.2]))
    return rgb[::-1].copy()


@lru_cache(maxsize=8)
def scene_of(world: World) -> Scene:
    """The render arrays of a world, cached per world object (worlds are themselves cached per process)."""
    return _build_scene(world)


def _build_scene(world: World) -> Scene:
    names = sorted(world.spec.textures)
    index = {n: i for i, n in enumerate(names)}
    texture_rows, colours = [], []
    for name in names:
        t = world.spec.textures[name]
        cell = 1.0 / math.sqrt(max(t.features_per_m2, 0.25))
        tile_cells = round(t.tile_m / cell) if t.tile_m > 0 else 0
        texture_rows.append((cell, float(tile_cells), t.tile_repeat, min(1.0, 0.45 * t.strength)))
        colours.append(_colour_of(name))
    texture_rows += [(FLOOR_CELL_M, 0.0, 0.0, 0.12), (1.0, 0.0, 0.0, 0.0)]
    colours += [np.array([0.45, 0.5, 0.55]), np.array([0.92, 0.92, 0.92])]
    edges, edge_part, edge_s0, edge_shade = [], [], [], []
    part_z, part_texture, part_seed, part_frame = [], [], [], []
    for p, part in enumerate(world.parts):
        poly = part.polygon
        s = 0.0
        for (x0, y0), (x1, y1) in zip(poly, [*poly[1:], poly[0]], strict=True):
            length = math.hypot(x1 - x0, y1 - y0)
            normal = np.array([(y1 - y0) / max(length, 1e-9), -(x1 - x0) / max(length, 1e-9), 0.0])
            edges.append((x0, y0, x1, y1))
            edge_part.append(p)
            edge_s0.append(s)
            edge_shade.append(0.55 + 0.45 * abs(float(normal @ LIGHT)))
            s += length
        part_z.append((part.z_min, part.z_max))
        part_texture.append(index[part.texture])
        part_seed.append(zlib.crc32(part.layout.encode()))
        x, y, yaw = part.frame
        part_frame.append((x, y, math.cos(yaw), math.sin(yaw)))
    return Scene(
        edges=np.array(edges, dtype=np.float64).reshape(-1, 4),
        edge_part=np.array(edge_part, dtype=np.int64),
        edge_s0=np.array(edge_s0, dtype=np.float64),
        edge_shade=np.array(edge_shade, dtype=np.float64),
        part_z=np.array(part_z, dtype=np.float64).reshape(-1, 2),
        part_texture=np.array(part_texture, dtype=np.int64),
        part_seed=np.array(part_seed, dtype=np.uint64),
        part_frame=np.array(part_frame, dtype=np.float64).reshape(-1, 4),
        texture=np.array(texture_rows, dtype=np.float64),
        colour=np.array(colours, dtype=np.float64),
        ceiling_m=world.ceiling_m,
    )


# --- the kernel --------------------------------------------------------------------------------------------


@numba.njit(cache=True, inline="always")
def _mix(h: np.uint64) -> np.uint64:
    h ^= h >> np.uint64(33)
    h *= np.uint64(0xFF51AFD7ED558CCD)
    h ^= h >> np.uint64(33)
    h *= np.uint64(0xC4CEB9FE1A85EC53)
    h ^= h >> np.uint64(33)
    return h


@numba.njit(cache=True, inline="always")
def _hash(seed: np.uint64, a: np.int64, b: np.int64, salt: np.int64) -> np.uint64:
    h = seed * np.uint64(0x9E3779B97F4A7C15)
    h ^= np.uint64(a + (1 << 31)) * np.uint64(0xC2B2AE3D27D4EB4F)
    h = _mix(h)
    h ^= np.uint64(b + (1 << 31)) * np.uint64(0x165667B19E3779F9)
    h ^= np.uint64(salt) * np.uint64(0x27D4EB2F165667C5)
    return _mix(h)


@numba.njit(cache=True, inline="always")
def _unit(h: np.uint64, k: int) -> float:
    """The k-th 16-bit slice of a hash as a number in [0, 1)."""
    return float((h >> np.uint64(16 * k)) & np.uint64(0xFFFF)) / 65536.0


@numba.njit(cache=True)
def _texel(texture: np.ndarray, colour: np.ndarray, tex: int, seed: np.uint64, a: float, b: float, out: np.ndarray):
    """BGR in [0, 1] of texture `tex` at surface coordinates (a, b) metres: one rectangle per lattice cell."""
    cell, tile_cells, tile_repeat, contrast = texture[tex, 0], int(texture[tex, 1]), texture[tex, 2], texture[tex, 3]
    fa, fb = a / cell, b / cell
    ia, ib = np.int64(math.floor(fa)), np.int64(math.floor(fb))
    ka, kb, key_seed = ia, ib, seed
    if tile_cells > 0 and _unit(_hash(seed, ia, ib, 7), 0) < tile_repeat:
        ka, kb, key_seed = ia % tile_cells, ib % tile_cells, seed ^ np.uint64(0x5A5A5A5A)
    h = _hash(key_seed, ka, kb, 1)
    u, v = fa - ia, fb - ib
    in_u = 0.1 + 0.3 * _unit(h, 0) < u < 0.6 + 0.3 * _unit(h, 1)
    inside = in_u and 0.1 + 0.3 * _unit(h, 2) < v < 0.6 + 0.3 * _unit(h, 3)
    g = _hash(key_seed, ka, kb, 2)
    level = 0.5 + contrast * (2.0 * _unit(g, 0) - 1.0) if inside else 0.5 + 0.15 * contrast * (_unit(g, 1) - 0.5)
    for c in range(3):
        tint = 1.0 + (0.5 * contrast * (_unit(g, 2 + (c % 2)) - 0.5) if inside else 0.0)
        out[c] = min(1.0, max(0.0, colour[tex, c] * 2.0 * level * tint))


@numba.njit(cache=True, parallel=True)
def render_kernel(
    edges, edge_part, edge_s0, edge_shade, part_z, part_texture, part_seed, part_frame, texture, colour,
    ceiling_m, cam_x, cam_y, cam_yaw, cam_h, fx, fy, cx, cy, width, height,
):  # fmt: skip
    """(bgr float32 (H, W, 3) in [0, 1], depth float32 (H, W) metres along the optical axis; 0 = nothing).
    Columns are independent rays: they render in parallel, each pixel computed exactly as alone."""
    image = np.zeros((height, width, 3), dtype=np.float32)
    depth = np.zeros((height, width), dtype=np.float32)
    for col in numba.prange(width):
        _render_column(
            edges, edge_part, edge_s0, edge_shade, part_z, part_texture, part_seed, part_frame, texture, colour,
            ceiling_m, cam_x, cam_y, cam_yaw, cam_h, fx, fy, cx, cy, col, image, depth,
        )  # fmt: skip
    return image, depth


@numba.njit(cache=True)
def _render_column(
    edges, edge_part, edge_s0, edge_shade, part_z, part_texture, part_seed, part_frame, texture, colour,
    ceiling_m, cam_x, cam_y, cam_yaw, cam_h, fx, fy, cx, cy, col, image, depth,
):  # fmt: skip
    """One image column: its ray's crossings of every part's footprint, then each row's nearest surface."""
    parts, height = part_z.shape[0], image.shape[0]
    t_in = np.full(parts, np.inf)
    t_out = np.full(parts, -np.inf)
    entry = np.full(parts, -1, dtype=np.int64)
    crossings = np.zeros(parts, dtype=np.int64)
    crossed = np.empty(parts, dtype=np.int64)  # the parts this column's ray crosses
    texel = np.empty(3)
    floor_tex, ceiling_tex = texture.shape[0] - 2, texture.shape[0] - 1
    bearing = -math.atan((col + 0.5 - cx) / fx)  # left positive, as the scan's bearings
    cos_b = math.cos(bearing)
    dx, dy = math.cos(cam_yaw + bearing), math.sin(cam_yaw + bearing)
    for e in range(edges.shape[0]):
        x0, y0 = edges[e, 0], edges[e, 1]
        ex, ey = edges[e, 2] - x0, edges[e, 3] - y0
        denom = dx * ey - dy * ex
        if abs(denom) < 1e-12:
            continue
        wx, wy = x0 - cam_x, y0 - cam_y
        t = (wx * ey - wy * ex) / denom
        u = (wx * dy - wy * dx) / denom
        if t <= 1e-9 or u < 0.0 or u > 1.0:
            continue
        p = edge_part[e]
        crossings[p] += 1
        if t < t_in[p]:
            t_in[p] = t
            entry[p] = e
        t_out[p] = max(t_out[p], t)
    seen = 0
    for p in range(parts):
        if crossings[p] == 0:
            continue
        if crossings[p] % 2 == 1:  # the camera stands inside this footprint (under a table top)
            t_out[p] = t_in[p]
            t_in[p] = 0.0
            entry[p] = -1
        crossed[seen] = p
        seen += 1
    for row in range(height):
        k = (cy - (row + 0.5)) / fy  # height gained per metre of forward depth
        best, kind, hit_part = np.inf, -1, -1
        for j in range(seen):
            p = crossed[j]
            z_in, z_out = t_in[p] * cos_b, t_out[p] * cos_b
            h_in = cam_h + k * z_in
            z_min, z_max = part_z[p, 0], part_z[p, 1]
            if entry[p] >= 0 and z_min <= h_in <= z_max:
                z_hit, face = z_in, SIDE
            elif h_in > z_max and k < 0:
                z_hit, face = (z_max - cam_h) / k, TOP
            elif h_in < z_min and k > 0:
                z_hit, face = (z_min - cam_h) / k, BOTTOM
            else:
                continue
            if z_hit <= z_out + 1e-9 and z_hit < best:
                best, kind, hit_part = z_hit, face, p
        if k < 0 and -cam_h / k < best:
            best, kind = -cam_h / k, FLOOR
        elif k > 0 and (ceiling_m - cam_h) / k < best:
            best, kind = (ceiling_m - cam_h) / k, CEILING
        if not math.isfinite(best):
            continue
        t = best / cos_b
        hx, hy = cam_x + t * dx, cam_y + t * dy
        if kind == SIDE:
            e = entry[hit_part]
            a = edge_s0[e] + math.hypot(hx - edges[e, 0], hy - edges[e, 1])
            _texel(texture, colour, part_texture[hit_part], part_seed[hit_part], a, cam_h + k * best, texel)
            shade = edge_shade[e]
        elif kind <= BOTTOM:  # TOP or BOTTOM: texture in the part's own frame
            ox, oy = part_frame[hit_part, 0], part_frame[hit_part, 1]
            c, s = part_frame[hit_part, 2], part_frame[hit_part, 3]
            lx, ly = c * (hx - ox) + s * (hy - oy), -s * (hx - ox) + c * (hy - oy)
            _texel(texture, colour, part_texture[hit_part], part_seed[hit_part] ^ np.uint64(kind), lx, ly, texel)
            shade = 1.0 if kind == TOP else 0.5
        elif kind == FLOOR:
            _texel(texture, colour, floor_tex, np.uint64(11), hx, hy, texel)
            shade = 0.8
        else:
            _texel(texture, colour, ceiling_tex, np.uint64(13), hx, hy, texel)
            shade = 0.9
        for c3 in range(3):
            image[row, col, c3] = texel[c3] * shade
        depth[row, col] = best


# --- the camera ---------------------------------------------------------------------------------------------


def render_rgbd(world: World, camera: CameraModel, camera_pose: np.ndarray, rng: np.random.Generator) -> RgbdFrame:
    """The Kinect's view from world `camera_pose` (x, y, yaw of the optical centre), noise drawn from `rng`."""
    scene = scene_of(world)
    image, depth = render_kernel(
        scene.edges, scene.edge_part, scene.edge_s0, scene.edge_shade, scene.part_z, scene.part_texture,
        scene.part_seed, scene.part_frame, scene.texture, scene.colour, scene.ceiling_m,
        float(camera_pose[0]), float(camera_pose[1]), float(camera_pose[2]), CAMERA_HEIGHT_M,
        camera.fx, camera.fx, camera.cx, camera.cy, camera.width_px, camera.height_px,
    )  # fmt: skip
    noise_seed = np.uint64(rng.integers(0, 2**63)) if camera.depth_noise_per_m2 > 0 else np.uint64(0)
    bgr, depth_mm = sensor_images(
        image, depth, noise_seed, camera.depth_noise_per_m2, RGB_NOISE_GREY_LEVELS / 255.0,
        camera.depth_min_m, camera.depth_max_m,
    )  # fmt: skip
    return RgbdFrame(bgr=bgr, depth_mm=depth_mm)


@numba.njit(cache=True, inline="always")
def _noise(seed: np.uint64, pixel: np.int64, channel: np.int64) -> float:
    """A standard normal variate for one pixel and channel, as a counter-based hash of them: the sum of four
    uniform 16-bit slices, centred and scaled (Irwin–Hall, σ 1, bounded at ±3.46σ). Each pixel draws its own, in
    any order and on any thread; a numpy draw of 1.2 M variates a frame cost more than rendering it."""
    h = _hash(seed, pixel, channel, 17)
    total = _unit(h, 0) + _unit(h, 1) + _unit(h, 2) + _unit(h, 3)
    return (total - 2.0) * 1.7320508075688772  # √3: the sum's σ is √(4/12)


@numba.njit(cache=True, parallel=True)
def sensor_images(image, depth, noise_seed, depth_k, rgb_sigma, depth_min_m, depth_max_m):
    """What the camera delivers of a rendered view: depth σ = `depth_k`·z² and colour σ = `rgb_sigma` (no noise
    at all if `depth_k` is 0, Gazebo's camera), drawn from `noise_seed`; depth in mm, 0 outside the valid range;
    BGR8. Float32 arithmetic in NumPy's order (round half to even, clip(v·255 + 0.5)): a noiseless frame is what
    those NumPy expressions give, pixel for pixel."""
    height, width = depth.shape
    bgr = np.empty((height, width, 3), dtype=np.uint8)
    depth_mm = np.empty((height, width), dtype=np.uint16)
    noisy = depth_k > 0
    k, sigma = np.float32(depth_k), np.float32(rgb_sigma)
    low, high = np.float32(depth_min_m), np.float32(depth_max_m)
    for row in numba.prange(height):
        for col in range(width):
            pixel = np.int64(row * width + col)
            z = depth[row, col]
            if noisy:
                z = z + k * (z * z) * np.float32(_noise(noise_seed, pixel, 3))
            depth_mm[row, col] = np.uint16(np.rint(z * np.float32(1000.0))) if low < z < high else 0
            for c in range(3):
                v = image[row, col, c]
                if noisy:
                    v = v + sigma * np.float32(_noise(noise_seed, pixel, c))
                v = v * np.float32(255.0) + np.float32(0.5)
                bgr[row, col, c] = np.uint8(min(max(v, np.float32(0.0)), np.float32(255.0)))
    return bgr, depth_mm


def warm_up() -> None:
    """Compile (or load from numba's cache) the render kernel on a tiny image, before a worker's first job."""
    from slam_runner.world.model import load_world

    tiny = CameraModel(hfov_rad=1.0, depth_min_m=0.4, depth_max_m=5.0, depth_noise_per_m2=0.0, width_px=8, height_px=6)
    render_rgbd(load_world("qbot2_room"), tiny, np.array([1.0, 1.0, 0.0]), np.random.default_rng(0))
