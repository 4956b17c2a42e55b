"""ROS map_server map files: a PGM (or other image) and its YAML, read and written the way ROS does.

Reading follows map_server's image_loader: a pixel's occupancy p = (255 − grey) / 255 (grey / 255 with
`negate: 1`); p > occupied_thresh → 100, p < free_thresh → 0, otherwise −1 (`mode: trinary`, the default),
1 + 98·(p − free_thresh)/(occupied_thresh − free_thresh) (`mode: scale`), or the grey value itself (`mode: raw`,
stored in an int8 as map_server does: 255 is −1, unknown).
Writing follows map_saver: 0 occupied, 254 free, 205 unknown, with a YAML beside it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import yaml

from slam_runner.maps.occupancy import OCCUPIED, UNKNOWN, OccupancyMap

MAP_SAVER_OCCUPIED_THRESH = 0.65
MAP_SAVER_FREE_THRESH = 0.196


class MapFileError(ValueError):
    """A map file that cannot be read; the message names the file and the problem."""

    def __init__(self, path: Path | str, problem: str) -> None:
        super().__init__(f"{path}: {problem}")
        self.path = Path(path)
        self.problem = problem


# --- PGM ------------------------------------------------------------------------------------------------


def _pgm_header(data: bytes, path: Path) -> tuple[str, int, int, int, int]:
    """(magic, width, height, maxval, offset of the pixel data), skipping '#' comments."""
    tokens: list[bytes] = []
    i = 0
    while len(tokens) < 4:
        while i < len(data) and data[i : i + 1].isspace():
            i += 1
        if i >= len(data):
            raise MapFileError(path, "truncated PGM header")
        if data[i : i + 1] == b"#":
            end = data.find(b"\n", i)
            i = len(data) if end < 0 else end + 1
            continue
        start = i
        while i < len(data) and not data[i : i + 1].isspace() and data[i : i + 1] != b"#":
            i += 1
        tokens.append(data[start:i])
    magic = tokens[0].decode("ascii", "replace")
    if magic not in ("P2", "P5"):
        raise MapFileError(path, f"not a greyscale PGM (magic {magic!r}, expected P5 or P2)")
    try:
        width, height, maxval = (int(t) for t in tokens[1:])
    except ValueError:
        raise MapFileError(path, "PGM header has non-numeric width, height or maxval") from None
    if width <= 0 or height <= 0 or not 0 < maxval < 65536:
        raise MapFileError(path, f"PGM header out of range: {width}x{height}, maxval {maxval}")
    return magic, width, height, maxval, i + 1  # one whitespace byte ends the header


def decode_pgm(data: bytes, path: Path | str = "<bytes>") -> np.ndarray:
    """A PGM (P5 binary or P2 ASCII, 8 or 16 bit) as a uint8 image scaled to 0..255, row 0 at the top."""
    path = Path(path)
    magic, width, height, maxval, offset = _pgm_header(data, path)
    count = width * height
    if magic == "P5":
        dtype = np.dtype(">u2") if maxval > 255 else np.dtype("u1")
        expected = count * dtype.itemsize
        if len(data) - offset < expected:
            raise MapFileError(path, f"truncated PGM: {len(data) - offset} of {expected} pixel bytes")
        pixels = np.frombuffer(data, dtype=dtype, count=count, offset=offset).astype(np.float64)
    else:
        try:
            pixels = np.array(data[offset:].split()[:count], dtype=np.float64)
        except ValueError:
            raise MapFileError(path, "P2 PGM holds a non-numeric pixel") from None
        if pixels.size < count:
            raise MapFileError(path, f"truncated PGM: {pixels.size} of {count} pixels")
    if pixels.max(initial=0) > maxval:
        raise MapFileError(path, f"pixel values exceed maxval {maxval}")
    scaled = np.rint(pixels * (255.0 / maxval)).astype(np.uint8)
    return scaled.reshape(height, width)


def encode_pgm(image: np.ndarray, resolution_m: float) -> bytes:
    """A binary P5 PGM of a uint8 image, with map_saver's comment line."""
    if image.dtype != np.uint8 or image.ndim != 2:
        raise ValueError("encode_pgm takes a 2D uint8 image")
    height, width = image.shape
    header = f"P5\n# CREATOR: mogaslam {resolution_m:.3f} m/pix\n{width} {height}\n255\n"
    return header.encode() + image.tobytes()


def _read_image(path: Path) -> np.ndarray:
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise MapFileError(path, f"cannot read map image ({exc.strerror})") from None
    if path.suffix.lower() == ".pgm" or data[:2] in (b"P2", b"P5"):
        return decode_pgm(data, path)
    import cv2  # other image formats (PNG, ...) as map_server's SDL_image would read them

    image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_GRAYSCALE)
    if image is None:
        raise MapFileError(path, "not a readable image")
    return image


# --- YAML + image ---------------------------------------------------------------------------------------


def grid_from_image(
    image: np.ndarray,
    *,
    negate: bool = False,
    occupied_thresh: float = MAP_SAVER_OCCUPIED_THRESH,
    free_thresh: float = MAP_SAVER_FREE_THRESH,
    mode: str = "trinary",
) -> np.ndarray:
    """map_server's conversion of a greyscale image (row 0 at the top) to grid values (row 0 at the bottom)."""
    grey = image.astype(np.float64)
    if negate:
        grey = 255.0 - grey
    if mode == "raw":
        # map_server stores the grey in an int8: 255 (and every grey over 127) wraps negative, 255 to −1, unknown
        return np.ascontiguousarray(np.flipud(grey)).astype(np.uint8).view(np.int8)
    p = (255.0 - grey) / 255.0
    grid = np.full(image.shape, UNKNOWN, dtype=np.int8)
    if mode == "scale":
        between = (p <= occupied_thresh) & (p >= free_thresh)
        ratio = (p - free_thresh) / max(occupied_thresh - free_thresh, 1e-12)
        grid[between] = (1 + 98 * ratio[between]).astype(np.int8)
    elif mode != "trinary":
        raise ValueError(f"unknown map mode {mode!r}; expected trinary, scale or raw")
    grid[p > occupied_thresh] = OCCUPIED
    grid[p < free_thresh] = 0
    return np.flipud(grid)


def _field(meta: dict[str, Any], name: str, kind: type, path: Path, default: Any = None) -> Any:
    if name not in meta:
        if default is None:
            raise MapFileError(path, f"missing required field {name!r}")
        return default
    try:
        return kind(meta[name])
    except (TypeError, ValueError):
        raise MapFileError(path, f"field {name!r} has an invalid value {meta[name]!r}") from None


def _image_path(yaml_path: Path, image_field: str) -> Path:
    """The image a YAML names. Real YAMLs often carry an absolute path from the machine that saved them, and
    map pairs get renamed together, so a missing image falls back to the same file name beside the YAML, then
    to the YAML's own stem with the image's extension (map_saver writes `stem.pgm` beside `stem.yaml`)."""
    image = Path(image_field)
    tried = [image if image.is_absolute() else yaml_path.parent / image]
    tried += [yaml_path.parent / image.name, yaml_path.with_suffix(image.suffix or ".pgm")]
    for candidate in dict.fromkeys(tried):
        if candidate.is_file():
            return candidate
    listed = ", ".join(map(str, dict.fromkeys(tried)))
    raise MapFileError(yaml_path, f"image {image_field!r} not found (tried {listed})")


def read_map_yaml(path: Path | str) -> OccupancyMap:
    path = Path(path)
    try:
        meta = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise MapFileError(path, f"cannot read ({exc.strerror})") from None
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise MapFileError(path, f"not valid YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(meta, dict):
        raise MapFileError(path, "not a map_server YAML (expected a mapping with image, resolution, origin)")
    image_path = _image_path(path, _field(meta, "image", str, path))
    resolution = _field(meta, "resolution", float, path)
    origin = meta.get("origin")
    if not (isinstance(origin, list) and len(origin) == 3 and all(isinstance(v, int | float) for v in origin)):
        raise MapFileError(path, f"field 'origin' must be [x, y, yaw], got {origin!r}")
    if not resolution > 0:
        raise MapFileError(path, f"field 'resolution' must be positive, got {resolution}")
    grid = grid_from_image(
        _read_image(image_path),
        negate=bool(_field(meta, "negate", int, path, 0)),
        occupied_thresh=_field(meta, "occupied_thresh", float, path, MAP_SAVER_OCCUPIED_THRESH),
        free_thresh=_field(meta, "free_thresh", float, path, MAP_SAVER_FREE_THRESH),
        mode=_field(meta, "mode", str, path, "trinary"),
    )
    x, y, yaw = (float(v) for v in origin)
    return OccupancyMap(grid=grid, resolution_m=resolution, origin_m=(x, y, yaw))


def read_map(path: Path | str, *, resolution_m: float = 0.05) -> OccupancyMap:
    """A map from a map_server YAML, or from a bare image with map_saver's thresholds at `resolution_m`."""
    path = Path(path)
    if path.suffix.lower() in (".yaml", ".yml"):
        return read_map_yaml(path)
    _refuse_colour_picture(path)
    return OccupancyMap(grid=grid_from_image(_read_image(path)), resolution_m=resolution_m)


def _refuse_colour_picture(path: Path) -> None:
    """A bare colour image is a picture of a map (a run's annotated map.png: paths, closures), not a map: its
    grey levels would be read as occupancy. map_server's maps are grey."""
    data = path.read_bytes() if path.is_file() else b""
    if not data.startswith(b"\x89PNG") and not data.startswith(b"\xff\xd8"):
        return
    import cv2

    image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    if image is not None and not (
        np.array_equal(image[..., 0], image[..., 1]) and np.array_equal(image[..., 1], image[..., 2])
    ):
        raise MapFileError(
            path, "a colour picture (e.g. a run's annotated map.png), not a map: use map.yaml or map.pgm"
        )


RTABMAP_G2_VALUES = {"occupied": 0, "unknown": 89, "free": 178}
"""`rtabmap-reprocess -g2` writes its grid with these grey values and no YAML."""


def read_rtabmap_g2_pgm(path: Path | str, resolution_m: float) -> OccupancyMap:
    """The `[output]_map.pgm` of `rtabmap-reprocess -g2`: cell classes from the raw values (0 occupied,
    178 free, 89 unknown). map_server's thresholds would misread 89 as occupied (p = 0.651 > 0.65). Its first
    row is the map's lowest y: RTAB-Map writes its grid's rows as they are, not flipped as map_saver does."""
    path = Path(path)
    image = _read_image(path)
    values = set(np.unique(image).tolist())
    foreign = sorted(values - set(RTABMAP_G2_VALUES.values()))
    if foreign:
        raise MapFileError(path, f"not an rtabmap -g2 map: grey values {foreign[:5]} besides 0, 89, 178")
    grid = np.full(image.shape, UNKNOWN, dtype=np.int8)
    grid[image == RTABMAP_G2_VALUES["free"]] = 0
    grid[image == RTABMAP_G2_VALUES["occupied"]] = OCCUPIED
    return OccupancyMap(grid=grid, resolution_m=resolution_m)


def map_yaml(occupancy: OccupancyMap, image_name: str) -> str:
    """The YAML map_saver writes beside its PGM."""
    x, y, yaw = occupancy.origin_m
    return (
        f"image: {image_name}\nresolution: {occupancy.resolution_m:.6f}\n"
        f"origin: [{x:.6f}, {y:.6f}, {yaw:.6f}]\nnegate: 0\n"
        f"occupied_thresh: {MAP_SAVER_OCCUPIED_THRESH}\nfree_thresh: {MAP_SAVER_FREE_THRESH}\n\n"
    )


def write_map(occupancy: OccupancyMap, directory: Path | str, stem: str = "map") -> Path:
    """Write `stem`.pgm and `stem`.yaml as map_saver does; returns the YAML's path."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    (directory / f"{stem}.pgm").write_bytes(encode_pgm(occupancy.to_image(), occupancy.resolution_m))
    yaml_path = directory / f"{stem}.yaml"
    yaml_path.write_text(map_yaml(occupancy, f"{stem}.pgm"))
    return yaml_path
