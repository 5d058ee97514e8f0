"""Tests of iapf.io.maps: one reader for every map format, chosen by suffix."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from iapf.errors import MapError
from iapf.io.maps import MAP_SUFFIXES, read_any_map
from iapf.io.ros import write_ros_map
from iapf.world.grid import OccupancyGrid

OCC = np.array([[True, False, False], [False, False, True]])


def test_suffixes() -> None:
    assert MAP_SUFFIXES == (".yaml", ".yml", ".map", ".png", ".pgm", ".jpg", ".jpeg", ".bmp")


@pytest.mark.parametrize("name", ["floor.yaml", "floor.yml", "FLOOR.YAML"])
def test_ros(tmp_path: Path, name: str) -> None:
    grid = OccupancyGrid(OCC, resolution=0.05, origin=(-3.2, 1.5))
    path = write_ros_map(grid, tmp_path / name)
    back = read_any_map(path)
    np.testing.assert_array_equal(back.occupied, OCC)
    assert (back.origin, back.resolution) == ((-3.2, 1.5), 0.05)


def test_ros_unknown_policy_passed_on(tmp_path: Path) -> None:
    (tmp_path / "m.pgm").write_bytes(b"P5 2 1 255 " + bytes([205, 254]))
    (tmp_path / "m.yaml").write_text(
        "image: m.pgm\nresolution: 1.0\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    assert read_any_map(tmp_path / "m.yaml").occupied.tolist() == [[True, False]]
    assert read_any_map(tmp_path / "m.yaml", unknown="free").occupied.tolist() == [[False, False]]


@pytest.mark.parametrize("option", ["resolution", "origin"])
def test_ros_refuses_resolution_and_origin(tmp_path: Path, option: str) -> None:
    path = write_ros_map(OccupancyGrid(OCC), tmp_path / "m.yaml")
    value = 1.0 if option == "resolution" else (0.0, 0.0)
    with pytest.raises(MapError, match=re.escape(f"{path}: a ROS map YAML sets its own {option}")):
        read_any_map(path, **{option: value})


def test_movingai(tmp_path: Path) -> None:
    path = tmp_path / "t.map"
    path.write_text("type octile\nheight 2\nwidth 3\nmap\n@..\n..@\n")
    grid = read_any_map(path)
    np.testing.assert_array_equal(grid.occupied, OCC)
    assert (grid.origin, grid.resolution) == ((0.0, 0.0), 1.0)
    grid = read_any_map(path, resolution=0.5, origin=(1.0, -2.0))
    assert (grid.origin, grid.resolution) == ((1.0, -2.0), 0.5)


def test_image(tmp_path: Path) -> None:
    path = tmp_path / "floor.png"
    Image.fromarray(np.where(OCC, 0, 255).astype(np.uint8)).save(path)
    grid = read_any_map(path, resolution=0.1, origin=(2.0, 3.0))
    np.testing.assert_array_equal(grid.occupied, OCC)
    assert (grid.origin, grid.resolution) == ((2.0, 3.0), 0.1)
    assert read_any_map(path, resolution=0.1).origin == (0.0, 0.0)


def test_image_needs_resolution(tmp_path: Path) -> None:
    path = tmp_path / "floor.png"
    Image.fromarray(np.zeros((2, 2), np.uint8)).save(path)
    with pytest.raises(MapError, match=re.escape(f"{path}: an image map needs a resolution")):
        read_any_map(path)


def test_unknown_suffix_lists_the_supported_ones() -> None:
    message = r"floor\.tif: unsupported map file suffix '\.tif'; expected one of \['\.yaml', "
    with pytest.raises(MapError, match=message):
        read_any_map("floor.tif")
    with pytest.raises(MapError, match=r"unsupported map file suffix ''"):
        read_any_map("floor")
