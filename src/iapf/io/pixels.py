"""An image file as the 8-bit gray levels (and alpha) ROS map_server sees in it.

map_server (``nav2_map_server/src/map_io.cpp``, ``loadMapFromFile``, ros-navigation/navigation2
at commit a3a97043ee93d92fe8d70ec56d183933169beb1c, as in the jazzy and kilted branches) opens
the image with GraphicsMagick (Magick++), converts it to ``GrayscaleType`` and exports one
byte a pixel (``"I"``, ``CharPixel``), with the alpha channel (``"A"``) when the image has one.
GraphicsMagick keeps every sample scaled to its quantum range by the sample's depth, so:

* 8-bit samples are themselves; 16-bit ones are ``round(v / 257)``; a PGM of another maximum
  value is scaled by it (Pillow does the same when it reads the file);
* floating-point samples (a TIFF of 32-bit floats) span 0.0 .. 1.0, GraphicsMagick's default
  sample range: ``round(v * 255)``. A float image with values outside [0, 1] (or NaN), or
  a TIFF that declares another sample range, is refused rather than clipped or guessed:
  such a file is a height or cost map, not an occupancy image;
* colour is reduced to its Rec. 601 luma, ``0.299 R + 0.587 G + 0.114 B``, GraphicsMagick's
  pixel intensity (Nav2 before jazzy averaged R, G and B instead; gray images are the same);
* 32-bit integer samples are refused: Pillow cannot say whether they are signed.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from .. import limits
from ..errors import MapError
from .reading import open_regular

__all__ = ["read_gray", "gray_of_rgb"]

# what Pillow's decoders raise on a corrupt file (OSError covers UnidentifiedImageError)
IMAGE_DECODER_ERRORS: tuple[type[Exception], ...] = (OSError, ValueError, EOFError, SyntaxError)
_LUMA = np.array([0.299, 0.587, 0.114])


def gray_of_rgb(rgb: NDArray[np.generic]) -> NDArray[np.uint8]:
    """The 8-bit Rec. 601 luma of an ``(H, W, 3)`` image of 0..255 values.

    Examples
    --------
    >>> gray_of_rgb(np.array([[[255, 0, 0], [0, 255, 0], [200, 200, 200]]])).tolist()
    [[76, 150, 200]]
    """
    luma = np.asarray(rgb, dtype=np.float64) @ _LUMA
    return np.clip(np.floor(luma + 0.5), 0, 255).astype(np.uint8)


def _from_floats(values: NDArray[np.generic], where: str) -> NDArray[np.uint8]:
    gray = np.asarray(values, dtype=np.float64)
    if gray.size and not (np.isfinite(gray).all() and gray.min() >= 0.0 and gray.max() <= 1.0):
        finite = gray[np.isfinite(gray)]
        seen = f"{finite.min():g} .. {finite.max():g}" if finite.size else "no finite value"
        nan = ", and NaN" if np.isnan(gray).any() else ""
        raise MapError(
            f"{where}: a floating-point image must hold values in [0, 1] (0 black, 1 white), "
            f"as map_server's GraphicsMagick reads them; this one holds {seen}{nan}"
        )
    return np.floor(gray * 255.0 + 0.5).astype(np.uint8)


def _from_16_bit(values: NDArray[np.generic], where: str) -> NDArray[np.uint8]:
    gray = np.asarray(values, dtype=np.int64)
    if gray.size and (gray.min() < 0 or gray.max() > 65535):
        raise MapError(f"{where}: 16-bit pixel values must lie in 0..65535")
    return ((gray + 128) // 257).astype(np.uint8)  # round(v / 257), v >= 0


def _sample_range(im: Image.Image) -> tuple[float, float]:
    """A TIFF's SMinSampleValue and SMaxSampleValue (tags 340, 341); 0 and 1 by default."""
    tags = getattr(im, "tag_v2", {})
    low, high = tags.get(340, (0.0,)), tags.get(341, (1.0,))
    low, high = (v[0] if isinstance(v, tuple) else v for v in (low, high))
    return float(low), float(high)


def _decode(im: Image.Image, where: str) -> tuple[NDArray[np.uint8], NDArray[np.uint8] | None]:
    if im.mode == "F":
        if _sample_range(im) != (0.0, 1.0):
            low, high = _sample_range(im)
            raise MapError(
                f"{where}: a floating-point TIFF whose samples span {low:g} .. {high:g} "
                "(SMinSampleValue, SMaxSampleValue) is not read; write the map's values in "
                "[0, 1], or as 8-bit levels"
            )
        return _from_floats(np.asarray(im), where), None
    if im.mode.startswith("I"):
        bits = im.tag_v2.get(258) if hasattr(im, "tag_v2") else None  # TIFF BitsPerSample
        if im.mode == "I" and bits is not None and max(bits) > 16:
            raise MapError(
                f"{where}: 32-bit integer images are not read; save the map with 8 or 16 bits "
                "a sample (or as floats in [0, 1])"
            )
        return _from_16_bit(np.asarray(im), where), None
    bands = im.getbands()
    has_alpha = "A" in bands or "a" in bands or "transparency" in im.info
    if bands in (("L",), ("1",)) and not has_alpha:
        return np.asarray(im.convert("L"), dtype=np.uint8), None
    rgba = np.asarray(im.convert("RGBA" if has_alpha else "RGB"), dtype=np.uint8)
    return gray_of_rgb(rgba[..., :3]), (rgba[..., 3].copy() if has_alpha else None)


def read_gray(image: Path, context: str = "") -> tuple[NDArray[np.uint8], NDArray[np.uint8] | None]:
    """Read an image as map_server sees it: ``(gray, alpha)``, each ``(H, W) uint8``.

    ``alpha`` is None when the image has no alpha channel and no transparent colour. The file
    must be a regular file of at most :data:`~iapf.limits.MAX_IMAGE_BYTES` and
    :data:`~iapf.limits.MAX_CELLS` pixels. ``context`` (e.g. ``"map.yaml: key 'image': "``)
    prefixes errors.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "m.pgm")
    >>> _ = open(f, "wb").write(b"P5 3 1 15 " + bytes([0, 7, 15]))
    >>> gray, alpha = read_gray(Path(f))
    >>> gray.tolist(), alpha
    ([[0, 119, 255]], None)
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
                gray, alpha = _decode(im, where)
    except MapError:
        raise
    except Image.DecompressionBombError as exc:
        raise MapError(
            f"{where}: {exc} (maps are limited to {limits.MAX_CELLS} cells, iapf.limits.MAX_CELLS)"
        ) from None
    except Image.UnidentifiedImageError:  # its message shows the file object, not the file
        raise MapError(
            f"{context}cannot read image {str(image)!r}: not an image file of a format Pillow "
            "reads (PGM, PNG, TIFF, BMP, JPEG, ...)"
        ) from None
    except IMAGE_DECODER_ERRORS as exc:
        raise MapError(f"{context}cannot read image {str(image)!r}: {exc}") from None
    if gray.ndim != 2 or gray.shape[0] < 1 or gray.shape[1] < 1:
        raise MapError(f"{context}image {str(image)!r} is empty")
    return gray, alpha
