"""Tests of iapf.io.ros: ROS map_server maps (YAML + PGM/PNG) read and written.

Fixtures are written by the tests themselves: a YAML with a non-zero origin and an image whose
pixels are drawn as ASCII art. Pixel legend (gray levels as map_saver writes them):

    ``#`` 0 (black, occupied)   ``.`` 254 (free)   ``?`` 205 (unknown gray)

Expected grids use ``X`` for blocked and ``.`` for free.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from iapf.errors import MapError
from iapf.io.ros import read_ros_map, ros_cell_values, write_ros_map
from iapf.world.grid import OccupancyGrid
from iapf.world.shapes import ShapeWorld

ORIGIN = [-3.2, 1.5, 0.0]
RESOLUTION = 0.05
GRAY = {"#": 0, ".": 254, "?": 205}

PIXELS = """
#..?.
.?##.
..#..
"""


def _pixels(art: str) -> np.ndarray:
    return np.array([[GRAY[ch] for ch in row] for row in art.split()], dtype=np.uint8)


def _grid(art: str) -> np.ndarray:
    return np.array([[ch == "X" for ch in row] for row in art.split()], dtype=bool)


def _pgm(path: Path, pixels: np.ndarray) -> Path:
    rows, cols = pixels.shape
    path.write_bytes(f"P5\n# test\n{cols} {rows}\n255\n".encode() + pixels.tobytes())
    return path


def _yaml(folder: Path, image: str, /, name: str = "map.yaml", **over: object) -> Path:
    meta: dict[str, object] = {
        "image": image,
        "resolution": RESOLUTION,
        "origin": ORIGIN,
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    meta.update(over)
    lines = [f"{k}: {v}" for k, v in meta.items() if v is not _DROP]
    path = folder / name
    path.write_text("\n".join(lines) + "\n")
    return path


_DROP = object()


# -- reading: semantics ---------------------------------------------------------------------
def test_trinary_pgm_negate0_unknown_occupied(tmp_path: Path) -> None:
    _pgm(tmp_path / "map.pgm", _pixels(PIXELS))
    grid = read_ros_map(_yaml(tmp_path, "map.pgm"))
    expected = """
    X..X.
    .XXX.
    ..X..
    """
    np.testing.assert_array_equal(grid.occupied, _grid(expected))
    assert grid.origin == (-3.2, 1.5)
    assert grid.resolution == 0.05
    assert grid.bounds[2] == pytest.approx(-3.2 + 5 * 0.05)


def test_trinary_pgm_unknown_free(tmp_path: Path) -> None:
    _pgm(tmp_path / "map.pgm", _pixels(PIXELS))
    grid = read_ros_map(_yaml(tmp_path, "map.pgm"), unknown="free")
    expected = """
    X....
    ..XX.
    ..X..
    """
    np.testing.assert_array_equal(grid.occupied, _grid(expected))


def test_trinary_negate1_swaps_black_and_white(tmp_path: Path) -> None:
    # p = value / 255: black 0 -> free, 254 -> 0.996 occupied, 205 -> 0.804 occupied
    _pgm(tmp_path / "map.pgm", _pixels(PIXELS))
    grid = read_ros_map(_yaml(tmp_path, "map.pgm", negate=1), unknown="free")
    expected = """
    .XXXX
    XX..X
    XX.XX
    """
    np.testing.assert_array_equal(grid.occupied, _grid(expected))


def test_negate_true_is_accepted_as_one(tmp_path: Path) -> None:
    _pgm(tmp_path / "map.pgm", _pixels(PIXELS))
    a = read_ros_map(_yaml(tmp_path, "map.pgm", negate="true"))
    b = read_ros_map(_yaml(tmp_path, "map.pgm", name="b.yaml", negate=1))
    np.testing.assert_array_equal(a.occupied, b.occupied)


def test_thresholds_include_the_threshold_itself() -> None:
    # gray 89: p = 166/255 = 0.65098 >= 0.65 occupied; gray 90: p = 0.647 unknown
    # gray 205: p = 0.196078 > 0.196 unknown; gray 206: p = 0.19216 free
    gray = np.array([[89, 90, 205, 206]], dtype=np.uint8)
    values = ros_cell_values(gray, None, negate=False, occupied_thresh=0.65, free_thresh=0.196)
    assert values.tolist() == [[100, -1, -1, 0]]
    # p equal to a threshold in single precision: gray 102 gives p = 1 - 0.4 = 0.6 exactly,
    # occupied by map_server's p >= occupied_thresh (humble's p > would leave it unknown);
    # with negate, gray 51 gives p = 0.2 exactly, free by p <= free_thresh
    gray = np.array([[102, 103]], dtype=np.uint8)
    values = ros_cell_values(gray, None, negate=False, occupied_thresh=0.6, free_thresh=0.196)
    assert values.tolist() == [[100, -1]]
    gray = np.array([[51, 52]], dtype=np.uint8)
    values = ros_cell_values(gray, None, negate=True, occupied_thresh=0.65, free_thresh=0.2)
    assert values.tolist() == [[0, -1]]


def test_trinary_png_same_as_pgm(tmp_path: Path) -> None:
    pixels = _pixels(PIXELS)
    _pgm(tmp_path / "map.pgm", pixels)
    Image.fromarray(pixels).save(tmp_path / "map.png")
    a = read_ros_map(_yaml(tmp_path, "map.pgm"))
    b = read_ros_map(_yaml(tmp_path, "map.png", name="png.yaml"))
    np.testing.assert_array_equal(a.occupied, b.occupied)


def test_color_is_reduced_to_its_rec601_luma(tmp_path: Path) -> None:
    # GraphicsMagick's intensity 0.299 R + 0.587 G + 0.114 B: (255,0,0) -> 76, p 0.70
    # occupied; (0,255,0) -> 150, p 0.41 unknown (the mean, 85, would make it occupied);
    # (200,250,255) -> 236, p 0.075 free
    rgb = np.array([[[255, 0, 0], [0, 255, 0], [200, 250, 255]]], dtype=np.uint8)
    Image.fromarray(rgb).save(tmp_path / "map.png")
    grid = read_ros_map(_yaml(tmp_path, "map.png"), unknown="free")
    np.testing.assert_array_equal(grid.occupied, _grid("X.."))
    grid = read_ros_map(_yaml(tmp_path, "map.png"))
    np.testing.assert_array_equal(grid.occupied, _grid("XX."))


def test_trinary_pixel_not_fully_opaque_is_unknown(tmp_path: Path) -> None:
    # map_server: alpha < 255 is unknown, whatever the gray (humble averaged alpha in instead)
    rgba = np.array(
        [[[0, 0, 0, 255], [255, 255, 255, 0], [254, 254, 254, 255], [0, 0, 0, 254]]],
        dtype=np.uint8,
    )
    Image.fromarray(rgba).save(tmp_path / "map.png")
    grid = read_ros_map(_yaml(tmp_path, "map.png"), unknown="free")
    np.testing.assert_array_equal(grid.occupied, _grid("X..."))
    grid = read_ros_map(_yaml(tmp_path, "map.png"))
    np.testing.assert_array_equal(grid.occupied, _grid("XX.X"))


def test_scale_mode_values_and_alpha(tmp_path: Path) -> None:
    # gray, alpha: 0 opaque -> 100; 254 opaque -> 0; 128 opaque -> rint(67.39) = 67;
    # 205 opaque -> rint(0.017) = 0 (free in scale, unknown in trinary); 0 transparent -> -1
    gray = np.array([[0, 254, 128, 205, 0]], dtype=np.uint8)
    alpha = np.array([[255, 255, 255, 255, 0]], dtype=np.uint8)
    Image.fromarray(np.dstack([gray, alpha]), mode="LA").save(tmp_path / "map.png")
    values = ros_cell_values(
        gray,
        alpha,
        negate=False,
        occupied_thresh=0.65,
        free_thresh=0.196,
        mode="scale",
    )
    assert values.tolist() == [[100, 0, 67, 0, -1]]
    grid = read_ros_map(_yaml(tmp_path, "map.png", mode="scale"), unknown="free")
    np.testing.assert_array_equal(grid.occupied, _grid("X...."))
    grid = read_ros_map(_yaml(tmp_path, "map.png", mode="scale"))
    np.testing.assert_array_equal(grid.occupied, _grid("X.X.X"))


def test_raw_mode_keeps_values_and_ignores_negate(tmp_path: Path) -> None:
    # 0 free, 100 occupied, 50 graded (unknown here), 101 and 254 outside 0..100 -> unknown
    pixels = np.array([[0, 100, 50, 101, 254]], dtype=np.uint8)
    _pgm(tmp_path / "map.pgm", pixels)
    for negate in (0, 1):
        yaml_path = _yaml(tmp_path, "map.pgm", name=f"n{negate}.yaml", mode="raw", negate=negate)
        free = read_ros_map(yaml_path, unknown="free")
        np.testing.assert_array_equal(free.occupied, _grid(".X..."))
        blocked = read_ros_map(yaml_path)
        np.testing.assert_array_equal(blocked.occupied, _grid(".XXXX"))


def test_16_bit_pgm_scaled_to_8_bit(tmp_path: Path) -> None:
    pixels = np.array([[0, 65535, 205 * 257]], dtype=">u2")
    (tmp_path / "map.pgm").write_bytes(b"P5\n3 1\n65535\n" + pixels.tobytes())
    grid = read_ros_map(_yaml(tmp_path, "map.pgm"), unknown="free")
    np.testing.assert_array_equal(grid.occupied, _grid("X.."))


def test_absolute_image_path(tmp_path: Path) -> None:
    image = _pgm(tmp_path / "elsewhere.pgm", _pixels(PIXELS))
    sub = tmp_path / "sub"
    sub.mkdir()
    grid = read_ros_map(_yaml(sub, str(image)))
    assert grid.shape == (3, 5)


# -- writing and round trips ----------------------------------------------------------------
@pytest.mark.parametrize("image_format", ["pgm", "png"])
def test_round_trip_is_exact(tmp_path: Path, image_format: str) -> None:
    rng = np.random.default_rng(7)
    occ = rng.random((7, 9)) < 0.4
    grid = OccupancyGrid(occ, resolution=0.05, origin=(-3.2, 1.5))
    path = write_ros_map(grid, tmp_path / "floor.yaml", image_format=image_format)
    assert path == tmp_path / "floor.yaml"
    assert (tmp_path / f"floor.{image_format}").is_file()
    back = read_ros_map(path)
    np.testing.assert_array_equal(back.occupied, occ)
    assert back.origin == (-3.2, 1.5)
    assert back.resolution == 0.05
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["floor.yaml", f"floor.{image_format}"]
    )  # no temporary files left behind


def test_written_files_look_like_map_saver(tmp_path: Path) -> None:
    grid = OccupancyGrid(np.array([[True, False]]), resolution=0.1, origin=(1.0, 2.0))
    path = write_ros_map(grid, tmp_path / "m.yaml")
    assert path.read_text() == (
        "image: m.pgm\nresolution: 0.1\norigin: [1.0, 2.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n"
    )
    data = (tmp_path / "m.pgm").read_bytes()
    assert data.startswith(b"P5\n") and data.endswith(bytes([0, 254]))
    with Image.open(tmp_path / "m.pgm") as im:
        assert np.asarray(im).tolist() == [[0, 254]]


def test_shape_world_round_trip(tmp_path: Path) -> None:
    world = ShapeWorld((3.0, 2.0), rectangles=[(1.0, 0.5, 2.0, 1.5)])
    grid = world.occupancy(0.1, 0.0)
    assert grid.occupied.any() and not grid.occupied.all()
    back = read_ros_map(write_ros_map(grid, tmp_path / "world.yaml"))
    np.testing.assert_array_equal(back.occupied, grid.occupied)
    assert back.origin == grid.origin
    assert back.resolution == grid.resolution


def test_write_overwrites_atomically(tmp_path: Path) -> None:
    first = OccupancyGrid(np.ones((2, 2), bool), resolution=1.0)
    second = OccupancyGrid(np.zeros((3, 1), bool), resolution=0.5, origin=(-1.0, -1.0))
    write_ros_map(first, tmp_path / "m.yaml")
    back = read_ros_map(write_ros_map(second, tmp_path / "m.yaml"))
    np.testing.assert_array_equal(back.occupied, second.occupied)
    assert back.origin == (-1.0, -1.0)


def test_write_rejects_unknown_image_format(tmp_path: Path) -> None:
    grid = OccupancyGrid(np.zeros((1, 1), bool))
    with pytest.raises(MapError, match=r"image_format must be one of \['pgm', 'png'\], got 'jpg'"):
        write_ros_map(grid, tmp_path / "m.yaml", image_format="jpg")
    assert not any(tmp_path.iterdir())


# -- bad input ------------------------------------------------------------------------------
BAD_VALUES = [
    ("resolution", "-0.05", r"key 'resolution' must be > 0, got -0.05"),
    ("resolution", "0", r"key 'resolution' must be > 0, got 0.0"),
    ("resolution", "1_0", r"key 'resolution' must be a number, got '1_0'"),
    ("resolution", "0x10", r"key 'resolution' must be a number, got '0x10'"),
    ("resolution", "1e400", r"key 'resolution' must be a number, got '1e400'"),
    ("resolution", "[0.05]", r"key 'resolution' must be a number, got a list"),
    ("resolution", ".nan", r"key 'resolution' must be finite, got nan"),
    ("resolution", ".inf", r"key 'resolution' must be finite, got inf"),
    ("resolution", "true", r"key 'resolution' must be a number, got 'true'"),
    ("resolution", "~", r"key 'resolution' must be a number, got '~'"),
    ("origin", "[1.0, 2.0]", r"key 'origin' must be a list \[x, y, yaw\]"),
    ("origin", "'0 0 0'", r"key 'origin' must be a list \[x, y, yaw\]"),
    ("origin", "[.nan, 0.0, 0.0]", r"key 'origin' must be finite, got nan"),
    ("origin", "[0.0, x, 0.0]", r"key 'origin' must hold numbers, got 'x'"),
    ("origin", "[0.0, 0.0, 0.0, 0.0]", r"key 'origin' must be a list \[x, y, yaw\]"),
    ("origin", "[0.0, 0.0, 0.5]", r"key 'origin': rotated maps are not supported: .* = 0\.5"),
    ("negate", "0.5", r"key 'negate' must be an integer or true/false, got '0.5'"),
    ("negate", "TRue", r"key 'negate' must be an integer or true/false, got 'TRue'"),
    ("negate", "08", r"key 'negate' must be an integer or true/false, got '08'"),
    ("occupied_thresh", "high", r"key 'occupied_thresh' must be a number, got 'high'"),
    ("occupied_thresh", ".nan", r"key 'occupied_thresh' must be finite"),
    ("free_thresh", "-.inf", r"key 'free_thresh' must be finite, got -inf"),
    ("mode", "trinery", r"key 'mode' must be one of .* got 'trinery' \(did you mean 'trinary'"),
    ("mode", "3", r"key 'mode' must be one of \['trinary', 'scale', 'raw'\], got '3'"),
    ("mode", "", r"key 'mode' must be one of \['trinary', 'scale', 'raw'\], got ''"),
    ("image", "''", r"key 'image' must be a non-empty file name"),
    ("image", "[a.pgm]", r"key 'image' must be a non-empty file name, got a list"),
    ("image", "null", r"key 'image' must be a non-empty file name, got 'null'"),
    ("image", "nothere.pgm", r"key 'image': image file .*nothere.pgm' does not exist"),
]


@pytest.mark.parametrize(("key", "value", "message"), BAD_VALUES)
def test_bad_value_names_file_and_key(tmp_path: Path, key: str, value: str, message: str) -> None:
    _pgm(tmp_path / "map.pgm", _pixels(PIXELS))
    path = _yaml(tmp_path, "map.pgm", **{key: value})
    with pytest.raises(MapError, match=re.escape(f"{path}: ") + message):
        read_ros_map(path)


@pytest.mark.parametrize(
    "key", ["image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"]
)
def test_missing_required_key(tmp_path: Path, key: str) -> None:
    _pgm(tmp_path / "map.pgm", _pixels(PIXELS))
    path = _yaml(tmp_path, "map.pgm", **{key: _DROP})
    with pytest.raises(MapError, match=re.escape(f"{path}: missing required key {key!r}")):
        read_ros_map(path)


def test_a_misspelt_required_key_is_named_beside_the_missing_one(tmp_path: Path) -> None:
    _pgm(tmp_path / "map.pgm", _pixels(PIXELS))
    path = _yaml(tmp_path, "map.pgm", occupied_thresh=_DROP, ocupied_thresh=0.6)
    message = re.escape(
        f"{path}: missing required key 'occupied_thresh' (the file has 'ocupied_thresh': misspelt?)"
    )
    with pytest.raises(MapError, match=message):
        read_ros_map(path)


def test_unreadable_image(tmp_path: Path) -> None:
    (tmp_path / "map.pgm").write_text("this is not an image")
    path = _yaml(tmp_path, "map.pgm")
    message = re.escape(f"{path}: key 'image': cannot read image ") + ".*map.pgm"
    with pytest.raises(MapError, match=message):
        read_ros_map(path)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("- a\n- b\n", r"expected a mapping of keys"),
        ("image: [unclosed\n", r"not valid YAML"),
        ("", r"expected a mapping of keys"),
    ],
)
def test_yaml_that_is_not_a_map_description(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "map.yaml"
    path.write_text(text)
    with pytest.raises(MapError, match=re.escape(f"{path}: ") + message):
        read_ros_map(path)


def test_missing_yaml_file(tmp_path: Path) -> None:
    path = tmp_path / "none.yaml"
    with pytest.raises(MapError, match=re.escape(f"{path}: cannot read map YAML")):
        read_ros_map(path)


def test_unknown_policy_is_validated(tmp_path: Path) -> None:
    with pytest.raises(MapError, match=r"unknown must be one of \['occupied', 'free'\]"):
        read_ros_map(tmp_path / "map.yaml", unknown="maybe")
