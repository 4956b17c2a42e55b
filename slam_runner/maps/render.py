"""Pictures of a run: the saved map with the estimated and true trajectories and the loop closures drawn."""

from __future__ import annotations

import cv2
import numpy as np

from slam_runner.maps.occupancy import OccupancyMap

SCALE = 3
TRUE_BGR = (60, 170, 40)  # green
ESTIMATED_BGR = (200, 90, 20)  # blue
CLOSURE_BGR = (40, 40, 220)  # red
SOURCE_ONLY_BGR = (220, 120, 30)  # blue
RUN_ONLY_BGR = (40, 40, 220)  # red
MARGIN_CELLS = 10


def _scale_bar(image: np.ndarray, metre_px: float) -> None:
    """A 1 m bar (or 0.5 m / 2 m, whichever fits) in the picture's lower left, on a white patch, drawn in place."""
    length_m = 1.0
    while length_m * metre_px > image.shape[1] / 3 and length_m > 0.25:
        length_m /= 2
    while length_m * metre_px < 30 and length_m < 64:
        length_m *= 2
    length = round(length_m * metre_px)
    x0, y0 = 8, image.shape[0] - 10
    cv2.rectangle(image, (x0 - 4, y0 - 20), (x0 + length + 4, y0 + 5), (255, 255, 255), -1)
    cv2.line(image, (x0, y0), (x0 + length, y0), (0, 0, 0), 3)
    label = f"{length_m:g} m"
    cv2.putText(image, label, (x0, y0 - 7), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1, cv2.LINE_AA)


def _legend(width: int, entries: list[tuple[str, tuple[int, int, int]]], swatch: bool = False) -> np.ndarray:
    """A white band naming what each colour means: a line per entry (a filled square when `swatch`)."""
    band = np.full((8 + 16 * len(entries), width, 3), 255, dtype=np.uint8)
    for i, (label, colour) in enumerate(entries):
        y = 12 + 16 * i
        if swatch:
            cv2.rectangle(band, (8, y - 5), (20, y + 5), colour, -1)
        else:
            cv2.line(band, (6, y), (24, y), colour, 2)
        cv2.putText(band, label, (30, y + 4), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    return band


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
    _scale_bar(crop, SCALE / occupancy.resolution_m)
    if len(truth) < 2 and len(estimated) < 2:
        ok, png = cv2.imencode(".png", crop)
        return png.tobytes()
    legend = [("true path", TRUE_BGR), ("estimated path", ESTIMATED_BGR), ("loop closures", CLOSURE_BGR)]
    crop = np.vstack([crop, _legend(crop.shape[1], legend)])
    ok, png = cv2.imencode(".png", crop)
    assert ok
    return png.tobytes()


def agreement_picture(source: OccupancyMap, run_on_source: OccupancyMap, caption: str) -> bytes:
    """A PNG of three panels on the source map's cells, cropped to its known area: the source map (made by a
    real robot), the simulated run's map, and both overlaid (source walls blue, the run's red, both black)."""
    known = source.known | run_on_source.known
    rows, cols = np.nonzero(np.flipud(known))
    r0, r1 = max(rows.min() - MARGIN_CELLS, 0), rows.max() + MARGIN_CELLS
    c0, c1 = max(cols.min() - MARGIN_CELLS, 0), cols.max() + MARGIN_CELLS
    scale = max(1, round(600 / max(r1 - r0, c1 - c0)))

    def panel(image: np.ndarray, title: str) -> np.ndarray:
        crop = cv2.resize(image[r0:r1, c0:c1], None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
        head = np.full((22, crop.shape[1], 3), 255, dtype=np.uint8)
        cv2.putText(head, title, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
        return np.vstack([head, crop])

    grey = [cv2.cvtColor(m.to_image(), cv2.COLOR_GRAY2BGR) for m in (source, run_on_source)]
    overlay = np.full_like(grey[0], 255)
    src_occ, run_occ = np.flipud(source.occupied), np.flipud(run_on_source.occupied)
    overlay[src_occ] = SOURCE_ONLY_BGR
    overlay[run_occ] = RUN_ONLY_BGR
    overlay[src_occ & run_occ] = (0, 0, 0)
    gap = np.full((grey[0][r0:r1].shape[0] * scale + 22, 6, 3), 255, dtype=np.uint8)
    panels = [panel(grey[0], "source map"), gap, panel(grey[1], "simulated run"), gap, panel(overlay, "overlay")]
    picture = np.hstack(panels)
    _scale_bar(picture, scale / source.resolution_m)
    band = np.full((24, picture.shape[1], 3), 255, dtype=np.uint8)
    cv2.putText(band, caption, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    legend = [
        ("overlay: walls of the source map only", SOURCE_ONLY_BGR),
        ("overlay: walls of the simulated run only", RUN_ONLY_BGR),
        ("overlay: walls in both", (0, 0, 0)),
    ]
    ok, png = cv2.imencode(".png", np.vstack([picture, band, _legend(picture.shape[1], legend, swatch=True)]))
    assert ok
    return png.tobytes()
