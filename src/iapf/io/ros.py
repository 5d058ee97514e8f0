"""ROS map_server maps: a YAML file of metadata naming an image of the occupancy.

Read as Nav2's ``nav2_map_server`` reads them (``map_io.cpp``, ``loadMapYaml`` and
``loadMapFromFile``, ros-navigation/navigation2 at commit
a3a97043ee93d92fe8d70ec56d183933169beb1c, as in the jazzy and kilted branches): the YAML keys by
:mod:`iapf.io.ros_yaml`, the image's 8-bit gray levels by :mod:`iapf.io.pixels`, then

* ``p = 1 - gray / 255`` when ``negate`` is false, ``p = gray / 255`` when it is true (in
  single precision, as map_server computes it);
* ``trinary``: ``p >= occupied_thresh`` is occupied (100), else ``p <= free_thresh`` is free
  (0), anything else unknown (-1);
* ``scale``: as ``trinary``, but a ``p`` strictly between the thresholds becomes
  ``round((p - free_thresh) / (occupied_thresh - free_thresh) * 100)``;
* in both, a pixel that is not fully opaque (alpha < 255) is unknown;
* ``raw``: the gray level itself when it lies in 0..100, unknown otherwise (``negate`` and
  alpha are not looked at).

Nav2 before jazzy (the humble branch) compared strictly (``p > occupied_thresh``,
``p < free_thresh``), averaged alpha in as a fourth channel in ``trinary`` mode and R, G, B
instead of their luma: the same for the gray, opaque images map_saver writes, whose levels
(0, 205, 254) lie far from the usual thresholds.

An :class:`~iapf.world.grid.OccupancyGrid` is boolean, so each cell value is collapsed: 0 is free,
100 is occupied, and every other value (-1, and the graded 1..99 of ``scale`` and ``raw``) is
*unknown*, which becomes an obstacle unless ``unknown="free"``. The image's first row is the top
of the map and ``origin`` is the lower-left corner, as in :mod:`iapf.world.grid`.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray
from PIL import Image

from ..checks import as_path, require
from ..errors import MapError
from ..world.grid import OccupancyGrid, grid_from_file
from .files import write_bytes
from .pixels import read_gray
from .reading import load_yaml, unrecorded
from .ros_yaml import MODES, RosMapMeta, read_ros_meta

__all__ = [
    "read_ros_map",
    "write_ros_map",
    "ros_cell_values",
    "read_ros_meta",
    "RosMapMeta",
    "MODES",
    "UNKNOWN_POLICIES",
]

UNKNOWN_POLICIES = ("occupied", "free")
IMAGE_FORMATS = ("pgm", "png")
FREE, OCCUPIED, UNKNOWN = 0, 100, -1
# what map_saver writes, and the thresholds it writes beside them
WRITE_OCCUPIED, WRITE_FREE = 0, 254
WRITE_OCCUPIED_THRESH, WRITE_FREE_THRESH = 0.65, 0.196


def read_ros_meta_image(yaml_path: str | Path) -> Path | None:
    """The resolved image a map YAML names, or None when it is no readable map YAML."""
    path = Path(yaml_path)
    if not path.exists():
        return None
    try:
        with unrecorded():  # a look at the map an export replaces: not an input
            doc = load_yaml(path, "map YAML", MapError)
    except MapError:
        return None
    value = doc.get("image") if isinstance(doc, dict) else None
    if not isinstance(value, str) or not value.strip():
        return None
    image = Path(value)
    return (image if image.is_absolute() else path.parent / image).resolve()


def _round_half_away(x: NDArray[np.floating[Any]]) -> NDArray[np.float64]:
    """``std::round`` of non-negative values (NumPy's rint rounds half to even)."""
    wide = x.astype(np.float64)  # exact: every float32 is a float64
    low = np.floor(wide)
    return low + (wide - low >= 0.5)


def ros_cell_values(
    gray: NDArray[Any],
    alpha: NDArray[Any] | None,
    *,
    negate: bool,
    occupied_thresh: float,
    free_thresh: float,
    mode: str = "trinary",
) -> NDArray[np.int8]:
    """The occupancy values map_server publishes for an image: 0, 100, -1 or (scale, raw) 1..99.

    ``gray`` and ``alpha`` are ``(H, W)`` 8-bit levels (see :func:`iapf.io.pixels.read_gray`).
    Rows stay in image order (row 0 on top).

    Examples
    --------
    >>> gray = np.array([[0, 254, 205]], dtype=np.uint8)
    >>> ros_cell_values(gray, None, negate=False, occupied_thresh=0.65, free_thresh=0.196).tolist()
    [[100, 0, -1]]
    """
    levels = np.asarray(gray)
    if mode == "raw":
        inside = (levels >= FREE) & (levels <= OCCUPIED)
        return np.where(inside, levels, UNKNOWN).astype(np.int8)
    if mode not in ("trinary", "scale"):
        raise MapError(f"mode must be one of {list(MODES)}, got {mode!r}")
    # single precision throughout, thresholds too, as map_server's Eigen arrays of float
    occ_t, free_t = np.float32(occupied_thresh), np.float32(free_thresh)
    p = levels.astype(np.float32) / np.float32(255.0)
    if not negate:
        p = np.float32(1.0) - p
    values = np.full(p.shape, UNKNOWN, dtype=np.int8)
    values[p >= occ_t] = OCCUPIED
    values[p <= free_t] = FREE
    if mode == "scale":
        between = (p > free_t) & (p < occ_t)
        scaled = (p - free_t) / np.float32(occupied_thresh - free_thresh) * np.float32(100.0)
        values[between] = _round_half_away(scaled[between]).astype(np.int8)
    if alpha is not None:
        values[np.asarray(alpha) < 255] = UNKNOWN
    return values


def _check_unknown(unknown: str) -> None:
    if unknown not in UNKNOWN_POLICIES:
        raise MapError(f"unknown must be one of {list(UNKNOWN_POLICIES)}, got {unknown!r}")


def read_ros_map(yaml_path: str | Path, *, unknown: str = "occupied") -> OccupancyGrid:
    """Read a ROS map_server map (YAML + image) into an occupancy grid.

    Parameters
    ----------
    yaml_path : path
        The map's YAML file; ``image`` is relative to its folder unless absolute.
    unknown : {"occupied", "free"}
        What cells that are neither free (0) nor occupied (100) become.

    Examples
    --------
    >>> import tempfile, os
    >>> d = tempfile.mkdtemp()
    >>> _ = open(os.path.join(d, "m.pgm"), "wb").write(b"P5 3 1 255 " + bytes([0, 254, 205]))
    >>> _ = open(os.path.join(d, "m.yaml"), "w").write(
    ...     "image: m.pgm\\nresolution: 0.5\\norigin: [-1.0, 2.0, 0.0]\\nnegate: 0\\n"
    ...     "occupied_thresh: 0.65\\nfree_thresh: 0.196\\n")
    >>> g = read_ros_map(os.path.join(d, "m.yaml"))
    >>> g.occupied.astype(int).tolist(), g.origin, g.resolution
    ([[1, 0, 1]], (-1.0, 2.0), 0.5)
    >>> read_ros_map(os.path.join(d, "m.yaml"), unknown="free").occupied.astype(int).tolist()
    [[1, 0, 0]]
    """
    _check_unknown(unknown)
    path = as_path("yaml_path", yaml_path)
    meta = read_ros_meta(path)
    gray, alpha = read_gray(meta.image, context=f"{path}: key 'image': ")
    values = ros_cell_values(
        gray,
        alpha,
        negate=meta.negate,
        occupied_thresh=meta.occupied_thresh,
        free_thresh=meta.free_thresh,
        mode=meta.mode,
    )
    occupied = values == OCCUPIED
    if unknown == "occupied":
        occupied |= values != FREE
    return grid_from_file(yaml_path, occupied, meta.resolution, meta.origin)


# -- writing ------------------------------------------------------------------------------
def _encode_image(occupied: NDArray[np.bool_], image_format: str) -> bytes:
    pixels = np.where(occupied, WRITE_OCCUPIED, WRITE_FREE).astype(np.uint8)
    if image_format == "pgm":
        rows, cols = pixels.shape
        return f"P5\n# CREATOR: iapf\n{cols} {rows}\n255\n".encode("ascii") + pixels.tobytes()
    buf = io.BytesIO()
    Image.fromarray(pixels).save(buf, format="PNG")
    return buf.getvalue()


def write_ros_map(grid: OccupancyGrid, yaml_path: str | Path, *, image_format: str = "pgm") -> Path:
    """Write ``grid`` as a ROS map: ``<stem>.pgm`` or ``<stem>.png`` beside the YAML file.

    Occupied cells are written 0 (black), free ones 254, with ``negate: 0``,
    ``occupied_thresh: 0.65``, ``free_thresh: 0.196`` and ``mode: trinary``, as ``map_saver``
    does. The image is written first, the YAML last, each atomically. Returns the YAML path.

    Examples
    --------
    >>> import tempfile, os
    >>> g = OccupancyGrid(np.array([[True, False]]), resolution=0.05, origin=(-3.2, 1.5))
    >>> p = write_ros_map(g, os.path.join(tempfile.mkdtemp(), "floor.yaml"))
    >>> print(p.read_text().splitlines()[0])
    image: floor.pgm
    >>> h = read_ros_map(p)
    >>> h.occupied.tolist(), h.origin, h.resolution
    ([[True, False]], (-3.2, 1.5), 0.05)
    """
    require("grid", grid, OccupancyGrid, "an OccupancyGrid")
    if not isinstance(image_format, str) or image_format not in IMAGE_FORMATS:
        raise MapError(f"image_format must be one of {list(IMAGE_FORMATS)}, got {image_format!r}")
    path = Path(yaml_path)
    image = path.with_name(f"{path.stem}.{image_format}")
    if image == path:
        raise MapError(f"{path}: the YAML file needs a name other than the image's")
    meta = {
        "image": image.name,
        "resolution": float(grid.resolution),
        "origin": [float(grid.origin[0]), float(grid.origin[1]), 0.0],
        "negate": 0,
        "occupied_thresh": WRITE_OCCUPIED_THRESH,
        "free_thresh": WRITE_FREE_THRESH,
        "mode": "trinary",
    }
    write_bytes(image, _encode_image(np.asarray(grid.occupied), image_format))
    text = yaml.safe_dump(meta, sort_keys=False, default_flow_style=None)
    return write_bytes(path, text.encode("utf-8"))
