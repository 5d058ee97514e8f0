"""Fuzzing the file readers: on any input they raise only iapf's own errors, naming the file.

Each test starts from a small valid file and either generates variants of its structure
(random keys, values of random types) or mutates its bytes (flip, delete, insert, truncate,
splice in tokens such as huge numbers, NaN or NUL). A case passes when the reader returns or
raises :class:`iapf.errors.IapfError` whose message names the file; any other exception fails.

``IAPF_FUZZ_EXAMPLES`` sets the cases per test (50 by default, so ``make test`` stays fast;
``make fuzz`` runs 2000).
"""

from __future__ import annotations

import io
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

from iapf import limits
from iapf.errors import IapfError, MapError, ScenarioError
from iapf.io.image import read_image_map
from iapf.io.maps import read_any_map
from iapf.io.movingai import read_map, read_scen
from iapf.io.paths import read_path_yaml
from iapf.io.ros import read_ros_map
from iapf.io.scenario_toml import read_scenario

EXAMPLES = int(os.environ.get("IAPF_FUZZ_EXAMPLES", "50"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    database=None,
    derandomize=False,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)

# -- valid starting points ----------------------------------------------------------------
MAP_TEXT = "type octile\nheight 3\nwidth 4\nmap\n.@..\n..T.\nG.S.\n"
SCEN_TEXT = "version 1\n0\tt.map\t4\t3\t0\t0\t3\t2\t3.82842712\n1\tt.map\t4\t3\t1\t1\t2\t2\t1\n"
ROS_YAML = (
    "image: m.pgm\nresolution: 0.05\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n"
)
PGM = b"P5\n# CREATOR: iapf\n4 3\n255\n" + bytes([0, 254, 205, 254] * 3)
PATH_YAML = (
    "header:\n  frame_id: map\nposes:\n"
    "- pose: {position: {x: 0.0, y: 0.0, z: 0.0}, orientation: {x: 0, y: 0, z: 0, w: 1}}\n"
    "- pose: {position: {x: 1.5, y: -2, z: 0.0}, orientation: {x: 0, y: 0, z: 0, w: 1}}\n"
)
TOML_TEXT = (
    'name = "fuzz"\ndescription = "a room"\n\n[world]\nsize = [10.0, 5.0]\n'
    "rectangles = [[4.0, 0.0, 5.0, 3.0]]\npolygons = [[[6, 1], [8, 1], [7, 3]]]\n\n"
    "[task]\nstart = [1.0, 1.0]\ngoal = [9.0, 4.0]\n\n[robot]\nradius = 0.2\nstep = 0.3\n\n"
    '[planner]\neta = 8.0\nmax_iterations = 200\ntargets = "global"\n'
)
TOML_MAP_TEXT = (
    '[world]\nmap = "t.map"\nresolution = 0.5\n[task]\nstart = [0.5, 0.5]\ngoal = [1.5, 1]\n'
)


def _png(mode: str = "L") -> bytes:
    buf = io.BytesIO()
    pixels = np.array([[0, 254, 205], [254, 0, 254]], dtype=np.uint8)
    im = Image.fromarray(pixels)
    if mode != "L":
        im = im.convert(mode)
    im.save(buf, format="PNG")
    return buf.getvalue()


PNG = _png()
PNG_RGBA = _png("RGBA")

# -- strategies ---------------------------------------------------------------------------
# tokens a mutation splices in: what breaks parsers of numbers, lines and encodings
TOKENS = [
    b"\n",
    b"\r\n",
    b"\t",
    b" ",
    b"\x00",
    b"\xff\xfe",
    b"\xc3\x28",
    "é".encode(),
    b"-",
    b"-1",
    b"0",
    b"1e400",
    b"-1e400",
    b"nan",
    b"inf",
    b".nan",
    b".inf",
    b"1000000000",
    b"9" * 30,
    b"99999999999999999999999",
    b"0x1f",
    b"1_0",
    b"[",
    b"]",
    b"{",
    b"}",
    b":",
    b"=",
    b'"',
    b"'",
    b"#",
    b"[[",
    b"[[[[[[[[[[[[[[[[",
    b"---",
    b"&a *a",
    b"!!python/object",
    b"map",
    b"height",
    b"width",
    b"P5",
    b"P2",
    b"65535",
    b"65536",
    b"100000 100000",
    b"1" + b"0" * 400,
    b"0x" + b"f" * 300,
    b"9" * 5000,
    b"a" * 300,
    b"+3",
]


@st.composite
def mutations(draw: st.DrawFn, data: bytes) -> bytes:
    """``data`` after 1-6 random edits."""
    buf = bytearray(data)
    for _ in range(draw(st.integers(1, 6))):
        op = draw(st.sampled_from(["flip", "delete", "insert", "token", "truncate", "repeat"]))
        pos = draw(st.integers(0, max(len(buf), 1) - 1)) if buf else 0
        if op == "flip" and buf:
            buf[pos] ^= 1 << draw(st.integers(0, 7))
        elif op == "delete" and buf:
            del buf[pos : pos + draw(st.integers(1, 8))]
        elif op == "insert":
            buf[pos:pos] = draw(st.binary(min_size=1, max_size=8))
        elif op == "token":
            end = pos + draw(st.integers(0, 4))
            buf[pos:end] = draw(st.sampled_from(TOKENS))
        elif op == "truncate":
            del buf[pos:]
        elif op == "repeat" and buf:
            piece = buf[pos : pos + draw(st.integers(1, 16))]
            buf[pos:pos] = piece * draw(st.integers(1, 50))
    return bytes(buf)


SCALARS = (
    st.none()
    | st.booleans()
    | st.integers()
    | st.integers(min_value=-(10**30), max_value=10**30)
    | st.sampled_from([2**63, -(2**63) - 1, 10**400, -(2**2000)])
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12)
    | st.sampled_from(["m.pgm", "m.png", "trinary", "scale", "raw", "", "missing.pgm", "."])
    | st.sampled_from(["a" * 300 + ".pgm", "a\x00.pgm", "m.yaml", "/", "~/m.pgm"])
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4)
    ),
    max_leaves=12,
)

ROS_KEYS = ["image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"]
VALID_ROS: dict[str, Any] = yaml.safe_load(ROS_YAML)


# -- helpers ------------------------------------------------------------------------------
@contextmanager
def _folder() -> Iterator[Path]:
    with tempfile.TemporaryDirectory(prefix="iapf-fuzz-") as d:
        yield Path(d)


def _own_errors_only(read: Callable[[], object], *names: str) -> None:
    """Call ``read``; it may return or raise IapfError naming one of ``names``, nothing else."""
    try:
        read()
    except IapfError as exc:
        message = str(exc)
        assert any(name in message for name in names), f"error names no file: {message!r}"


# -- MovingAI -----------------------------------------------------------------------------
@FUZZ
@given(data=mutations(MAP_TEXT.encode()))
def test_movingai_map_mutations(data: bytes) -> None:
    with _folder() as d:
        f = d / "t.map"
        f.write_bytes(data)
        _own_errors_only(lambda: read_map(f), str(f))


@FUZZ
@given(
    header=st.lists(
        st.tuples(
            st.sampled_from(["type", "height", "width", "x", "map", "height width"]),
            st.integers(-3, 10**12).map(str) | st.text(max_size=6) | st.sampled_from(["octile"]),
        ),
        max_size=5,
    ),
    rows=st.lists(st.text(alphabet=".@TGSOW \tx\x00é", max_size=6), max_size=6),
    with_map_line=st.booleans(),
)
def test_movingai_map_generated(
    header: list[tuple[str, str]], rows: list[str], with_map_line: bool
) -> None:
    lines = [f"{k} {v}" for k, v in header] + (["map"] if with_map_line else []) + rows
    with _folder() as d:
        f = d / "g.map"
        f.write_text("\n".join(lines) + "\n", encoding="utf-8")
        _own_errors_only(lambda: read_map(f), str(f))


@FUZZ
@given(data=mutations(SCEN_TEXT.encode()))
def test_movingai_scen_mutations(data: bytes) -> None:
    with _folder() as d:
        f = d / "t.scen"
        f.write_bytes(data)
        _own_errors_only(lambda: read_scen(f), str(f))


def test_movingai_map_absurd_size_is_refused_before_allocating() -> None:
    with _folder() as d:
        f = d / "huge.map"
        f.write_text("type octile\nheight 1000000000\nwidth 1000000000\nmap\n.\n")
        with pytest.raises(
            MapError, match=r"huge.map: map of 1000000000 x 1000000000 cells .*MAX_CELLS"
        ):
            read_map(f)


# -- ROS map YAML + image -----------------------------------------------------------------
@FUZZ
@given(data=mutations(ROS_YAML.encode()))
def test_ros_yaml_mutations(data: bytes) -> None:
    with _folder() as d:
        (d / "m.pgm").write_bytes(PGM)
        f = d / "m.yaml"
        f.write_bytes(data)
        _own_errors_only(lambda: read_ros_map(f), str(f))


@FUZZ
@given(
    changes=st.dictionaries(st.sampled_from([*ROS_KEYS, "mdoe", 0]), VALUES, max_size=3),
    dropped=st.sets(st.sampled_from(ROS_KEYS), max_size=2),
)
def test_ros_yaml_generated(changes: dict[str, Any], dropped: set[str]) -> None:
    doc = {k: v for k, v in {**VALID_ROS, **changes}.items() if k not in dropped}
    with _folder() as d:
        (d / "m.pgm").write_bytes(PGM)
        (d / "m.png").write_bytes(PNG_RGBA)
        f = d / "m.yaml"
        f.write_text(yaml.safe_dump(doc), encoding="utf-8")
        _own_errors_only(lambda: read_ros_map(f), str(f))


@FUZZ
@given(
    image=st.sampled_from([("m.pgm", PGM), ("m.png", PNG), ("m.png", PNG_RGBA)]).flatmap(
        lambda pair: mutations(pair[1]).map(lambda data: (pair[0], data))
    ),
    mode=st.sampled_from(["trinary", "scale", "raw"]),
)
def test_ros_image_mutations(image: tuple[str, bytes], mode: str) -> None:
    name, data = image
    with _folder() as d:
        (d / name).write_bytes(data)
        f = d / "m.yaml"
        f.write_text(ROS_YAML.replace("m.pgm", name).replace("trinary", mode))
        _own_errors_only(lambda: read_ros_map(f), str(f))


PGM_SIZES = (
    st.integers(-2, 12) | st.integers(10**4, 10**6) | st.sampled_from([10**10, 2**31, 2**64])
)


@FUZZ
@given(
    magic=st.sampled_from([b"P5", b"P2", b"P6", b"P3", b"P4", b"P1", b"P7", b"P8", b"PX"]),
    width=PGM_SIZES,
    height=PGM_SIZES,
    maxval=st.integers(-1, 70000) | st.sampled_from([0, 1, 255, 256, 65535, 65536, 10**9]),
    pixels=st.binary(max_size=64),
    separator=st.sampled_from([b" ", b"\n", b"\t", b"\n# c\n", b""]),
)
def test_pgm_headers_generated(
    magic: bytes, width: int, height: int, maxval: int, pixels: bytes, separator: bytes
) -> None:
    header = separator.join(
        [magic, str(width).encode(), str(height).encode(), str(maxval).encode()]
    )
    with _folder() as d:
        image = d / "m.pgm"
        image.write_bytes(header + b"\n" + pixels)
        f = d / "m.yaml"
        f.write_text(ROS_YAML)
        _own_errors_only(lambda: read_ros_map(f), str(f))
        _own_errors_only(lambda: read_image_map(image, resolution=0.1), str(image))


@pytest.mark.parametrize(
    "header",
    [b"P5\n100000 100000\n255\n", b"P5\n1000000000 1\n255\n", b"P5 20000 10000 255 "],
)
def test_ros_image_absurd_size_is_refused_before_allocating(header: bytes) -> None:
    with _folder() as d:
        (d / "m.pgm").write_bytes(header + b"\x00" * 16)
        f = d / "m.yaml"
        f.write_text(ROS_YAML)
        with pytest.raises(MapError, match=r"m.yaml: key 'image': .*m.pgm.*MAX_CELLS"):
            read_ros_map(f)
        with pytest.raises(MapError, match=r"m.pgm.*MAX_CELLS"):
            read_image_map(d / "m.pgm", resolution=1.0)


def test_png_absurd_size_is_refused_before_allocating() -> None:
    # a valid PNG whose IHDR says 100000 x 100000 (the CRC is recomputed)
    import struct
    import zlib

    data = bytearray(PNG)
    ihdr = bytearray(data[12:29])  # b"IHDR" + 13 bytes
    ihdr[4:12] = struct.pack(">II", 100_000, 100_000)
    data[12:29] = ihdr
    data[29:33] = struct.pack(">I", zlib.crc32(bytes(ihdr)))
    with _folder() as d:
        (d / "m.png").write_bytes(bytes(data))
        with pytest.raises(MapError, match=r"m.png.*MAX_CELLS"):
            read_image_map(d / "m.png", resolution=1.0)


def test_cell_limit_is_read_at_call_time(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(limits, "MAX_CELLS", 11)
    with _folder() as d:
        f = d / "t.map"
        f.write_text(MAP_TEXT)
        with pytest.raises(MapError, match=r"t.map: map of 3 x 4 cells exceeds the limit of 11"):
            read_map(f)
        (d / "m.pgm").write_bytes(PGM)
        with pytest.raises(MapError, match=r"m.pgm: map of 3 x 4 cells exceeds the limit of 11"):
            read_image_map(d / "m.pgm", resolution=1.0)


# -- plain images and any map -------------------------------------------------------------
@FUZZ
@given(
    data=st.sampled_from([PGM, PNG, PNG_RGBA, MAP_TEXT.encode(), ROS_YAML.encode()]).flatmap(
        mutations
    ),
    suffix=st.sampled_from([".png", ".pgm", ".jpg", ".bmp", ".map", ".yaml", ".yml", ".tif", ""]),
    resolution=st.none() | st.sampled_from([0.05, 1.0, 0.0, -1.0, float("nan"), float("inf")]),
    origin=st.none() | st.sampled_from([(0.0, 0.0), (1.0,), ("a", 2), (float("nan"), 0.0)]),
)
def test_read_any_map_mutations(
    data: bytes, suffix: str, resolution: float | None, origin: tuple[Any, ...] | None
) -> None:
    with _folder() as d:
        (d / "m.pgm").write_bytes(PGM)
        f = d / f"x{suffix}"
        f.write_bytes(data)
        _own_errors_only(lambda: read_any_map(f, resolution=resolution, origin=origin), str(f))


# -- scenario TOML ------------------------------------------------------------------------
@FUZZ
@given(data=mutations(TOML_TEXT.encode()) | mutations(TOML_MAP_TEXT.encode()))
def test_scenario_toml_mutations(data: bytes) -> None:
    with _folder() as d:
        (d / "t.map").write_text(MAP_TEXT)
        f = d / "s.toml"
        f.write_bytes(data)
        _own_errors_only(lambda: read_scenario(f), str(f))


TOML_SCALARS = st.sampled_from(
    [
        "true",
        "false",
        "nan",
        "inf",
        "-inf",
        "+nan",
        "1e400",
        "0",
        "-0.0",
        "1979-05-27",
        "07:32:00",
        "9" * 40,
        "1" + "0" * 400,
        "0x7fffffffffffffff",
        "-9223372036854775808",
        '"t.map"',
        '"x.png"',
        '"\\u0000.map"',
        '"' + "a" * 300 + '.map"',
        '"global"',
        '"astar"',
        '"/"',
        '"."',
        '""',
    ]
) | (
    st.integers(min_value=-(2**63), max_value=2**63 - 1).map(str)
    | st.floats(allow_nan=False, allow_infinity=False).map(repr)
    | st.text(alphabet=st.characters(codec="utf-8", exclude_characters='"\\'), max_size=8).map(
        lambda s: '"' + "".join(c if c.isprintable() else "" for c in s) + '"'
    )
)


def _toml_value(depth: int = 0) -> st.SearchStrategy[str]:
    if depth >= 2:
        return TOML_SCALARS
    inner = _toml_value(depth + 1)
    return (
        TOML_SCALARS
        | st.lists(inner, max_size=4).map(lambda xs: "[" + ", ".join(xs) + "]")
        | st.dictionaries(st.sampled_from(["x", "y", "a"]), inner, max_size=3).map(
            lambda d: "{" + ", ".join(f"{k} = {v}" for k, v in d.items()) + "}"
        )
    )


# the valid scenario as TOML value text, table by table ("" holds the top-level keys)
VALID_TOML: dict[str, dict[str, str]] = {
    "": {"name": '"fuzz"', "description": '"a room"'},
    "world": {
        "size": "[10.0, 5.0]",
        "rectangles": "[[4.0, 0.0, 5.0, 3.0]]",
        "polygons": "[[[6, 1], [8, 1], [7, 3]]]",
    },
    "task": {"start": "[1.0, 1.0]", "goal": "[9.0, 4.0]"},
    "robot": {"radius": "0.2", "step": "0.3"},
    "planner": {"eta": "8.0", "max_iterations": "200", "targets": '"global"'},
}
EXTRA_KEYS = {
    "": ["junk", "world", "task"],
    "world": ["map", "resolution", "sise"],
    "task": ["via"],
    "robot": ["speed"],
    "planner": [
        "xi",
        "rho0",
        "n",
        "trap_interval",
        "trap_radius",
        "heuristic",
        "global_planner",
        "settle_lateral",
        "max_replans",
        "etta",
    ],
}


@FUZZ
@given(data=st.data(), use_map=st.booleans())
def test_scenario_toml_generated(data: st.DataObject, use_map: bool) -> None:
    tables = {name: dict(keys) for name, keys in VALID_TOML.items()}
    if use_map:
        tables["world"] = {"map": '"t.map"', "resolution": "0.5"}
        tables["task"] = {"start": "[0.5, 0.5]", "goal": "[1.5, 1]"}
    for name in data.draw(st.sets(st.sampled_from(list(tables)), max_size=2)):
        del tables[name]
    for name, table in tables.items():
        keys = list(table) + EXTRA_KEYS[name]
        for key in data.draw(st.sets(st.sampled_from(keys), max_size=3)):
            if data.draw(st.booleans()):
                table[key] = data.draw(_toml_value())
            else:
                table.pop(key, None)
    lines = [f"{k} = {v}" for k, v in tables.pop("", {}).items()]
    for name, table in tables.items():
        lines += [f"[{name}]"] + [f"{k} = {v}" for k, v in table.items()]
    with _folder() as d:
        (d / "t.map").write_text(MAP_TEXT)
        f = d / "s.toml"
        f.write_text("\n".join(lines) + "\n", encoding="utf-8")
        _own_errors_only(lambda: read_scenario(f), str(f))


# -- path YAML ----------------------------------------------------------------------------
@FUZZ
@given(data=mutations(PATH_YAML.encode()))
def test_path_yaml_mutations(data: bytes) -> None:
    with _folder() as d:
        f = d / "p.yaml"
        f.write_bytes(data)
        _own_errors_only(lambda: read_path_yaml(f), str(f))


@FUZZ
@given(
    poses=st.lists(
        st.fixed_dictionaries(
            {
                "pose": st.fixed_dictionaries(
                    {"position": VALUES | st.fixed_dictionaries({"x": VALUES, "y": VALUES})}
                )
            }
        )
        | VALUES,
        max_size=4,
    )
    | VALUES,
)
def test_path_yaml_generated(poses: Any) -> None:
    with _folder() as d:
        f = d / "p.yaml"
        f.write_text(yaml.safe_dump({"header": {"frame_id": "map"}, "poses": poses}))
        _own_errors_only(lambda: read_path_yaml(f), str(f))


@pytest.mark.parametrize(
    "text", ["[" * 5000 + "]" * 5000, "a: " + "{a: " * 3000 + "1" + "}" * 3000, "x: &a [*a]"]
)
def test_yaml_nesting_is_an_own_error(text: str) -> None:
    with _folder() as d:
        f = d / "p.yaml"
        f.write_text(text)
        _own_errors_only(lambda: read_path_yaml(f), str(f))
        _own_errors_only(lambda: read_ros_map(f), str(f))


def test_toml_nesting_is_an_own_error() -> None:
    with _folder() as d:
        f = d / "s.toml"
        f.write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")
        _own_errors_only(lambda: read_scenario(f), str(f))


@pytest.mark.parametrize(
    ("world", "message"),
    [
        (
            "size = [100000.0, 100000.0]",
            r"\[world\] size: map of 100000 x 100000 cells .*MAX_CELLS",
        ),
        (
            'map = "t.map"\nresolution = 8.98846567431158e+307',
            r"t\.map: the map must lie within 1e15 m",
        ),
        ("size = [10.0, 5.0]\nrectangles = 5", r"\[world\] rectangles must be a list, got int"),
        (
            "size = [2000.0, 2000.0]\nrectangles = [[0, 0, 2000, 2000], [0, 0, 2000, 2000]]",
            r"index of 12024012 buckets, over the limit of 10000000 .*MAX_SHAPE_INDEX",
        ),
        ("size = [1" + "0" * 400 + ", 5]", r"key 'world.size\[0\]': integer beyond the 64-bit"),
    ],
)
def test_scenario_world_that_would_overflow_or_exhaust_memory(world: str, message: str) -> None:
    with _folder() as d:
        (d / "t.map").write_text(MAP_TEXT)
        f = d / "s.toml"
        f.write_text(f"[world]\n{world}\n[task]\nstart = [0.5, 0.5]\ngoal = [1.5, 1]\n")
        with pytest.raises((ScenarioError, MapError), match=message):
            read_scenario(f)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"origin": (float("nan"), 0.0)}, r"t.map: origin must be finite, got \(nan, 0.0\)"),
        ({"resolution": float("nan")}, r"t.map: resolution must be a finite number > 0, got nan"),
    ],
)
def test_read_any_map_options_name_the_file(options: dict[str, Any], message: str) -> None:
    with _folder() as d:
        f = d / "t.map"
        f.write_text(MAP_TEXT)
        with pytest.raises(MapError, match=message):
            read_any_map(f, **options)
