"""SE(2) pose algebra on (..., 3) arrays of (x, y, yaw): vectorised compose, inverse and between."""

from __future__ import annotations

import numpy as np


def wrap(angle: np.ndarray | float) -> np.ndarray | float:
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a ⊕ b: pose b expressed in a's frame, taken to a's parent frame."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.ndim == b.ndim == 1:
        return _compose_one(a, b)
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    return np.stack(
        [
            a[..., 0] + c * b[..., 0] - s * b[..., 1],
            a[..., 1] + s * b[..., 0] + c * b[..., 1],
            wrap(a[..., 2] + b[..., 2]),
        ],
        axis=-1,
    )


def inverse(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a, float)
    if a.ndim == 1:
        return _inverse_one(a)
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    return np.stack([-c * a[..., 0] - s * a[..., 1], s * a[..., 0] - c * a[..., 1], wrap(-a[..., 2])], axis=-1)


def between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a⁻¹ ⊕ b: pose b in a's frame."""
    return compose(inverse(a), b)


# One pose at a time is most of the mimic's calls (a node against a node): the same arithmetic on Python floats,
# without building and stacking 0-d arrays, is ~10x quicker.


def _compose_one(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ax, ay, ayaw = a.tolist()
    bx, by, byaw = b.tolist()
    c, s = np.cos(ayaw), np.sin(ayaw)
    return np.array([ax + c * bx - s * by, ay + s * bx + c * by, _wrap_one(ayaw + byaw)])


def _inverse_one(a: np.ndarray) -> np.ndarray:
    x, y, yaw = a.tolist()
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([-c * x - s * y, s * x - c * y, _wrap_one(-yaw)])


def _wrap_one(angle: float) -> float:
    return float((np.float64(angle) + np.pi) % (2 * np.pi) - np.pi)
