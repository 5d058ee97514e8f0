"""Every map Nav2's map_server reads, iapf reads with the same meaning; what it refuses, iapf
refuses in one line naming the file and the key.

The reference is Nav2's own maps (tests/data/nav2, see its README) and variants of them written
by hand: the same map with comments, CRLF line ends, quoted numbers, ``negate`` as a bool,
other image formats and depths, which map_server reads the same (``map_io.cpp``, ros-navigation/
navigation2 at a3a97043ee93d92fe8d70ec56d183933169beb1c).
"""

from __future__ import annotations

import re
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from iapf.cli import main
from iapf.errors import IapfWarning, MapError
from iapf.io.ros import read_ros_map

NAV2 = Path(__file__).resolve().parents[1] / "data" / "nav2"
CIRCULAR = NAV2 / "map_circular.yaml"
SANDBOX = NAV2 / "tb3_sandbox.yaml"
PIXELS = np.asarray(Image.open(NAV2 / "map_circular.pgm"))
CIRCULAR_YAML = """image: {image}
resolution: 0.050000
origin: [-10.000000, -10.000000, 0.000000]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
"""


def _read(path: Path, **kw: str) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IapfWarning)
        return read_ros_map(path, **kw).occupied


# -- Nav2's maps ----------------------------------------------------------------------------
@pytest.mark.filterwarnings("ignore::iapf.errors.IapfWarning")
def test_nav2_maps_read_with_their_values():
    # 0 occupied, 254 free, 205 unknown: (1 - 205/255 = 0.196078) > 0.196 and < 0.65
    counts = {"map_circular": (920, 138606), "tb3_sandbox": (870, 138683)}
    for name, (black, gray) in counts.items():
        grid = read_ros_map(NAV2 / f"{name}.yaml", unknown="free")  # map_circular warns
        assert grid.occupied.shape == (384, 384)
        assert (grid.resolution, grid.origin) == (0.05, (-10.0, -10.0))
        assert int(grid.occupied.sum()) == black
        assert int(_read(NAV2 / f"{name}.yaml").sum()) == black + gray


def test_map_circular_key_map_type_is_ignored_with_one_warning_naming_it():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        grid = read_ros_map(CIRCULAR)
    messages = [str(w.message) for w in caught if issubclass(w.category, IapfWarning)]
    assert messages == [f"{CIRCULAR}: ignoring keys map_server does not read: 'map_type'"]
    np.testing.assert_array_equal(grid.occupied, PIXELS != 254)


def test_a_misspelt_mode_is_ignored_with_a_hint(tmp_path):
    _pgm(tmp_path / "m.pgm", PIXELS)
    path = _write(tmp_path, CIRCULAR_YAML + "mdoe: raw\n")
    message = f"{path}: ignoring keys map_server does not read: 'mdoe' (did you mean 'mode'?)"
    with pytest.warns(IapfWarning, match=re.escape(message)):
        grid = read_ros_map(path)
    np.testing.assert_array_equal(grid.occupied, _read(CIRCULAR))  # trinary, as map_server


def test_the_cli_reads_map_circular_with_one_warning_line(capsys):
    code = main(
        ["plan", "--map", str(CIRCULAR), "--method", "astar"]
        + ["--start", "-2,-0.5", "--goal", "1.5,1.5"]
    )
    err = capsys.readouterr().err
    assert code == 0, err
    assert err.splitlines() == [
        f"iapf: warning: {CIRCULAR}: ignoring keys map_server does not read: 'map_type'"
    ]


# -- the same map, written otherwise ---------------------------------------------------------
def _write(folder: Path, text: str, image: str = "m.pgm", name: str = "m.yaml") -> Path:
    path = folder / name
    path.write_bytes(text.replace("{image}", image).encode())
    return path


def _pgm(path: Path, pixels: np.ndarray, maxval: int = 255, ascii_: bool = False) -> None:
    rows, cols = pixels.shape
    if ascii_:
        body = "\n".join(" ".join(str(v) for v in row) for row in pixels).encode()
        path.write_bytes(f"P2\n# ascii\n{cols} {rows}\n{maxval}\n".encode() + body + b"\n")
    else:
        data = pixels.astype(">u2" if maxval > 255 else np.uint8).tobytes()
        path.write_bytes(f"P5\n{cols} {rows}\n{maxval}\n".encode() + data)


YAML_VARIANTS = {
    "comments and blank lines": "# a map\n\n"
    + CIRCULAR_YAML.replace("negate: 0", "negate: 0  # no"),
    "CRLF line ends": CIRCULAR_YAML.replace("\n", "\r\n"),
    "extra keys": CIRCULAR_YAML + "map_type: occupancy\nfree_thresh_default: 0.2\nextra: [1, 2]\n",
    "quoted numbers": CIRCULAR_YAML.replace("0.050000", '"0.05"').replace("0.65", "'0.65'"),
    "resolution 5e-2": CIRCULAR_YAML.replace("0.050000", "5e-2"),
    "negate false": CIRCULAR_YAML.replace("negate: 0", "negate: false"),
    "negate 'no'": CIRCULAR_YAML.replace("negate: 0", "negate: 'no'"),
    "negate '0'": CIRCULAR_YAML.replace("negate: 0", 'negate: "0"'),
    "mode trinary": CIRCULAR_YAML + "mode: trinary\n",
    "mode Trinary": CIRCULAR_YAML + "mode: Trinary\n",
    "keys in another order": "\n".join(reversed(CIRCULAR_YAML.strip().split("\n"))) + "\n",
    "flow mapping": "{" + ", ".join(CIRCULAR_YAML.strip().split("\n")) + "}\n",
    "a second document": "---\n" + CIRCULAR_YAML + "---\nimage: other.pgm\n",
    "origin as integers": CIRCULAR_YAML.replace(
        "[-10.000000, -10.000000, 0.000000]", "[-10, -10, 0]"
    ),
    "a UTF-8 byte-order mark": "\ufeff" + CIRCULAR_YAML,
}


@pytest.mark.parametrize("variant", sorted(YAML_VARIANTS))
def test_yaml_variants_read_the_same_map(tmp_path, variant):
    _pgm(tmp_path / "m.pgm", PIXELS)
    for unknown in ("occupied", "free"):
        expected = _read(CIRCULAR, unknown=unknown)
        got = _read(_write(tmp_path, YAML_VARIANTS[variant]), unknown=unknown)
        np.testing.assert_array_equal(got, expected)


def _image_variants(folder: Path) -> dict[str, str]:
    """The map's pixels in other files that map_server reads as the same gray levels."""
    Image.fromarray(PIXELS).save(folder / "gray.png")
    Image.fromarray(np.dstack([PIXELS] * 3)).save(folder / "rgb.png")
    Image.fromarray(np.dstack([PIXELS] * 3 + [np.full_like(PIXELS, 255)])).save(folder / "rgba.png")
    Image.fromarray(PIXELS).convert("P").save(folder / "palette.png")
    Image.fromarray(PIXELS.astype(np.uint16) * 257).save(folder / "gray16.png")
    _pgm(folder / "p2.pgm", PIXELS, ascii_=True)
    _pgm(folder / "p5_16.pgm", PIXELS.astype(np.uint16) * 257, maxval=65535)
    Image.fromarray(PIXELS.astype(np.float32) / 255.0).save(folder / "float.tif")
    Image.fromarray(PIXELS).save(folder / "gray.tif")
    Image.fromarray(PIXELS).save(folder / "gray.bmp")
    return {
        name: name
        for name in (
            "gray.png",
            "rgb.png",
            "rgba.png",
            "palette.png",
            "gray16.png",
            "p2.pgm",
            "p5_16.pgm",
            "float.tif",
            "gray.tif",
            "gray.bmp",
        )
    }


def test_image_formats_and_depths_read_the_same_map(tmp_path):
    for image in _image_variants(tmp_path):
        path = _write(tmp_path, CIRCULAR_YAML, image=image, name=f"{image}.yaml")
        for unknown in ("occupied", "free"):
            np.testing.assert_array_equal(
                _read(path, unknown=unknown), _read(CIRCULAR, unknown=unknown), err_msg=image
            )


def test_relative_and_absolute_image_paths(tmp_path):
    sub = tmp_path / "maps" / "img"
    sub.mkdir(parents=True)
    _pgm(sub / "m.pgm", PIXELS)
    relative = _write(tmp_path / "maps", CIRCULAR_YAML, image="img/m.pgm")
    absolute = _write(tmp_path, CIRCULAR_YAML, image=str(sub / "m.pgm"), name="abs.yaml")
    for path in (relative, absolute):
        np.testing.assert_array_equal(_read(path), _read(CIRCULAR))


def test_negate_1_with_the_inverted_image(tmp_path):
    _pgm(tmp_path / "m.pgm", 255 - PIXELS)
    for negate in ("1", "true", "Yes", "2"):  # map_server's negate is a C++ bool
        text = CIRCULAR_YAML.replace("negate: 0", f"negate: {negate}")
        path = _write(tmp_path, text, name=f"n{negate}.yaml")
        np.testing.assert_array_equal(_read(path, unknown="free"), _read(CIRCULAR, unknown="free"))


def test_mode_scale_and_raw_on_a_nav2_map(tmp_path):
    _pgm(tmp_path / "m.pgm", PIXELS)
    # scale: 205 has p = 0.196078, just above free_thresh: round(0.0173) = 0, free
    scale = _write(tmp_path, CIRCULAR_YAML + "mode: scale\n", name="scale.yaml")
    np.testing.assert_array_equal(_read(scale), PIXELS == 0)
    # raw: the level itself, 0 free, 205 and 254 outside 0..100 unknown
    raw = _write(tmp_path, CIRCULAR_YAML + "mode: RAW\n", name="raw.yaml")
    np.testing.assert_array_equal(_read(raw), PIXELS != 0)
    np.testing.assert_array_equal(_read(raw, unknown="free"), np.zeros_like(PIXELS, dtype=bool))


def test_thresholds_map_server_reads_without_complaint(tmp_path):
    # free_thresh above occupied_thresh: map_server marks occupied first, then free over it
    _pgm(tmp_path / "m.pgm", np.array([[0, 100, 205, 254]], dtype=np.uint8))
    text = CIRCULAR_YAML.replace("0.65", "0.5").replace("0.196", "0.7")
    # p = 1.0 occupied; 0.608 is >= 0.5 and <= 0.7: free, marked last; 0.196, 0.004 free
    np.testing.assert_array_equal(_read(_write(tmp_path, text)), [[True, False, False, False]])


# -- files misread before, refused now --------------------------------------------------------
def test_a_float_tiff_on_0_to_1_is_read_on_its_own_scale(tmp_path):
    # 40 x 60 cells of 0.0 (occupied), 1.0 (free) and 0.8 (unknown): read as 0..255 they
    # were 0 and 1 of 255, all occupied
    rng = np.random.default_rng(7)
    levels = rng.choice(np.array([0.0, 0.8, 1.0], dtype=np.float32), size=(40, 60))
    Image.fromarray(levels).save(tmp_path / "m.tif")
    _pgm(tmp_path / "m.pgm", np.floor(levels * 255 + 0.5).astype(np.uint8))
    tif = _write(tmp_path, CIRCULAR_YAML, image="m.tif", name="tif.yaml")
    pgm = _write(tmp_path, CIRCULAR_YAML, image="m.pgm", name="pgm.yaml")
    np.testing.assert_array_equal(_read(tif, unknown="free"), levels == 0.0)
    np.testing.assert_array_equal(_read(tif), _read(pgm))


@pytest.mark.parametrize(
    ("values", "seen"), [([0.0, 255.0], "0 .. 255"), ([0.5, np.nan], "0.5 .. 0.5, and NaN")]
)
def test_a_float_image_outside_0_to_1_is_refused(tmp_path, values, seen):
    Image.fromarray(np.array([values], dtype=np.float32)).save(tmp_path / "m.tif")
    path = _write(tmp_path, CIRCULAR_YAML, image="m.tif")
    message = re.escape(
        f"{path}: key 'image': {tmp_path / 'm.tif'}: a floating-point image must hold values in "
        "[0, 1] (0 black, 1 white), as map_server's GraphicsMagick reads them; "
        f"this one holds {seen}"
    )
    with pytest.raises(MapError, match=message):
        read_ros_map(path)


def test_a_float_tiff_declaring_another_sample_range_is_refused(tmp_path):
    from PIL import TiffImagePlugin

    tags = TiffImagePlugin.ImageFileDirectory_v2()
    tags[340], tags[341] = 0.0, 255.0  # SMinSampleValue, SMaxSampleValue
    levels = np.array([[0.0, 0.5, 1.0]], dtype=np.float32)
    Image.fromarray(levels).save(tmp_path / "m.tif", tiffinfo=tags)
    path = _write(tmp_path, CIRCULAR_YAML, image="m.tif")
    message = re.escape(
        f"{path}: key 'image': {tmp_path / 'm.tif'}: a floating-point TIFF whose samples span "
        "0 .. 255 (SMinSampleValue, SMaxSampleValue) is not read"
    )
    with pytest.raises(MapError, match=message):
        read_ros_map(path)


def test_image_key_given_twice_is_refused(tmp_path):
    _pgm(tmp_path / "m.pgm", PIXELS)
    path = _write(tmp_path, CIRCULAR_YAML + "image: other.pgm\n")
    with pytest.raises(
        MapError, match=re.escape(f"{path}: key 'image' given twice (lines 1 and 7)")
    ):
        read_ros_map(path)


def test_an_image_that_is_the_yaml_itself_is_named(tmp_path):
    path = _write(tmp_path, CIRCULAR_YAML, image="m.yaml")
    message = re.escape(
        f"{path}: key 'image': cannot read image {str(path)!r}: not an image file of a format "
        "Pillow reads (PGM, PNG, TIFF, BMP, JPEG, ...)"
    )
    with pytest.raises(MapError, match=message) as err:
        read_ros_map(path)
    assert "BufferedReader" not in str(err.value)


REFUSED = [
    (CIRCULAR_YAML + "image: b.pgm\n", "key 'image' given twice (lines 1 and 7)"),
    (CIRCULAR_YAML.replace("negate: 0\n", ""), "missing required key 'negate'"),
    (CIRCULAR_YAML.replace("free_thresh: 0.196\n", ""), "missing required key 'free_thresh'"),
    (CIRCULAR_YAML.replace("0.050000", "fine"), "key 'resolution' must be a number, got 'fine'"),
    (CIRCULAR_YAML + "mode: binary\n", "key 'mode' must be one of ['trinary', 'scale', 'raw']"),
    (CIRCULAR_YAML.replace("negate: 0", "negate: maybe"), "key 'negate' must be an integer or"),
    (
        CIRCULAR_YAML.replace(", 0.000000]", "]"),
        "key 'origin' must be a list [x, y, yaw], got a list of 2 items",
    ),
    (CIRCULAR_YAML.replace("{image}", "''"), "key 'image' must be a non-empty file name"),
]


@pytest.mark.parametrize(("text", "message"), REFUSED)
def test_the_cli_refuses_in_one_line_naming_file_and_key(tmp_path, capsys, text, message):
    _pgm(tmp_path / "m.pgm", PIXELS)
    path = _write(tmp_path, text)
    code = main(["plan", "--map", str(path), "--start", "-2,-0.5", "--goal", "1.5,1.5"])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"iapf: error: {path}: "), err
    assert message in lines[0]


# -- planning on Nav2's maps -----------------------------------------------------------------
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
import nav2_maps  # noqa: E402


def test_the_independent_collision_check_sees_a_wall():
    grid = read_ros_map(SANDBOX)
    (row, col) = np.argwhere(PIXELS == 0)[0]  # an occupied cell: a path through it collides
    through = grid.rc_to_xy((row, col))
    path = np.array([through - (0.5, 0.0), through, through + (0.5, 0.0)])
    assert nav2_maps.collides(grid, path, 0.0)
    free = np.argwhere(PIXELS == 254)
    boxes = nav2_maps._cell_boxes(grid)
    far = [grid.rc_to_xy(rc) for rc in free[::50]]
    clear = [p for p in far if nav2_maps.clearances(grid, boxes, np.array([p]), 1.0)[0] > 0.2]
    assert clear and not nav2_maps.collides(grid, np.array([clear[0], clear[0] + 0.01]), 0.1)


def test_iapf_reaches_what_astar_reaches_on_nav2_maps_without_collision():
    # three seeded pairs a map; bench/nav2_maps.py runs thirty (BENCHMARKS.md)
    for name in nav2_maps.MAPS:
        result = nav2_maps.run_map(name, 3)
        assert result["astar_reached"] == 3, result
        assert result["iapf_reached_where_astar_did"] == 3, result
        assert result["iapf_collisions"] == 0, result


def _float_tiff(folder: Path) -> Path:
    Image.fromarray(np.array([[0.0, 255.0]], dtype=np.float32)).save(folder / "m.tif")
    return _write(folder, CIRCULAR_YAML, image="m.tif")


def _self_image(folder: Path) -> Path:
    return _write(folder, CIRCULAR_YAML, image="m.yaml")


def _long_movingai(folder: Path) -> Path:
    path = folder / "m.map"
    path.write_text("type octile\nheight 2\nwidth 3\nmap\n...\n...\n.@.\n")
    return path


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (_float_tiff, "a floating-point image must hold values in [0, 1]"),
        (_self_image, "not an image file of a format Pillow reads"),
        (_long_movingai, "m.map:7: the header says height 2, but the map goes on below"),
    ],
)
def test_the_cli_refuses_misread_files_in_one_line(tmp_path, capsys, make, message):
    from iapf.cli import main

    path = make(tmp_path)
    assert main(["plan", "--map", str(path), "--start", "0.5,0.5", "--goal", "2.5,0.5"]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"iapf: error: {path}"), lines
    assert message in lines[0]
