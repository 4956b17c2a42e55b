"""The thesis's map-quality objectives (sections 5.5 and 6.2.2), all minimised, plus coverage.

Every metric is computed on the map_saver rendering of the grid (0 occupied, 254 free, 205 unknown), so a
map read from any file and a map built in memory are measured alike.

- n_c: Harris corners. `cv2.cornerHarris` on the image as float32 with blockSize=2, ksize=3, k=0.04; a pixel
  responds when its response exceeds 0.01 × the image's maximum response; n_c is the number of 8-connected
  regions of responding pixels (one corner region per corner, not its pixels). free/unknown borders respond
  too, so n_c also measures frontier raggedness. An image with no positive response has 0 corners.
- n_e: contours. `cv2.findContours` on the binary occupied mask with RETR_LIST (every outer border and every
  hole border counts once) and CHAIN_APPROX_SIMPLE.
- eta: the thesis's η (§6.2.2) is not a property of the saved map: it is the mean over the local maps added to
  the global map of occupied / total cells, read from rtabmap_ros's logs. A run computes it from its local
  grids (slam_runner.maps.grid.local_map_eta; the real RTAB-Map bridge from RTAB-Map's own local grids).
- eta_canvas: occupied cells / all cells of the saved grid (thesis Eq. 5.4 read literally: the denominator is
  the whole canvas, so it depends on the canvas size). eta_known divides by known (free + occupied) cells.
- coverage_m2: the known area. An empty or aborted map has no corners, no contours and eta = 0 — the proxies
  alone would call it perfect; coverage shows it for what it is.
"""

from __future__ import annotations

import cv2
import numpy as np
from pydantic import BaseModel, ConfigDict

from slam_runner.maps.occupancy import PGM_UNKNOWN, OccupancyMap

HARRIS_BLOCK_SIZE = 2
HARRIS_KSIZE = 3
HARRIS_K = 0.04
HARRIS_RELATIVE_THRESHOLD = 0.01

OBJECTIVES = ("n_c", "n_e", "eta", "eta_canvas")
MAP_OBJECTIVES = ("n_c", "n_e", "eta_canvas")
"""What any saved map yields; `eta` needs the run's local maps."""


class MapMetrics(BaseModel):
    """The thesis objectives of one map and the cell counts behind them."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    n_c: int
    n_e: int
    eta_canvas: float
    eta_known: float
    coverage_m2: float
    occupied_cells: int
    free_cells: int
    unknown_cells: int
    width: int
    height: int
    resolution_m: float

    def objectives(self) -> dict[str, float]:
        """The objectives the map alone gives (a run adds `eta` from its local maps)."""
        return {"n_c": float(self.n_c), "n_e": float(self.n_e), "eta_canvas": self.eta_canvas}


HARRIS_REACH_PX = 4
"""How far a pixel's value reaches into Harris responses (ksize 3 Sobel, then a 2 × 2 block), with a margin."""


def corner_count(image: np.ndarray) -> int:
    """n_c: the number of Harris corner regions in a greyscale map image.

    Computed on the window around the pixels that are not unknown: a constant region has an exact zero response
    (integer-valued derivatives, no rounding), so the cells beyond the window add nothing, and a saved map is
    mostly unknown canvas (a 20 m × 20 m canvas for a room's 8 m)."""
    image = image[_window(image != PGM_UNKNOWN, HARRIS_REACH_PX)]
    response = cv2.cornerHarris(image.astype(np.float32), HARRIS_BLOCK_SIZE, HARRIS_KSIZE, HARRIS_K)
    peak = float(response.max())
    if peak <= 0:
        return 0
    mask = (response > HARRIS_RELATIVE_THRESHOLD * peak).astype(np.uint8)
    regions, _ = cv2.connectedComponents(mask, connectivity=8)
    return regions - 1  # label 0 is the background


def _window(mask: np.ndarray, margin_px: int) -> tuple[slice, slice]:
    """The bounding box of `mask`'s true pixels widened by `margin_px` (clipped to the image); the whole image if
    none is true (its response is then zero everywhere)."""
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if rows.size == 0:
        return slice(None), slice(None)
    return (
        slice(max(rows[0] - margin_px, 0), rows[-1] + 1 + margin_px),
        slice(max(cols[0] - margin_px, 0), cols[-1] + 1 + margin_px),
    )


def contour_count(occupied: np.ndarray) -> int:
    """n_e: the number of contours (outer and hole borders) of a boolean occupied mask."""
    contours, _ = cv2.findContours(occupied.astype(np.uint8), cv2.RETR_LIST, cv2.CHAIN_APPROX_SIMPLE)
    return len(contours)


def map_metrics(occupancy: OccupancyMap) -> MapMetrics:
    occupied = occupancy.occupied
    free = occupancy.free
    n_occupied, n_free = int(occupied.sum()), int(free.sum())
    total = occupancy.grid.size
    known = n_occupied + n_free
    return MapMetrics(
        n_c=corner_count(occupancy.to_image()),
        n_e=contour_count(occupied),
        eta_canvas=n_occupied / total,
        eta_known=n_occupied / known if known else 0.0,
        coverage_m2=known * occupancy.resolution_m**2,
        occupied_cells=n_occupied,
        free_cells=n_free,
        unknown_cells=total - known,
        width=occupancy.grid.shape[1],
        height=occupancy.grid.shape[0],
        resolution_m=occupancy.resolution_m,
    )
