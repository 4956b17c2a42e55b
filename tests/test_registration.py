"""The mimic's visual registration: it recovers a known transform, refuses what RTAB-Map refuses (too few
features, matches or inliers), and is a function of its inputs and its random generator alone."""

from __future__ import annotations

import numpy as np

from slam_runner.backends.mimic.registration import RegistrationSet, register
from slam_runner.sensors.platform import platform

CAMERA = platform("gazebo").camera
TRUE = np.array([0.3, -0.1, 0.2])  # A's points in B's camera frame: x forward, y left


def _sets(points: int = 80, seed: int = 1) -> tuple[RegistrationSet, RegistrationSet]:
    rng = np.random.default_rng(seed)
    xyz_a = np.column_stack(
        [rng.uniform(1.5, 4.0, points), rng.uniform(-0.8, 0.8, points), rng.uniform(-0.4, 0.4, points)]
    )
    c, s = np.cos(TRUE[2]), np.sin(TRUE[2])
    xyz_b = np.column_stack(
        [TRUE[0] + c * xyz_a[:, 0] - s * xyz_a[:, 1], TRUE[1] + s * xyz_a[:, 0] + c * xyz_a[:, 1], xyz_a[:, 2]]
    )
    uv_b = np.column_stack(
        [CAMERA.cx - CAMERA.fx * xyz_b[:, 1] / xyz_b[:, 0], CAMERA.cy - CAMERA.fx * xyz_b[:, 2] / xyz_b[:, 0]]
    )
    words = np.arange(points)
    a = RegistrationSet(word=words, xyz=xyz_a, uv=np.zeros((points, 2)))
    return a, RegistrationSet(word=words, xyz=xyz_b, uv=uv_b)


def _register(a, b, seed=0, min_inliers=15):
    return register(a, b, min_inliers=min_inliers, camera=CAMERA, rng=np.random.default_rng(seed))


def test_a_known_transform_is_recovered_with_every_match_an_inlier():
    a, b = _sets()
    result = _register(a, b)
    assert result.ok and result.reason == ""
    assert np.allclose(result.transform, TRUE, atol=1e-6)
    assert result.inliers == result.matches == 80
    assert 0 < result.linear_variance < 1e-6  # noise-free points: a stiff link


def test_too_few_features_matches_or_inliers_are_refused_with_the_reason():
    a, b = _sets(points=10)
    assert _register(a, b).reason == "not enough features in images"
    a, b = _sets()
    other = RegistrationSet(word=b.word + 70, xyz=b.xyz, uv=b.uv)  # 10 words in common
    assert _register(a, other).reason == "not enough matches"
    shuffled = np.random.default_rng(3).permutation(80)
    lying = RegistrationSet(word=b.word, xyz=b.xyz[shuffled], uv=b.uv[shuffled])  # every word at another's place
    refused = _register(a, lying)
    assert not refused.ok and refused.reason.startswith("not enough inliers") and refused.inliers < 15


def test_the_inlier_gate_is_vis_min_inliers():
    a, b = _sets(points=40)
    assert _register(a, b, min_inliers=40).ok
    assert _register(a, b, min_inliers=41).reason == "not enough features in images"


def test_the_same_generator_gives_the_same_registration():
    a, b = _sets()
    noisy = RegistrationSet(word=b.word, xyz=b.xyz, uv=b.uv + np.random.default_rng(5).normal(0, 0.8, b.uv.shape))
    first, again = _register(a, noisy, seed=11), _register(a, noisy, seed=11)
    assert first.ok and np.array_equal(first.transform, again.transform) and first.inliers == again.inliers
