"""One entry point for every map file format, chosen by the file's suffix."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from ..checks import as_path
from ..errors import MapError
from ..world.grid import OccupancyGrid, grid_from_file
from .image import IMAGE_SUFFIXES, read_image_map
from .movingai import read_map
from .ros import read_ros_map

__all__ = ["read_any_map", "MAP_SUFFIXES", "ROS_SUFFIXES", "MOVINGAI_SUFFIXES"]

ROS_SUFFIXES = (".yaml", ".yml")
MOVINGAI_SUFFIXES = (".map",)
MAP_SUFFIXES = ROS_SUFFIXES + MOVINGAI_SUFFIXES + IMAGE_SUFFIXES


def read_any_map(
    path: str | Path,
    *,
    resolution: float | None = None,
    origin: Sequence[float] | None = None,
    unknown: str = "occupied",
) -> OccupancyGrid:
    """Read a map file of any supported format, chosen by its suffix (case-insensitive).

    * ``.yaml`` / ``.yml``: ROS map_server map (:func:`iapf.io.ros.read_ros_map`); resolution
      and origin come from the file and must not be given; ``unknown`` applies.
    * ``.map``: MovingAI grid (:func:`iapf.io.movingai.read_map`); resolution defaults to 1.0,
      origin to (0, 0).
    * ``.png``, ``.pgm``, ``.jpg``, ``.jpeg``, ``.bmp``: plain image
      (:func:`iapf.io.image.read_image_map`); resolution is required, origin defaults to (0, 0).

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "t.map")
    >>> _ = open(f, "w").write("type octile\\nheight 1\\nwidth 2\\nmap\\n.@\\n")
    >>> g = read_any_map(f, resolution=0.5, origin=(2.0, 3.0))
    >>> g.occupied.astype(int).tolist(), g.origin
    ([[0, 1]], (2.0, 3.0))
    >>> read_any_map("floor.tif")
    Traceback (most recent call last):
    ...
    iapf.errors.MapError: floor.tif: unsupported map file suffix '.tif'; ...
    """
    path = as_path("path", path)
    suffix = path.suffix.lower()
    if suffix in ROS_SUFFIXES:
        for name, value in (("resolution", resolution), ("origin", origin)):
            if value is not None:
                raise MapError(f"{path}: a ROS map YAML sets its own {name}; do not pass {name}")
        return read_ros_map(path, unknown=unknown)
    if suffix in MOVINGAI_SUFFIXES:
        grid = read_map(path, resolution=1.0 if resolution is None else resolution)
        if origin is None:
            return grid
        return grid_from_file(path, grid.occupied, grid.resolution, _pair(path, origin))
    if suffix in IMAGE_SUFFIXES:
        if resolution is None:
            raise MapError(f"{path}: an image map needs a resolution (metres per pixel)")
        return read_image_map(path, resolution=resolution, origin=origin or (0.0, 0.0))
    raise MapError(
        f"{path}: unsupported map file suffix {suffix!r}; expected one of {list(MAP_SUFFIXES)}"
    )


def _pair(path: Path, origin: Sequence[float]) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in origin)
    except (TypeError, ValueError):
        raise MapError(f"{path}: origin must be (x, y), got {origin!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise MapError(f"{path}: origin must be finite, got {(x, y)}")
    return (x, y)
