"""io/reading.py: every reader opens only regular files of a capped size, and says which file.

The class: a path that names a FIFO (a read waits for ever), /dev/zero (it never ends), a
directory, a symlink to any of them, a symlink loop, or a regular file over the limit. Every
reader of every format is tried with every kind, directly and through the CLI.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from iapf import limits
from iapf.errors import IapfError, MapError
from iapf.experiments.suites import parse_suite
from iapf.io.image import read_image_map
from iapf.io.maps import read_any_map
from iapf.io.movingai import read_map, read_scen
from iapf.io.paths import read_path_yaml
from iapf.io.reading import (
    check_not_input,
    load_toml,
    load_yaml,
    not_a_regular_file,
    read_bytes,
    recording_inputs,
)
from iapf.io.ros import read_ros_map
from iapf.io.scenario_toml import read_scenario

ROS = (
    "image: {image}\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
)
PGM = b"P5\n4 3\n255\n" + bytes([254] * 12)
KINDS = ("fifo", "dev-zero", "link-to-dev-zero", "folder", "link-loop", "missing", "huge")
PROBLEM = {
    "fifo": "a FIFO, not a regular file",
    "dev-zero": "a character device, not a regular file",
    "link-to-dev-zero": "a character device, not a regular file",
    "folder": "a directory, not a regular file",
    "link-loop": "Too many levels of symbolic links",
    "missing": "No such file|does not exist",
    "huge": "exceeds the limit of",
}


def _make(kind: str, path: Path) -> Path:
    """A hostile ``path`` of ``kind``."""
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "dev-zero":
        return Path("/dev/zero")
    elif kind == "link-to-dev-zero":
        os.symlink("/dev/zero", path)
    elif kind == "folder":
        path.mkdir()
    elif kind == "link-loop":
        os.symlink(path.name + ".other", path)
        os.symlink(path.name, path.with_name(path.name + ".other"))
    elif kind == "huge":  # sparse: over every limit, no disk used
        with open(path, "wb") as fh:
            fh.truncate(limits.MAX_IMAGE_BYTES + 2**20)
    return path


READERS: dict[str, tuple[str, Callable[[Path], Any]]] = {
    "scenario TOML": (".toml", read_scenario),
    "MovingAI map": (".map", read_map),
    "MovingAI scenario": (".scen", read_scen),
    "map YAML": (".yaml", read_ros_map),
    "path YAML": (".yaml", read_path_yaml),
    "image": (".png", lambda p: read_image_map(p, resolution=0.1)),
    "any map": (".pgm", lambda p: read_any_map(p, resolution=0.1)),
    "folder suite": (".toml", lambda p: parse_suite(str(p.parent))),
}


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("reader", READERS)
def test_every_reader_refuses_what_is_no_regular_file(tmp_path, reader, kind):
    suffix, read = READERS[reader]
    where = tmp_path / "suite" if reader == "folder suite" else tmp_path
    where.mkdir(exist_ok=True)
    path = _make(kind, where / f"x{suffix}")
    if reader == "folder suite" and kind in ("dev-zero", "missing"):
        pytest.skip("a folder suite lists the files it holds")
    if kind == "folder" and reader in ("folder suite",):
        pytest.skip("a folder named x.toml inside a suite is a sub-folder, not a file")
    with pytest.raises(IapfError) as err:
        read(path)
    message = str(err.value)
    assert str(path) in message and "\n" not in message
    if reader == "any map" and kind == "dev-zero":  # no suffix: refused by that first
        assert "unsupported map file suffix" in message
        return
    assert re.search(PROBLEM[kind], message), message


@pytest.mark.parametrize("kind", KINDS)
def test_a_map_yaml_image_of_every_kind_is_reported_as_it_is(tmp_path, kind):
    image = _make(kind, tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text(ROS.format(image=image))
    with pytest.raises(MapError) as err:
        read_ros_map(tmp_path / "m.yaml")
    message = str(err.value)
    assert message.startswith(f"{tmp_path / 'm.yaml'}: key 'image': ")
    assert re.search(PROBLEM[kind], message), message
    if kind != "missing":
        assert "does not exist" not in message


@pytest.mark.parametrize("kind", KINDS)
def test_a_pairs_csv_of_every_kind_is_refused(tmp_path, kind):
    (tmp_path / "a.toml").write_text(
        "[world]\nsize = [5, 5]\n[task]\nstart = [1, 1]\ngoal = [4, 4]\n"
    )
    if kind in ("missing", "dev-zero"):
        return  # no pairs.csv: the folder's TOML files are the suite (a link is the other)
    _make(kind, tmp_path / "pairs.csv")
    with pytest.raises(IapfError, match=PROBLEM[kind]):
        parse_suite(str(tmp_path))


def test_limits_are_read_at_call_time(tmp_path, monkeypatch):
    f = tmp_path / "s.toml"
    f.write_text("[world]\nsize = [5, 5]\n[task]\nstart = [1, 1]\ngoal = [4, 4]\n")
    read_scenario(f)
    monkeypatch.setattr(limits, "MAX_TEXT_BYTES", 10)
    with pytest.raises(IapfError, match=r"s.toml: scenario TOML of 58 bytes exceeds the limit"):
        read_scenario(f)


def test_a_file_that_grows_while_read_is_refused(tmp_path):
    f = tmp_path / "a.txt"
    f.write_bytes(b"x" * 100)
    with pytest.raises(IapfError, match="exceeds the limit of 50 bytes"):
        read_bytes(f, 50, "text")
    assert read_bytes(f, 100, "text") == b"x" * 100


@pytest.mark.parametrize(
    ("data", "where"),
    [
        (b"[planner]\neta = 1 # \xff\n", "line 2"),
        (b"\xfe\xff[world]", "line 1"),
        (b'name = "\xc3\x28"\n', "line 1"),
    ],
)
def test_non_utf8_toml_names_the_byte_and_line(tmp_path, data, where):
    f = tmp_path / "s.toml"
    f.write_bytes(data)
    with pytest.raises(IapfError, match=rf"s.toml: cannot read config TOML: not UTF-8 .*{where}"):
        load_toml(f, "config TOML", IapfError)


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("5e-2", 0.05),
        ("1e5", 1e5),
        ("1.0e5", 1e5),
        ("-2E-3", -0.002),
        (".5e1", 5.0),
        ("0.05", 0.05),
        ("1.0e+5", 1e5),
        ("5", 5),
        ("1e400", float("inf")),
    ],
)
def test_yaml_numbers_as_map_server_reads_them(tmp_path, text, value):
    f = tmp_path / "m.yaml"
    f.write_text(f"resolution: {text}\n")
    assert load_yaml(f, "map YAML", IapfError)["resolution"] == value


def test_a_ros_map_with_resolution_5e_minus_2(tmp_path):
    (tmp_path / "m.pgm").write_bytes(PGM)
    (tmp_path / "m.yaml").write_text(ROS.format(image="m.pgm").replace("0.5", "5e-2"))
    assert read_ros_map(tmp_path / "m.yaml").resolution == 0.05


@pytest.mark.parametrize(
    "text",
    [
        "image: [m.pgm\nresolution: 0.5\n",
        "a: {b: [1, 2}\n",
        "a: b: c\n",
        "- a\nb: c\n",
        "\t- tab\n",
        "a: 'unclosed\n",
        "&x [*y]\n",
        "{[1]: 2}\n",
    ],
)
def test_invalid_yaml_is_one_line_naming_the_place(tmp_path, text):
    f = tmp_path / "m.yaml"
    f.write_text(text)
    with pytest.raises(MapError) as err:
        read_ros_map(f)
    assert "\n" not in str(err.value) and str(err.value).startswith(f"{f}: ")


@pytest.mark.parametrize(
    "text",
    [
        "image: a.pgm\nresolution: 0.5\nimage: b.pgm\n",
        "poses: []\nother: {x: 1, x: 2}\n",
    ],
)
def test_a_yaml_key_given_twice_is_refused_naming_both_lines(tmp_path, text):
    # PyYAML keeps the last of the two, yaml-cpp (map_server) the first: neither is right
    f = tmp_path / "m.yaml"
    f.write_text(text)
    key, lines = ("image", "1 and 3") if text.startswith("image") else ("x", "2 and 2")
    message = re.escape(f"{f}: not valid YAML: key {key!r} given twice (lines {lines})")
    with pytest.raises(IapfError, match=message):
        load_yaml(f, "path YAML", IapfError)


def test_a_utf8_byte_order_mark_is_no_part_of_the_text(tmp_path):
    f = tmp_path / "c.toml"
    f.write_bytes(b"\xef\xbb\xbf[planner]\neta = 4\n")
    assert load_toml(f, "config TOML", IapfError) == {"planner": {"eta": 4}}


def test_recording_refuses_writing_over_any_spelling_of_an_input(tmp_path):
    f = tmp_path / "in.toml"
    f.write_text("x = 1\n")
    os.symlink(f, tmp_path / "link.toml")
    os.link(f, tmp_path / "hard.toml")
    with recording_inputs():
        load_toml(tmp_path / "link.toml", "config TOML", IapfError)
        for other in (f, tmp_path / "hard.toml", tmp_path / "." / "in.toml"):
            with pytest.raises(IapfError, match="is an input of this command"):
                check_not_input(other, "--out")
        check_not_input(tmp_path / "new.csv", "--out")  # nothing there: fine
    check_not_input(f, "--out")  # outside the block nothing is recorded


def test_not_a_regular_file_words():
    assert not_a_regular_file(__file__) is None
    assert not_a_regular_file("/") == "is a directory, not a regular file"
    assert not_a_regular_file("a\x00b").startswith("cannot be opened")
    assert np.isfinite(limits.MAX_TEXT_BYTES)


@pytest.mark.parametrize("kind", ["fifo", "link-to-dev-zero", "folder"])
@pytest.mark.parametrize("name", ["records.csv", "manifest.json", ".lock"])
def test_a_results_folder_holds_only_regular_files(tmp_path, kind, name, capsys):
    from iapf.cli import main

    out = tmp_path / "r"
    out.mkdir()
    if name != "manifest.json":  # a manifest, so that records.csv is read, not refused
        assert (
            main(
                [
                    "bench",
                    "run",
                    "builtin:gnron",
                    "--methods",
                    "apf",
                    "--workers",
                    "0",
                    "--progress",
                    "off",
                    "--out",
                    str(out),
                ]
            )
            == 0
        )
        (out / name).unlink()
    _make(kind, out / name)
    for args in (
        [
            "bench",
            "run",
            "builtin:gnron",
            "--methods",
            "apf",
            "--workers",
            "0",
            "--progress",
            "off",
            "--out",
            str(out),
        ],
        ["bench", "summarize", str(out), "--no-report"],
    ):
        if args[1] == "summarize" and name != "records.csv":
            continue
        assert main(args) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and re.search(PROBLEM[kind].split(",")[0], err[0]), err
