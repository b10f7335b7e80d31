"""Occupancy grids in the ROS ``map_server`` format (YAML + PGM/PNG), load and save.

Cells are indexed ``[iy, ix]`` with ``iy`` growing with ``y`` (row 0 is the bottom of
the map, unlike the image, whose first row is the top). Values follow
``nav_msgs/OccupancyGrid``: ``-1`` unknown, ``0`` free, ``100`` occupied.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numba
import numpy as np
import yaml
from numpy.typing import NDArray
from PIL import Image, UnidentifiedImageError
from scipy import ndimage

from attendant.errors import InputFileError, quote, shorten, shorten_path
from attendant.types import FloatArray, Pose2D
from attendant.validation import Range
from attendant.yaml_input import named_file, read_yaml

UNKNOWN = -1
FREE = 0
OCCUPIED = 100

MAX_MAP_PIXELS = 25_000_000
"""The largest map image loaded (pixels: 25 megapixels, e.g. 5000 x 5000); checked on the header, before decoding."""
RESOLUTION_M = Range(0.001, 10.0, "m")
"""A map's ``resolution`` (m per cell)."""
ORIGIN_M = Range(-1e6, 1e6, "m")
"""The x and y of a map's ``origin`` (m)."""
ORIGIN_YAW_RAD = Range(-2.0 * math.pi, 2.0 * math.pi, "rad")
"""The yaw of a map's ``origin`` (rad), which must moreover be 0."""
THRESHOLD = Range(0.0, 1.0)
"""A map's ``occupied_thresh`` and ``free_thresh``."""
MODES = ("trinary", "scale", "raw")
"""The ``mode`` values of a map (``scale`` and ``raw`` are read as ``trinary``)."""
MAP_KEYS = {"image", "mode", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"}
"""The fields of a ``map_server`` YAML file."""


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """A 2D occupancy grid.

    Attributes:
        data: ``int8`` array ``(H, W)`` of ``-1`` / ``0`` / ``100``, indexed ``[iy, ix]``.
        resolution_m: cell edge length (m).
        origin: pose of the lower-left corner of cell ``[0, 0]`` in the map frame
            (yaw must be 0).
        frame_id: name of the map frame.
    """

    data: NDArray[np.int8]
    resolution_m: float
    origin: Pose2D = field(default_factory=lambda: Pose2D(0.0, 0.0, 0.0))
    frame_id: str = "map"

    def __post_init__(self) -> None:
        if self.data.ndim != 2 or self.data.size == 0:
            raise ValueError(f"grid data must be a non-empty 2D array, got shape {self.data.shape}")
        if not (self.resolution_m > 0 and math.isfinite(self.resolution_m)):
            raise ValueError(f"resolution_m must be positive, got {self.resolution_m}")
        if abs(self.origin.yaw_rad) > 1e-9:
            raise ValueError("rotated map origins are not supported (origin yaw must be 0)")

    @property
    def height(self) -> int:
        """Number of rows ``H`` (cells along y)."""
        return int(self.data.shape[0])

    @property
    def width(self) -> int:
        """Number of columns ``W`` (cells along x)."""
        return int(self.data.shape[1])

    @property
    def extent_m(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of the grid in the map frame (m)."""
        x0, y0 = self.origin.x_m, self.origin.y_m
        return (x0, x0 + self.width * self.resolution_m, y0, y0 + self.height * self.resolution_m)

    @cached_property
    def occupied(self) -> NDArray[np.bool_]:
        """Boolean ``(H, W)``: cells marked occupied."""
        return np.asarray(self.data == OCCUPIED)

    @cached_property
    def blocked(self) -> NDArray[np.bool_]:
        """Boolean ``(H, W)``: cells not known to be free (occupied or unknown)."""
        return np.asarray(self.data != FREE)

    @cached_property
    def distance_m(self) -> FloatArray:
        """Distance (m) from each cell centre to the nearest blocked cell, ``(H, W)``.

        Zero on blocked cells; computed once (Euclidean distance transform).
        """
        if not self.blocked.any():
            return np.full(self.data.shape, np.inf)
        return np.asarray(ndimage.distance_transform_edt(~self.blocked) * self.resolution_m, dtype=np.float64)

    def world_to_cell(self, xy_m: FloatArray) -> NDArray[np.int64]:
        """Cell indices ``(N, 2)`` as ``[ix, iy]`` of map-frame points ``(N, 2)`` (may be outside)."""
        pts = np.asarray(xy_m, dtype=np.float64).reshape(-1, 2)
        ix = np.floor((pts[:, 0] - self.origin.x_m) / self.resolution_m).astype(np.int64)
        iy = np.floor((pts[:, 1] - self.origin.y_m) / self.resolution_m).astype(np.int64)
        return np.stack([ix, iy], axis=1)

    def cell_to_world(self, cells: NDArray[np.int64]) -> FloatArray:
        """Map-frame centres ``(N, 2)`` of cells ``(N, 2)`` given as ``[ix, iy]``."""
        c = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
        return np.stack(
            [
                self.origin.x_m + (c[:, 0] + 0.5) * self.resolution_m,
                self.origin.y_m + (c[:, 1] + 0.5) * self.resolution_m,
            ],
            axis=1,
        )

    def inside(self, xy_m: FloatArray) -> NDArray[np.bool_]:
        """Whether each point ``(N, 2)`` lies on the grid."""
        c = self.world_to_cell(xy_m)
        return np.asarray((c[:, 0] >= 0) & (c[:, 0] < self.width) & (c[:, 1] >= 0) & (c[:, 1] < self.height))

    def is_free(self, xy_m: FloatArray) -> NDArray[np.bool_]:
        """Whether each point ``(N, 2)`` lies on a free cell (off-grid points are not free)."""
        c = self.world_to_cell(xy_m)
        ok = self.inside(xy_m)
        out = np.zeros(c.shape[0], dtype=bool)
        out[ok] = self.data[c[ok, 1], c[ok, 0]] == FREE
        return out

    def clearance_m(self, xy_m: FloatArray) -> FloatArray:
        """Distance (m) to the nearest blocked cell at each point ``(N, 2)``; 0 off the grid."""
        pts = np.ascontiguousarray(xy_m, dtype=np.float64).reshape(-1, 2)
        return _cell_values(self.distance_m, self.origin.x_m, self.origin.y_m, self.resolution_m, pts)

    def with_occupied(self, mask: NDArray[np.bool_]) -> OccupancyGrid:
        """A copy with the cells of ``mask`` ``(H, W)`` also marked occupied."""
        data = self.data.copy()
        data[mask] = OCCUPIED
        return OccupancyGrid(data, self.resolution_m, self.origin, self.frame_id)


@numba.njit(cache=True)
def _cell_values(values: FloatArray, x0_m: float, y0_m: float, resolution_m: float, pts: FloatArray) -> FloatArray:
    """``values[iy, ix]`` ``(H, W)`` at the cell of each point ``(N, 2)``; 0 off the grid: ``(N,)``."""
    h, w = values.shape
    out = np.zeros(pts.shape[0])
    for i in range(pts.shape[0]):
        # floats until the test: a nan coordinate fails it (off the grid) before any cast to int
        fx, fy = np.floor((pts[i, 0] - x0_m) / resolution_m), np.floor((pts[i, 1] - y0_m) / resolution_m)
        if 0.0 <= fx < w and 0.0 <= fy < h:
            out[i] = values[int(fy), int(fx)]
    return out


def _require(doc: dict[str, Any], key: str, path: Path) -> Any:
    if key not in doc:
        raise InputFileError(path, "missing required field", key)
    return doc[key]


def _number(value: Any, allowed: Range, key: str, path: Path) -> float:
    try:
        return allowed.read(value)
    except ValueError as exc:
        raise InputFileError(path, str(exc), key) from None


def _negate(doc: dict[str, Any], path: Path) -> bool:
    value = doc.get("negate", 0)
    if value not in (0, 1) or isinstance(value, float):  # False == 0 and True == 1 are accepted too
        raise InputFileError(path, f"expected 0 or 1 (or false or true), got {quote(value)}", "negate")
    return bool(value)


def _read_pixels(path: Path, image_path: Path) -> NDArray[np.float64]:
    """The image's grey levels ``(H, W)`` (0-255), refused before decoding if over :data:`MAX_MAP_PIXELS`."""
    shown = shorten_path(image_path)
    try:
        with warnings.catch_warnings():
            # Pillow warns of (and past twice its own limit refuses) huge images at open; ours is lower
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            with Image.open(image_path) as img:
                width, height = img.size
                if width * height > MAX_MAP_PIXELS:
                    raise InputFileError(
                        path,
                        f"image {shown} is {width} x {height} pixels, over the limit of 25 megapixels",
                        "image",
                    )
                return np.asarray(img.convert("L"), dtype=np.float64)
    except FileNotFoundError:
        raise InputFileError(path, f"image {shown} does not exist", "image") from None
    except Image.DecompressionBombError:
        raise InputFileError(path, f"image {shown} is over the limit of 25 megapixels", "image") from None
    except (OSError, ValueError, SyntaxError, UnidentifiedImageError) as exc:
        reason = shorten(" ".join(str(exc).split()))
        raise InputFileError(path, f"image {shown} is not a readable image: {reason}", "image") from None


def load_map(yaml_path: str | Path) -> OccupancyGrid:
    """Load a ``map_server`` map (YAML metadata and its image).

    Supports ``mode: trinary`` (the default) and ``scale``/``raw`` as trinary
    thresholds; ``negate`` is honoured. Raises :class:`InputFileError` naming the
    file and field for every problem, among them the limits of every YAML input
    (:mod:`attendant.yaml_input`), an unknown field, a number outside its range
    (:data:`RESOLUTION_M`, :data:`ORIGIN_M`, :data:`THRESHOLD`) and an image over
    :data:`MAX_MAP_PIXELS`.
    """
    path = Path(yaml_path)
    try:
        doc = read_yaml(path, "map")
    except FileNotFoundError:
        raise InputFileError(path, "map file does not exist") from None
    if not isinstance(doc, dict):
        raise InputFileError(path, "map YAML must be a mapping")
    unknown = sorted(set(doc) - MAP_KEYS)
    if unknown:
        raise InputFileError(path, f"unknown field (allowed: {', '.join(sorted(MAP_KEYS))})", unknown[0])
    image_name = _require(doc, "image", path)
    if not isinstance(image_name, str) or not image_name:
        raise InputFileError(path, f"expected a file name, got {quote(image_name)}", "image")
    try:
        image_path = named_file(path.parent, image_name)
    except ValueError as exc:
        raise InputFileError(path, str(exc), "image") from None
    mode = doc.get("mode", "trinary")
    if mode not in MODES:
        raise InputFileError(path, f"expected one of {', '.join(MODES)}, got {quote(mode)}", "mode")
    resolution = _number(_require(doc, "resolution", path), RESOLUTION_M, "resolution", path)
    origin = _require(doc, "origin", path)
    if not isinstance(origin, list) or len(origin) != 3:
        raise InputFileError(path, f"expected [x, y, yaw], got {quote(origin)}", "origin")
    ox, oy = (_number(v, ORIGIN_M, "origin", path) for v in origin[:2])
    if abs(_number(origin[2], ORIGIN_YAW_RAD, "origin", path)) > 1e-9:
        raise InputFileError(path, "rotated origins are not supported (yaw must be 0)", "origin")
    negate = _negate(doc, path)
    occ_t = _number(doc.get("occupied_thresh", 0.65), THRESHOLD, "occupied_thresh", path)
    free_t = _number(doc.get("free_thresh", 0.196), THRESHOLD, "free_thresh", path)
    if not free_t < occ_t:
        raise InputFileError(path, "need 0 <= free_thresh < occupied_thresh <= 1", "free_thresh")
    pixels = _read_pixels(path, image_path)  # Pillow reads no image of zero pixels
    p = pixels / 255.0 if negate else (255.0 - pixels) / 255.0
    data = np.full(pixels.shape, UNKNOWN, dtype=np.int8)
    data[p > occ_t] = OCCUPIED
    data[p < free_t] = FREE
    return OccupancyGrid(np.ascontiguousarray(data[::-1]), resolution, Pose2D(ox, oy, 0.0))


def save_map(grid: OccupancyGrid, yaml_path: str | Path) -> Path:
    """Write ``grid`` as ``<name>.yaml`` + ``<name>.pgm`` (trinary, ``negate: 0``); return the YAML path."""
    path = Path(yaml_path)
    pgm = path.with_suffix(".pgm")
    pixels = np.full(grid.data.shape, 205, dtype=np.uint8)
    pixels[grid.data == FREE] = 254
    pixels[grid.data == OCCUPIED] = 0
    Image.fromarray(np.ascontiguousarray(pixels[::-1])).save(pgm)
    meta = {
        "image": pgm.name,
        "mode": "trinary",
        "resolution": float(grid.resolution_m),
        "origin": [float(grid.origin.x_m), float(grid.origin.y_m), 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.1,
    }
    path.write_text(yaml.safe_dump(meta, sort_keys=False))
    return path
