"""SE(2) algebra: compose, inverse and between agree with each other, one pose at a time and vectorised."""

from __future__ import annotations

import math

import numpy as np

from slam_runner.se2 import between, compose, inverse, wrap

RNG = np.random.default_rng(7)
POSES = np.column_stack([RNG.uniform(-5, 5, (50, 2)), RNG.uniform(-math.pi, math.pi, 50)])


def test_a_pose_composed_with_its_inverse_is_the_identity():
    for pose in POSES:
        assert np.allclose(compose(pose, inverse(pose)), 0.0, atol=1e-12)
        assert np.allclose(compose(inverse(pose), pose), 0.0, atol=1e-12)


def test_between_undoes_compose_and_compose_is_associative():
    a, b, c = POSES[:16], POSES[16:32], POSES[32:48]
    assert np.allclose(between(a, compose(a, b)), b)
    assert np.allclose(compose(compose(a, b), c), compose(a, compose(b, c)))


def test_one_pose_at_a_time_is_the_vectorised_arithmetic():
    a, b = POSES[:25], POSES[25:]
    one = np.array([compose(x, y) for x, y in zip(a, b, strict=True)])
    assert np.allclose(one, compose(a, b), atol=1e-12)
    assert np.allclose(np.array([inverse(x) for x in a]), inverse(a), atol=1e-12)


def test_compose_moves_in_the_first_poses_frame():
    """A step 1 m ahead of a robot facing +y lands at +y; yaw adds."""
    assert np.allclose(
        compose(np.array([1.0, 2.0, math.pi / 2]), np.array([1.0, 0.0, 0.25])), [1, 3, math.pi / 2 + 0.25]
    )


def test_wrap_keeps_angles_in_minus_pi_to_pi():
    angles = np.linspace(-20, 20, 401)
    wrapped = wrap(angles)
    assert ((wrapped >= -math.pi) & (wrapped < math.pi)).all()
    assert np.allclose(np.cos(wrapped), np.cos(angles)) and np.allclose(np.sin(wrapped), np.sin(angles))
    assert wrap(math.pi) == -math.pi  # the half-open interval: π and −π are one heading
