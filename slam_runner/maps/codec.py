"""Maps in transit: a map_saver PGM, zlib-compressed and base64-encoded (a 400×400 map becomes a few kB)."""

from __future__ import annotations

import base64
import zlib

from slam_runner.maps.files import decode_pgm, encode_pgm, grid_from_image
from slam_runner.maps.occupancy import OccupancyMap

ZLIB_LEVEL = 6
"""zlib's default: a room's map in 1 kB in 0.7 ms; level 9 saves a sixth of the bytes at four times the time
(a tenth of a replay)."""


def zlib_from_map(occupancy: OccupancyMap) -> str:
    return zlib_from_pgm(encode_pgm(occupancy.to_image(), occupancy.resolution_m))


def zlib_from_pgm(pgm: bytes) -> str:
    """A PGM file's own bytes in transit (a map written by another program keeps its header as it was)."""
    return base64.b64encode(zlib.compress(pgm, ZLIB_LEVEL)).decode("ascii")


MAX_PGM_BYTES = 4096 * 4096 + 64
"""The largest map a run may bring back: 4,096 cells a side (205 m at 5 cm; a world spans at most 100 m) and
its header. A map is decompressed only up to this, so a forged outcome's small zlib bomb never inflates."""


class MapRefused(ValueError):
    """A map in transit that is not one: not base64 zlib, or larger than MAX_PGM_BYTES once inflated."""


def pgm_from_zlib(encoded: str, limit: int = MAX_PGM_BYTES) -> bytes:
    """The PGM's bytes, inflated at most to `limit` (MapRefused beyond it, before any more is allocated)."""
    try:
        inflater = zlib.decompressobj()
        pgm = inflater.decompress(base64.b64decode(encoded, validate=True), limit + 1)
    except (ValueError, zlib.error) as exc:
        raise MapRefused(f"the map is not base64 zlib ({exc})") from None
    if len(pgm) > limit or inflater.unconsumed_tail:
        raise MapRefused(f"the map inflates beyond {limit:,} bytes")
    return pgm


def occupancy_from_zlib(
    encoded: str, resolution_m: float = 0.05, origin_m: tuple[float, float, float] | None = None
) -> OccupancyMap:
    """The map back; without an origin, the canvas is taken as centred on the map frame (RTAB-Map's rule)."""
    image = decode_pgm(pgm_from_zlib(encoded))
    if origin_m is None:
        height, width = image.shape
        origin_m = (-width * resolution_m / 2, -height * resolution_m / 2, 0.0)
    return OccupancyMap(grid_from_image(image), resolution_m, origin_m)
