"""ROS map_server maps: a YAML file of metadata naming an image of the occupancy.

Semantics follow ROS 2 Nav2 ``nav2_map_server`` (``map_io.cpp``), which keeps those of the
ROS 1 ``map_server`` (http://wiki.ros.org/map_server) for 8-bit images:

* ``shade`` is the mean of the red, green and blue channels divided by 255 (a gray image
  has one value); in ``trinary`` mode an alpha channel is averaged in as a fourth channel.
* ``p = 1 - shade`` when ``negate`` is 0, ``p = shade`` when it is 1.
* ``trinary``: ``p > occupied_thresh`` is occupied (100), ``p < free_thresh`` is free (0),
  anything else unknown (-1).
* ``scale``: a pixel that is not fully opaque is unknown; otherwise as ``trinary`` but the
  values in between become ``rint((p - free_thresh) / (occupied_thresh - free_thresh) * 100)``.
* ``raw``: the value is ``round(shade * 255)`` itself (``negate`` ignored), kept when it lies in
  0..100, unknown otherwise.

An :class:`~iapf.world.grid.OccupancyGrid` is boolean, so each cell value is collapsed: 0 is free,
100 is occupied, and every other value (-1, and the graded 1..99 of ``scale`` and ``raw``) is
*unknown*, which becomes an obstacle unless ``unknown="free"``. The image's first row is the top
of the map and ``origin`` is the lower-left corner, as in :mod:`iapf.world.grid`.
"""

from __future__ import annotations

import io
import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray
from PIL import Image

from .. import limits
from ..errors import MapError, did_you_mean
from ..world.grid import OccupancyGrid, grid_from_file
from .files import write_bytes
from .reading import load_yaml, not_a_regular_file, open_regular, unrecorded

__all__ = ["read_ros_map", "write_ros_map", "ros_cell_values", "MODES", "UNKNOWN_POLICIES"]

MODES = ("trinary", "scale", "raw")
UNKNOWN_POLICIES = ("occupied", "free")
IMAGE_FORMATS = ("pgm", "png")
REQUIRED_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
OPTIONAL_KEYS = ("mode",)
FREE, OCCUPIED, UNKNOWN = 0, 100, -1
# what map_saver writes, and the thresholds it writes beside them
WRITE_OCCUPIED, WRITE_FREE = 0, 254
WRITE_OCCUPIED_THRESH, WRITE_FREE_THRESH = 0.65, 0.196
# what Pillow's decoders raise on a corrupt file (OSError covers UnidentifiedImageError)
IMAGE_DECODER_ERRORS: tuple[type[Exception], ...] = (OSError, ValueError, EOFError, SyntaxError)


@dataclass(frozen=True)
class RosMapMeta:
    """The validated contents of a map YAML file."""

    image: Path
    resolution: float
    origin: tuple[float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str


# -- reading the YAML ---------------------------------------------------------------------
def _load_yaml(path: Path) -> dict[str, Any]:
    doc = load_yaml(path, "map YAML", MapError)
    if not isinstance(doc, dict):
        raise MapError(
            f"{path}: expected a mapping of keys (image, resolution, ...), got {type(doc).__name__}"
        )
    allowed = REQUIRED_KEYS + OPTIONAL_KEYS
    for key in doc:
        if key not in allowed:
            raise MapError(
                f"{path}: unknown key {key!r}{did_you_mean(str(key), allowed)}; "
                f"expected keys {list(allowed)}"
            )
    for key in REQUIRED_KEYS:
        if key not in doc:
            raise MapError(f"{path}: missing required key {key!r}")
    return doc


def _number(path: Path, key: str, value: Any) -> float:
    """A finite real number (not a bool, not a string)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise MapError(f"{path}: key {key!r} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise MapError(f"{path}: key {key!r} must be finite, got {value!r}")
    return float(value)


def _origin(path: Path, value: Any) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 3:
        raise MapError(f"{path}: key 'origin' must be a list [x, y, yaw], got {value!r}")
    x, y, yaw = (_number(path, "origin", v) for v in value)
    if yaw != 0.0:
        raise MapError(
            f"{path}: key 'origin': rotated maps are not supported: origin yaw = {yaw} (expected 0)"
        )
    return (x, y)


def _image_path(path: Path, value: Any) -> Path:
    if not isinstance(value, str) or not value.strip():
        raise MapError(f"{path}: key 'image' must be a non-empty file name, got {value!r}")
    image = Path(value)
    if not image.is_absolute():
        image = path.parent / image
    problem = not_a_regular_file(image)  # a directory, a FIFO, /dev/zero, a symlink loop ...
    if problem is not None:
        raise MapError(f"{path}: key 'image': image file {str(image)!r} {problem}")
    return image


def _meta(path: Path, doc: dict[str, Any]) -> RosMapMeta:
    resolution = _number(path, "resolution", doc["resolution"])
    if resolution <= 0:
        raise MapError(f"{path}: key 'resolution' must be > 0, got {resolution}")
    negate = doc["negate"]
    if negate not in (0, 1) or isinstance(negate, float):
        raise MapError(f"{path}: key 'negate' must be 0 or 1, got {negate!r}")
    thresh = {}
    for key in ("occupied_thresh", "free_thresh"):
        thresh[key] = _number(path, key, doc[key])
        if not 0.0 <= thresh[key] <= 1.0:
            raise MapError(f"{path}: key {key!r} must lie in [0, 1], got {thresh[key]}")
    if not thresh["free_thresh"] < thresh["occupied_thresh"]:
        raise MapError(
            f"{path}: key 'free_thresh' must be < occupied_thresh "
            f"({thresh['occupied_thresh']}), got {thresh['free_thresh']}"
        )
    mode = doc.get("mode", "trinary")
    if mode not in MODES:
        hint = did_you_mean(mode, MODES) if isinstance(mode, str) else ""
        raise MapError(f"{path}: key 'mode' must be one of {list(MODES)}, got {mode!r}{hint}")
    return RosMapMeta(
        image=_image_path(path, doc["image"]),
        resolution=resolution,
        origin=_origin(path, doc["origin"]),
        negate=bool(negate),
        occupied_thresh=thresh["occupied_thresh"],
        free_thresh=thresh["free_thresh"],
        mode=str(mode),
    )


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


# -- reading the image --------------------------------------------------------------------
def read_channels(
    image: Path, context: str = ""
) -> tuple[NDArray[np.generic], NDArray[np.generic] | None]:
    """Read an image as ``(rgb, alpha)``: ``(H, W, 3)`` and ``(H, W)`` on a 0..255 scale.

    ``alpha`` is None when the image has no alpha channel or transparency. 8-bit images come as
    ``uint8`` (a byte a channel, not eight); 16-bit gray images are scaled to 0..255 floats,
    the one gray channel seen three times (a view, not a copy). The file must be a regular
    file of at most :data:`~iapf.limits.MAX_IMAGE_BYTES`. ``context`` (e.g.
    ``"map.yaml: key 'image': "``) prefixes errors.
    """
    where = f"{context}{image}"
    try:
        fh = open_regular(image, limits.MAX_IMAGE_BYTES, "image", MapError)
    except MapError as exc:  # "m.yaml: key 'image': m.pgm: cannot read image: ..."
        raise MapError(f"{context}{exc}") from None
    try:
        with fh, warnings.catch_warnings():
            # our own limit (iapf.limits.MAX_CELLS) decides what is too large, below
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            im = Image.open(fh)
            with im:
                width, height = im.size  # from the header; no pixel is decoded yet
                limits.check_cells(height, width, where)
                im.load()
                if im.mode.startswith("I"):
                    gray = np.asarray(im, dtype=np.float64)
                    if gray.size and (gray.min() < 0 or gray.max() > 65535):
                        raise MapError(f"{where}: unsupported {im.mode} pixel values")
                    gray *= 255.0 / 65535.0
                    if gray.ndim != 2 or not gray.size:
                        raise MapError(f"{context}image {str(image)!r} is empty")
                    return np.broadcast_to(gray[..., None], (*gray.shape, 3)), None
                has_alpha = (
                    "A" in im.getbands() or "a" in im.getbands() or "transparency" in im.info
                )
                arr = np.asarray(im.convert("RGBA" if has_alpha else "RGB"), dtype=np.uint8)
    except MapError:
        raise
    except Image.DecompressionBombError as exc:
        raise MapError(
            f"{where}: {exc} (maps are limited to {limits.MAX_CELLS} cells, iapf.limits.MAX_CELLS)"
        ) from None
    except IMAGE_DECODER_ERRORS as exc:
        raise MapError(f"{context}cannot read image {str(image)!r}: {exc}") from None
    if arr.ndim != 3 or arr.shape[0] < 1 or arr.shape[1] < 1:
        raise MapError(f"{context}image {str(image)!r} is empty")
    return arr[..., :3], (arr[..., 3] if has_alpha else None)


def ros_cell_values(
    rgb: NDArray[Any],
    alpha: NDArray[Any] | None,
    *,
    negate: bool,
    occupied_thresh: float,
    free_thresh: float,
    mode: str = "trinary",
) -> NDArray[np.int8]:
    """The occupancy values map_server publishes for an image: 0, 100, -1 or (scale, raw) 1..99.

    Rows stay in image order (row 0 on top).

    Examples
    --------
    >>> rgb = np.repeat(np.array([[0.0, 254.0, 205.0]])[..., None], 3, axis=2)
    >>> ros_cell_values(rgb, None, negate=False, occupied_thresh=0.65, free_thresh=0.196).tolist()
    [[100, 0, -1]]
    """
    if mode == "raw":
        value = np.floor(rgb.mean(axis=2) + 0.5)  # std::round, values are >= 0
        inside = (value >= FREE) & (value <= OCCUPIED)
        return np.where(inside, value, UNKNOWN).astype(np.int8)
    if mode == "trinary" and alpha is not None:
        shade = (rgb.sum(axis=2) + alpha) / 4.0 / 255.0
    else:
        shade = rgb.mean(axis=2) / 255.0
    occ = shade if negate else 1.0 - shade
    if mode == "trinary":
        middle = np.full(occ.shape, float(UNKNOWN))
    elif mode == "scale":
        middle = np.rint((occ - free_thresh) / (occupied_thresh - free_thresh) * 100.0)
    else:
        raise MapError(f"mode must be one of {list(MODES)}, got {mode!r}")
    values = np.where(occupied_thresh < occ, OCCUPIED, np.where(occ < free_thresh, FREE, middle))
    if mode == "scale" and alpha is not None:
        values = np.where(alpha < 255.0, UNKNOWN, values)
    return values.astype(np.int8)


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
    path = Path(yaml_path)
    meta = _meta(path, _load_yaml(path))
    rgb, alpha = read_channels(meta.image, context=f"{path}: key 'image': ")
    values = ros_cell_values(
        rgb,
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
    if image_format not in IMAGE_FORMATS:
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
