"""The mimic's visual features: what GFTT finds in the rendered Kinect images, as the bank models it."""

from __future__ import annotations

import math

import cv2
import numpy as np

from slam_runner.sensors.features import FLOOR_WORDS, _face_points, build_feature_bank, observe
from slam_runner.sensors.kinect import render_rgbd
from slam_runner.sensors.platform import CAMERA_HEIGHT_M, platform
from slam_runner.world.model import load_world


def test_a_texture_cell_is_the_four_corners_of_its_rectangle():
    s, z, contrast = _face_points(10.0, 0.0, 2.0, 25.0, np.random.default_rng(1))
    cells = 25.0 * 10.0 * 2.0
    assert 0.85 * 4 * cells < s.size < 1.1 * 4 * cells  # a few corners fall off the face's edges
    assert ((s >= 0) & (s <= 10) & (z >= 0) & (z <= 2)).all() and ((contrast > 0) & (contrast <= 1)).all()


def test_the_bank_holds_about_as_many_corners_per_frame_as_gftt_finds_in_the_rendered_image():
    """Measured, not assumed: OpenCV's GFTT at RTAB-Map's settings on the renderer's image of the same view."""
    world = load_world("roboticslab")
    bank, camera = build_feature_bank(world), platform("gazebo").camera
    rng = np.random.default_rng(0)
    for yaw in (0.0, math.pi / 2, math.pi):
        pose = np.array([3.0, 2.6, yaw])
        seen = observe(bank, camera, pose, world.segments, rng)
        image = render_rgbd(world, camera, pose, rng)
        grey = cv2.cvtColor(image.bgr, cv2.COLOR_BGR2GRAY)
        mask = ((image.depth_mm > 0) & (image.depth_mm <= 4000)).astype(np.uint8) * 255
        corners = cv2.goodFeaturesToTrack(grey, 1000, 0.001, 7, mask=mask, blockSize=3)
        kept = int((seen.depth <= 4.0).sum())
        assert len(corners) / 2 < min(kept, 1000) < len(corners) * 2, (yaw, kept, len(corners))


def test_floor_corners_are_seen_beyond_the_camera_s_blind_band_and_mostly_repeat_their_words():
    world = load_world("roboticslab")
    bank, camera = build_feature_bank(world), platform("gazebo").camera
    seen = observe(bank, camera, np.array([3.0, 2.6, 0.0]), world.segments, np.random.default_rng(0))
    floor = np.isin(seen.word, bank.word[~bank.normal.any(axis=1)])  # floor points carry no normal
    assert floor.sum() > 20 and np.allclose(seen.xyz[floor, 2], -CAMERA_HEIGHT_M, atol=0.05)
    blind_m = CAMERA_HEIGHT_M / math.tan(camera.vfov_rad / 2)
    assert seen.depth[floor].min() > 0.95 * blind_m
    words, counts = np.unique(seen.word[floor], return_counts=True)
    assert words.size <= FLOOR_WORDS and counts[counts > 1].sum() > 0.5 * floor.sum()  # unmatchable: repeats
