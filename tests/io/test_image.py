"""Tests of iapf.io.image: plain images (PNG, PGM, JPEG, BMP) read as occupancy grids.

Pixels are drawn as ASCII art: ``#`` black (0), ``.`` white (255), ``o`` gray 127 (just below
half), ``-`` gray 128 (just above). Expected grids use ``X`` for blocked.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from iapf.errors import MapError
from iapf.io.image import read_image_map

GRAY = {"#": 0, ".": 255, "o": 127, "-": 128}

PIXELS = """
#..o
.-##
"""


def _pixels(art: str) -> np.ndarray:
    return np.array([[GRAY[ch] for ch in row] for row in art.split()], dtype=np.uint8)


def _grid(art: str) -> np.ndarray:
    return np.array([[ch == "X" for ch in row] for row in art.split()], dtype=bool)


@pytest.mark.parametrize("suffix", [".png", ".pgm", ".bmp"])
def test_lossless_formats(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"floor{suffix}"
    Image.fromarray(_pixels(PIXELS)).save(path)
    grid = read_image_map(path, resolution=0.25, origin=(-1.0, 2.0))
    expected = """
    X..X
    ..XX
    """
    np.testing.assert_array_equal(grid.occupied, _grid(expected))
    assert grid.resolution == 0.25
    assert grid.origin == (-1.0, 2.0)
    assert grid.bounds == (-1.0, 2.0, 0.0, 2.5)


def test_jpeg_blocks(tmp_path: Path) -> None:
    # JPEG is lossy: use 8 x 8 blocks so the compression keeps them clear of the threshold
    blocks = np.kron(np.array([[0, 255], [255, 0]], dtype=np.uint8), np.ones((8, 8), np.uint8))
    Image.fromarray(blocks).save(tmp_path / "floor.jpg", quality=95)
    grid = read_image_map(tmp_path / "floor.jpg", resolution=1.0)
    np.testing.assert_array_equal(grid.occupied, blocks == 0)
    assert grid.origin == (0.0, 0.0)


def test_threshold_moves_the_cut(tmp_path: Path) -> None:
    Image.fromarray(_pixels(PIXELS)).save(tmp_path / "floor.png")
    low = read_image_map(tmp_path / "floor.png", resolution=1.0, threshold=0.1)
    np.testing.assert_array_equal(low.occupied, _grid("X... ..XX"))
    high = read_image_map(tmp_path / "floor.png", resolution=1.0, threshold=0.9)
    np.testing.assert_array_equal(high.occupied, _grid("X..X .XXX"))


def test_color_image_uses_the_luma_map_server_sees(tmp_path: Path) -> None:
    # 0.299 R + 0.587 G + 0.114 B: 76, 226, 150, 128 against half (127.5): the green pixel
    # (mean 85) is free, the last (0.299*130 + 0.587*128 + 0.114*124 = 128.1 -> 128) just free
    rgb = np.array([[[255, 0, 0], [255, 255, 0], [0, 255, 0], [130, 128, 124]]], dtype=np.uint8)
    Image.fromarray(rgb).save(tmp_path / "floor.png")
    grid = read_image_map(tmp_path / "floor.png", resolution=1.0)
    np.testing.assert_array_equal(grid.occupied, _grid("X..."))


def test_alpha_is_ignored(tmp_path: Path) -> None:
    rgba = np.array([[[0, 0, 0, 0], [255, 255, 255, 0]]], dtype=np.uint8)
    Image.fromarray(rgba).save(tmp_path / "floor.png")
    grid = read_image_map(tmp_path / "floor.png", resolution=1.0)
    np.testing.assert_array_equal(grid.occupied, _grid("X."))


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"resolution": 0.0}, r"resolution must be a number > 0, got 0.0"),
        ({"resolution": -1}, r"resolution must be a number > 0, got -1"),
        ({"resolution": float("nan")}, r"resolution must be a number > 0, got nan"),
        ({"resolution": "1"}, r"resolution must be a number > 0, got '1'"),
        ({"resolution": 1.0, "origin": (float("inf"), 0.0)}, r"origin must be finite"),
        ({"resolution": 1.0, "origin": ("a", 0.0)}, r"origin must be \(x, y\)"),
        ({"resolution": 1.0, "origin": (1.0,)}, r"origin must be \(x, y\)"),
        ({"resolution": 1.0, "threshold": 0.0}, r"threshold must lie in \(0, 1\), got 0.0"),
        ({"resolution": 1.0, "threshold": 1.0}, r"threshold must lie in \(0, 1\), got 1.0"),
        ({"resolution": 1.0, "threshold": float("nan")}, r"threshold must lie in \(0, 1\)"),
    ],
)
def test_bad_options(tmp_path: Path, options: dict, message: str) -> None:
    path = tmp_path / "floor.png"
    Image.fromarray(_pixels(PIXELS)).save(path)
    with pytest.raises(MapError, match=re.escape(f"{path}: ") + message):
        read_image_map(path, **options)


def test_missing_image(tmp_path: Path) -> None:
    path = tmp_path / "none.png"
    with pytest.raises(MapError, match=re.escape(f"{path}: image file does not exist")):
        read_image_map(path, resolution=1.0)


def test_unreadable_image(tmp_path: Path) -> None:
    path = tmp_path / "floor.png"
    path.write_bytes(b"\x89PNG but not really")
    with pytest.raises(MapError, match=r"cannot read image .*floor\.png"):
        read_image_map(path, resolution=1.0)
