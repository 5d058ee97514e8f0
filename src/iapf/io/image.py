"""Plain images as maps (PNG, PGM, JPEG, BMP): dark pixels are obstacles.

The image carries no metadata, so the caller gives the resolution and the origin (the world
position of the lower-left corner). Row 0 of the image is the top of the map. The gray level of
a pixel is the one ROS map_server sees (:mod:`iapf.io.pixels`: the Rec. 601 luma of a colour
pixel, 16-bit and floating-point samples scaled by their depth); alpha is ignored.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from ..checks import as_path, is_real
from ..errors import MapError
from ..world.grid import OccupancyGrid, grid_from_file
from .pixels import read_gray
from .reading import not_a_regular_file

__all__ = ["read_image_map", "IMAGE_SUFFIXES"]

IMAGE_SUFFIXES = (".png", ".pgm", ".jpg", ".jpeg", ".bmp")


def _check_options(
    path: Path, resolution: float, origin: Sequence[float], threshold: float
) -> tuple[float, float]:
    if not is_real(resolution) or not math.isfinite(resolution) or resolution <= 0:
        raise MapError(f"{path}: resolution must be a number > 0, got {resolution!r}")
    try:
        ox, oy = (float(v) for v in origin)
    except (TypeError, ValueError):
        raise MapError(f"{path}: origin must be (x, y), got {origin!r}") from None
    if not (math.isfinite(ox) and math.isfinite(oy)):
        raise MapError(f"{path}: origin must be finite, got {tuple(origin)}")
    if not is_real(threshold) or not 0.0 < threshold < 1.0:
        raise MapError(f"{path}: threshold must lie in (0, 1), got {threshold!r}")
    return (ox, oy)


def read_image_map(
    path: str | Path,
    *,
    resolution: float,
    origin: Sequence[float] = (0.0, 0.0),
    threshold: float = 0.5,
) -> OccupancyGrid:
    """Read an image as an occupancy grid: ``gray / 255 < threshold`` is an obstacle.

    Parameters
    ----------
    path : path
        A PNG, PGM, JPEG or BMP file (anything Pillow reads).
    resolution : float
        Metres per pixel, > 0.
    origin : (float, float)
        World position of the lower-left corner of the image, metres.
    threshold : float
        In (0, 1); pixels darker than it are blocked.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "m.pgm")
    >>> _ = open(f, "wb").write(b"P5 3 2 255 " + bytes([0, 255, 255, 200, 100, 127]))
    >>> g = read_image_map(f, resolution=0.5, origin=(1.0, -1.0))
    >>> g.occupied.astype(int).tolist(), g.bounds
    ([[1, 0, 0], [0, 1, 1]], (1.0, -1.0, 2.5, 0.0))
    """
    path = as_path("path", path)
    xy = _check_options(path, resolution, origin, threshold)
    problem = not_a_regular_file(path)
    if problem is not None:
        raise MapError(f"{path}: image file {problem}")
    gray, _alpha = read_gray(path)
    occupied = gray / 255.0 < threshold
    return grid_from_file(path, occupied, float(resolution), xy)
