"""Visual registration between two signatures, gated by Vis/MinInliers (RTAB-Map RegistrationVis, 3D→2D).

As RTAB-Map: correspondences are words unique in both signatures; |words3(A)|, |words(B)| and the matches
must each reach MinInliers; a 3-DoF RANSAC (Reg/Force3DoF) keeps hypotheses whose reprojection error in B's
image is below Vis/PnPReprojError pixels; the result needs inliers ≥ MinInliers. The link's covariance is
RTAB-Map's: 2.1981 × the 25th-percentile squared 3D error (linear) and angle error (angular), no floor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from slam_runner.sensors.platform import CameraModel

COVARIANCE_SCALE = 2.1981
MIN_VARIANCE = 1e-9  # numerical guard only, far below any real residual


@dataclass(frozen=True)
class RegistrationSet:
    """The words a signature offers registration, sorted by word id: word (K,), xyz (K, 3) camera frame,
    uv (K, 2) pixels."""

    word: np.ndarray
    xyz: np.ndarray
    uv: np.ndarray


@dataclass(frozen=True)
class Registration:
    """The transform taking A's camera-frame points into B's (x, y, yaw), or a reason it failed."""

    transform: np.ndarray | None
    inliers: int
    matches: int
    linear_variance: float = 0.0
    angular_variance: float = 0.0
    reason: str = ""

    @property
    def ok(self) -> bool:
        return self.transform is not None


def _rigid_fit(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Least-squares 2D rigid transform (x, y, yaw) mapping points a (N, 2) onto b (N, 2)."""
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    da, db = a - ca, b - cb
    yaw = np.arctan2((da[:, 0] * db[:, 1] - da[:, 1] * db[:, 0]).sum(), (da * db).sum())
    c, s = np.cos(yaw), np.sin(yaw)
    t = cb - np.array([c * ca[0] - s * ca[1], s * ca[0] + c * ca[1]])
    return np.array([t[0], t[1], yaw])


def _reprojection_inliers(
    transforms: np.ndarray, xyz_a: np.ndarray, uv_b: np.ndarray, camera: CameraModel, max_error_px: float
) -> np.ndarray:
    """(H, M) inlier mask: A's points moved by each of H transforms (H, 3), projected into B's image."""
    c, s = np.cos(transforms[:, 2:3]), np.sin(transforms[:, 2:3])  # (H, 1)
    x = transforms[:, 0:1] + c * xyz_a[:, 0] - s * xyz_a[:, 1]  # axes: (hypothesis, match)
    y = transforms[:, 1:2] + s * xyz_a[:, 0] + c * xyz_a[:, 1]
    in_front = x > 0.1
    x = np.where(in_front, x, 1.0)
    du = camera.cx - camera.fx * y / x - uv_b[:, 0]
    dv = camera.cy - camera.fx * xyz_a[:, 2] / x - uv_b[:, 1]
    return in_front & (du * du + dv * dv < max_error_px**2)


def register(
    a: RegistrationSet,
    b: RegistrationSet,
    *,
    min_inliers: int,
    camera: CameraModel,
    rng: np.random.Generator,
    max_error_px: float = 2.0,
    iterations: int = 300,
) -> Registration:
    """Estimate B's view of A's points; A is the older node, B the new frame."""
    if a.word.size < min_inliers or b.word.size < min_inliers:
        return Registration(None, 0, 0, reason="not enough features in images")
    _, ia, ib = np.intersect1d(a.word, b.word, assume_unique=True, return_indices=True)
    matches = ia.size
    if matches < min_inliers:
        return Registration(None, 0, matches, reason="not enough matches")
    xyz_a, xyz_b, uv_b = a.xyz[ia].astype(float), b.xyz[ib].astype(float), b.uv[ib].astype(float)
    pairs = rng.integers(0, matches, size=(iterations, 2))
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    pa, pb = xyz_a[pairs, :2], xyz_b[pairs, :2]  # axes: (hypothesis, pair member, xy)
    va, vb = pa[:, 1] - pa[:, 0], pb[:, 1] - pb[:, 0]
    yaw = np.arctan2(va[:, 0] * vb[:, 1] - va[:, 1] * vb[:, 0], (va * vb).sum(axis=1))
    c, s = np.cos(yaw), np.sin(yaw)
    ma, mb = pa.mean(axis=1), pb.mean(axis=1)
    tx = mb[:, 0] - (c * ma[:, 0] - s * ma[:, 1])
    ty = mb[:, 1] - (s * ma[:, 0] + c * ma[:, 1])
    hypotheses = np.column_stack([tx, ty, yaw])
    if hypotheses.shape[0] == 0:
        return Registration(None, 0, matches, reason="degenerate sample")
    counts = _reprojection_inliers(hypotheses, xyz_a, uv_b, camera, max_error_px).sum(axis=1)
    best = int(np.argmax(counts))
    if counts[best] < min_inliers:
        return Registration(None, int(counts[best]), matches, reason="not enough inliers")
    inliers = _reprojection_inliers(hypotheses[best : best + 1], xyz_a, uv_b, camera, max_error_px)[0]
    refined = _rigid_fit(xyz_a[inliers, :2], xyz_b[inliers, :2])
    final = _reprojection_inliers(refined[None], xyz_a, uv_b, camera, max_error_px)[0]
    if final.sum() < min_inliers:
        return Registration(None, int(final.sum()), matches, reason="not enough inliers after refinement")
    moved = np.column_stack(
        [
            refined[0] + np.cos(refined[2]) * xyz_a[final, 0] - np.sin(refined[2]) * xyz_a[final, 1],
            refined[1] + np.sin(refined[2]) * xyz_a[final, 0] + np.cos(refined[2]) * xyz_a[final, 1],
            xyz_a[final, 2],
        ]
    )
    target = xyz_b[final]
    squared_error = ((moved - target) ** 2).sum(axis=1)
    cosine = (moved * target).sum(axis=1) / (np.linalg.norm(moved, axis=1) * np.linalg.norm(target, axis=1))
    angle_error = np.arccos(np.clip(cosine, -1.0, 1.0))
    return Registration(
        transform=refined,
        inliers=int(final.sum()),
        matches=matches,
        linear_variance=max(COVARIANCE_SCALE * float(np.percentile(squared_error, 25)), MIN_VARIANCE),
        angular_variance=max(COVARIANCE_SCALE * float(np.percentile(angle_error, 25)), MIN_VARIANCE),
    )
