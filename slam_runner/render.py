"""Pictures of a run: the saved map with the estimated and true trajectories and the loop closures drawn."""

from __future__ import annotations

import cv2
import numpy as np

from slam_runner.occupancy import OccupancyMap

SCALE = 3
TRUE_BGR = (60, 170, 40)  # green
ESTIMATED_BGR = (200, 90, 20)  # blue
CLOSURE_BGR = (40, 40, 220)  # red
MARGIN_CELLS = 10


def map_picture(
    occupancy: OccupancyMap,
    estimated: np.ndarray,
    truth: np.ndarray,
    closures: list[tuple[int, int]],
) -> bytes:
    """A PNG: the map cropped to its known area, trajectories (n, 3) in the map frame, closures as node pairs."""
    image = occupancy.to_image()
    rows, cols = np.nonzero(image != 205)
    height = image.shape[0]
    if rows.size:
        r0, r1 = max(rows.min() - MARGIN_CELLS, 0), min(rows.max() + MARGIN_CELLS, height)
        c0, c1 = max(cols.min() - MARGIN_CELLS, 0), min(cols.max() + MARGIN_CELLS, image.shape[1])
    else:
        r0, r1, c0, c1 = 0, height, 0, image.shape[1]
    crop = cv2.cvtColor(image[r0:r1, c0:c1], cv2.COLOR_GRAY2BGR)
    crop = cv2.resize(crop, None, fx=SCALE, fy=SCALE, interpolation=cv2.INTER_NEAREST)
    ox, oy, _ = occupancy.origin_m

    def pixels(poses: np.ndarray) -> np.ndarray:
        col = (poses[:, 0] - ox) / occupancy.resolution_m - c0
        row = (height - (poses[:, 1] - oy) / occupancy.resolution_m) - r0
        return np.round(np.column_stack([col, row]) * SCALE).astype(np.int32)

    if len(truth) > 1:
        cv2.polylines(crop, [pixels(truth)], False, TRUE_BGR, 2, cv2.LINE_AA)
    if len(estimated) > 1:
        points = pixels(estimated)
        cv2.polylines(crop, [points], False, ESTIMATED_BGR, 2, cv2.LINE_AA)
        for a, b in closures:
            cv2.line(crop, tuple(points[a]), tuple(points[b]), CLOSURE_BGR, 1, cv2.LINE_AA)
        cv2.circle(crop, tuple(points[0]), 5, ESTIMATED_BGR, -1)
    if len(truth) < 2 and len(estimated) < 2:
        ok, png = cv2.imencode(".png", crop)
        return png.tobytes()
    legend = [("true path", TRUE_BGR), ("estimated path", ESTIMATED_BGR), ("loop closures", CLOSURE_BGR)]
    band = np.full((8 + 16 * len(legend), crop.shape[1], 3), 255, dtype=np.uint8)
    for i, (label, colour) in enumerate(legend):
        y = 12 + 16 * i
        cv2.line(band, (6, y), (24, y), colour, 2)
        cv2.putText(band, label, (30, y + 4), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    crop = np.vstack([crop, band])
    ok, png = cv2.imencode(".png", crop)
    assert ok
    return png.tobytes()
