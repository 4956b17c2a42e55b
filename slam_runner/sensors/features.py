"""Simulated visual words: a fixed bank of textured 3D feature points per world, and what a Kinect sees of it.

The bank stands in for the GFTT/BRIEF keypoints RTAB-Map finds in the rendered Kinect images (sensors.kinect),
quantised into its vocabulary. Each part face carries the four corners of every texture cell's rectangle, as the
renderer draws them; identical objects share one layout (same local positions, same words), tiled textures
(brick) repeat most of one tile's words along every wall, and the floor carries weak corners whose words repeat
(bench/calibrate.py compares the counts with real RTAB-Map's). An observation applies the camera's
frustum, valid depth, facing and 2.5D occlusion, then pixel and depth noise and word-quantisation noise
(a distant or oblique feature is more often quantised to another word of its vocabulary block).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from slam_runner.sensors.kernels import in_view, occluded, segments_meeting_box
from slam_runner.sensors.platform import CAMERA_HEIGHT_M, CameraModel
from slam_runner.world.model import Part, World

MAX_FEATURE_HEIGHT_M = 2.0  # above this the low camera never sees a face
# The floor, as GFTT finds it in the rendered images (measured with cv2.goodFeaturesToTrack at RTAB-Map's GFTT
# settings on roboticslab frames: 39 keypoints per m² of floor seen 1–2 m away, where most floor is seen):
# weak corners (the renderer's floor contrast 0.12 against the walls' 0.45) that look alike, so they draw their
# words from one small block and mostly repeat within an image (RTAB-Map then cannot match them).
FLOOR_FEATURES_PER_M2 = 39.0
FLOOR_STRENGTH = 0.12 / 0.45
FLOOR_WORDS = 64


def _stable_seed(*keys: str) -> int:
    return int.from_bytes(hashlib.blake2b("|".join(keys).encode(), digest_size=8).digest(), "little")


@dataclass(frozen=True)
class FeatureBank:
    """N feature points. position (N, 3) world m; normal (N, 2) outward, unit; word (N,) canonical word id;
    block_start / block_size (N,) the vocabulary block a noisy quantisation draws from; strength (N,)."""

    position: np.ndarray
    normal: np.ndarray
    word: np.ndarray
    block_start: np.ndarray
    block_size: np.ndarray
    strength: np.ndarray


def _face_points(length: float, z_min: float, z_max: float, density: float, rng: np.random.Generator):
    """(s along the face, z, contrast) of a face's corner features.

    The Kinect renderer draws each texture cell (side 1/√density) as one rectangle of its own grey level on a
    background, and a corner detector finds its four corners: so a cell is four features, each a word of its
    own, as strong as the rectangle's contrast with the background (slam_runner.sensors.kinect._texel)."""
    z_max = min(z_max, MAX_FEATURE_HEIGHT_M)
    if z_max <= z_min or length <= 0:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    cells = rng.poisson(density * length * (z_max - z_min))
    side = 1.0 / math.sqrt(density)
    centre_s, centre_z = rng.uniform(0, length, cells), rng.uniform(z_min, z_max, cells)
    low = side * (0.1 + 0.3 * rng.random((cells, 2)) - 0.5)  # axes: (cell, s/z) rectangle's lower corner
    high = side * (0.6 + 0.3 * rng.random((cells, 2)) - 0.5)
    contrast = np.maximum(np.abs(2 * rng.random(cells) - 1), 0.05)
    corner_s = centre_s[:, None] + np.column_stack([low[:, 0], high[:, 0], high[:, 0], low[:, 0]])
    corner_z = centre_z[:, None] + np.column_stack([low[:, 1], low[:, 1], high[:, 1], high[:, 1]])
    keep = (corner_s >= 0) & (corner_s <= length) & (corner_z >= z_min) & (corner_z <= z_max)
    return corner_s[keep], corner_z[keep], np.repeat(contrast, 4).reshape(-1, 4)[keep]


class _BankBuilder:
    def __init__(self, world: World) -> None:
        self.world = world
        self.blocks: dict[str, tuple[int, int]] = {}
        self.next_word = 0
        self.rows: list[tuple[np.ndarray, ...]] = []

    def block(self, key: str, size: int) -> tuple[int, int]:
        if key not in self.blocks:
            self.blocks[key] = (self.next_word, max(size, 1))
            self.next_word += max(size, 1)
        return self.blocks[key]

    def add_part(self, part: Part) -> None:
        texture = self.world.spec.textures[part.texture]
        if texture.features_per_m2 <= 0:
            return
        if texture.tile_m > 0:
            self._add_tiled(part, texture)
            return
        # one layout per key, defined in the part's own frame, so identical objects look identical
        ox, oy, yaw = part.frame
        c, s = math.cos(-yaw), math.sin(-yaw)
        local = [((x - ox) * c - (y - oy) * s, (x - ox) * s + (y - oy) * c) for x, y in part.polygon]
        rng = np.random.default_rng(_stable_seed("layout", part.layout))
        faces = []
        for (x0, y0), (x1, y1) in zip(local, [*local[1:], local[0]], strict=True):
            length = math.hypot(x1 - x0, y1 - y0)
            along, z, contrast = _face_points(length, part.z_min, part.z_max, texture.features_per_m2, rng)
            faces.append((x0, y0, x1, y1, length, along, z, contrast))
        total = sum(f[5].size for f in faces)
        start, size = self.block(part.layout, total)
        word = start
        for x0, y0, x1, y1, length, along, z, contrast in faces:
            if along.size == 0:
                continue
            tx, ty = (x1 - x0) / length, (y1 - y0) / length
            lx, ly = x0 + tx * along, y0 + ty * along
            words = np.arange(word, word + along.size)
            word += along.size
            self._emit(part.frame, lx, ly, z, (ty, -tx), words, start, size, texture.strength * contrast)

    def _add_tiled(self, part: Part, texture) -> None:
        """A tiled surface: per tile, `tile_repeat` of the points reuse the tile's shared words."""
        tile_rng = np.random.default_rng(_stable_seed("tile", part.texture))
        tile_s, tile_z, tile_contrast = _face_points(
            texture.tile_m, part.z_min, part.z_max, texture.features_per_m2, tile_rng
        )
        shared_start, shared_size = self.block(f"tile/{part.texture}", tile_s.size)
        rng = np.random.default_rng(_stable_seed("tiled-part", part.layout, repr(part.polygon)))
        poly = part.polygon
        for (x0, y0), (x1, y1) in zip(poly, [*poly[1:], poly[0]], strict=True):
            length = math.hypot(x1 - x0, y1 - y0)
            if length < texture.tile_m / 2:
                continue  # wall ends
            tx, ty = (x1 - x0) / length, (y1 - y0) / length
            for k in range(math.ceil(length / texture.tile_m)):
                along = k * texture.tile_m + tile_s
                keep = along < length
                shared = rng.random(tile_s.size) < texture.tile_repeat
                unique_start, _ = self.block(f"tile-unique/{part.layout}/{x0},{y0}/{k}", tile_s.size)
                words = np.where(shared, shared_start + np.arange(tile_s.size), unique_start + np.arange(tile_s.size))
                starts = np.where(shared, shared_start, unique_start)
                self._emit(
                    (0, 0, 0),
                    x0 + tx * along[keep],
                    y0 + ty * along[keep],
                    tile_z[keep],
                    (ty, -tx),
                    words[keep],
                    starts[keep],
                    shared_size,
                    texture.strength * tile_contrast[keep],
                )

    def _emit(self, frame, lx, ly, z, normal, words, start, size, strength) -> None:
        ox, oy, yaw = frame
        c, s = math.cos(yaw), math.sin(yaw)
        n = np.asarray(lx).size
        position = np.column_stack([ox + c * lx - s * ly, oy + s * lx + c * ly, z])
        nx, ny = normal
        world_normal = np.tile([c * nx - s * ny, s * nx + c * ny], (n, 1))
        self.rows.append(
            (
                position,
                world_normal,
                np.asarray(words),
                np.broadcast_to(start, n),
                np.full(n, size),
                np.broadcast_to(strength, n),
            )
        )

    def add_floor(self) -> None:
        """Floor corners over the room's interior: a normal of (0, 0) marks them (seen from above, any way)."""
        x_min, y_min, x_max, y_max = self.world.floor_extent
        rng = np.random.default_rng(_stable_seed("floor", self.world.spec.name))
        count = rng.poisson(FLOOR_FEATURES_PER_M2 * (x_max - x_min) * (y_max - y_min))
        start, size = self.block("floor", FLOOR_WORDS)
        position = np.column_stack(
            [rng.uniform(x_min, x_max, count), rng.uniform(y_min, y_max, count), np.zeros(count)]
        )
        self.rows.append(
            (
                position,
                np.zeros((count, 2)),
                start + rng.integers(0, size, count),
                np.full(count, start),
                np.full(count, size),
                FLOOR_STRENGTH * np.maximum(rng.random(count), 0.05),
            )
        )

    def build(self) -> FeatureBank:
        for part in self.world.parts:
            self.add_part(part)
        self.add_floor()
        cols = list(zip(*self.rows, strict=True))
        return FeatureBank(
            position=np.concatenate(cols[0]).astype(np.float64),
            normal=np.concatenate(cols[1]).astype(np.float64),
            word=np.concatenate(cols[2]).astype(np.int32),
            block_start=np.concatenate(cols[3]).astype(np.int32),
            block_size=np.concatenate(cols[4]).astype(np.int32),
            strength=np.concatenate(cols[5]).astype(np.float64),
        )


def build_feature_bank(world: World) -> FeatureBank:
    """The world's feature bank: a pure function of the world file."""
    return _BankBuilder(world).build()


@dataclass(frozen=True)
class Observation:
    """The features one keyframe sees, K rows: observed word (K,), pixel uv (K, 2), camera-frame point xyz
    (K, 3; x forward, y left, z up, from the measured depth), depth (K,) and detector response (K,)."""

    word: np.ndarray
    uv: np.ndarray
    xyz: np.ndarray
    depth: np.ndarray
    response: np.ndarray

    @cached_property
    def strongest_first(self) -> np.ndarray:
        """Row indices by decreasing response, ties in row order: the order Kp/MaxFeatures keeps features in.
        Sorted once per frame, as replay's candidates all take their features from the same frames."""
        return np.argsort(-self.response, kind="stable")


MAX_INCIDENCE_RAD = math.radians(75)
RESPONSE_DEPTH_SCALE_M = 3.5


def observe(
    bank: FeatureBank,
    camera: CameraModel,
    pose: tuple[float, float, float],
    occluders: np.ndarray,
    rng: np.random.Generator,
) -> Observation:
    """What the camera at world `pose` (x, y, yaw of the camera) detects of the bank."""
    x, y, yaw = (float(v) for v in pose)
    tan_h, tan_v = math.tan(camera.hfov_rad / 2), math.tan(camera.vfov_rad / 2)
    idx, forward, left, facing = in_view(
        bank.position, bank.normal, x, y, yaw, CAMERA_HEIGHT_M, camera.depth_min_m, camera.depth_max_m,
        tan_h, tan_v, math.cos(MAX_INCIDENCE_RAD),
    )  # fmt: skip
    if idx.size:
        points = np.ascontiguousarray(bank.position[idx])
        x_min, y_min = np.minimum(points[:, :2].min(axis=0), (x, y))
        x_max, y_max = np.maximum(points[:, :2].max(axis=0), (x, y))
        nearby = segments_meeting_box(occluders, x_min, y_min, x_max, y_max)
        clear = ~occluded(x, y, CAMERA_HEIGHT_M, points, nearby)
        idx, forward, left, facing = idx[clear], forward[clear], left[clear], facing[clear]
    up = bank.position[idx, 2] - CAMERA_HEIGHT_M
    k = idx.size
    noise = rng.standard_normal((k, 4))  # axes: pixel u, pixel v, depth, response
    true_depth = forward
    depth = true_depth + camera.depth_noise_per_m2 * true_depth**2 * noise[:, 2]
    u = camera.cx - camera.fx * left / true_depth + camera.pixel_noise_px * noise[:, 0]
    v = camera.cy - camera.fx * up / true_depth + camera.pixel_noise_px * noise[:, 1]
    xyz = np.column_stack([depth, (camera.cx - u) * depth / camera.fx, (camera.cy - v) * depth / camera.fx])
    # word quantisation: a far or oblique view lands on another word of the same block more often
    p_quantise = 0.05 + 0.03 * true_depth + 0.15 * (1 - facing)
    swap = rng.random(k) < p_quantise
    other = bank.block_start[idx] + rng.integers(0, 1 << 30, k) % bank.block_size[idx]
    word = np.where(swap, other, bank.word[idx]).astype(np.int32)
    response = (
        bank.strength[idx] * np.exp(-((true_depth / RESPONSE_DEPTH_SCALE_M) ** 2)) * facing * np.exp(0.25 * noise[:, 3])
    )
    return Observation(
        word=word,
        uv=np.column_stack([u, v]).astype(np.float32),
        xyz=xyz.astype(np.float32),
        depth=depth.astype(np.float32),
        response=response.astype(np.float32),
    )
