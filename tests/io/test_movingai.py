"""Tests of iapf.io.movingai on real MovingAI benchmark files, and on malformed ones.

The data in ``tests/data/movingai/`` is a small attributed subset of the benchmark (see the
README there): ``arena2`` with all 910 scenarios, ``8room_000`` and ``16room_000`` with
every 20th scenario. A* must reproduce the files' optimal lengths within
:meth:`ScenEntry.tolerance`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from iapf.errors import MapError
from iapf.io.movingai import ScenEntry, read_map, read_scen
from iapf.search.astar import astar
from iapf.status import Status

DATA = Path(__file__).parents[1] / "data" / "movingai"

# (map, scenario file, scenarios in it)
SETS = [
    ("arena2.map", "arena2.map.scen", 910),
    ("8room_000.map", "8room_000.sample.scen", 107),
    ("16room_000.map", "16room_000.sample.scen", 93),
]


def _blocked_by_hand(path: Path) -> np.ndarray:
    """The map's grid straight from the text: rows after the 'map' line, @OTW blocked."""
    lines = path.read_text().splitlines()
    h = int(lines[1].split()[1])
    assert lines[3] == "map"
    return np.array([[ch in "@OTW" for ch in row] for row in lines[4 : 4 + h]])


# --------------------------------------------------------------------------------------
# read_map


def test_read_map_arena2() -> None:
    g = read_map(DATA / "arena2.map")
    assert g.shape == (209, 281)  # height 209, width 281
    assert g.resolution == 1.0 and g.origin == (0.0, 0.0)
    occ = g.occupied
    assert occ.dtype == np.bool_
    assert occ[0, 0]  # '@'
    assert occ[0, 89]  # 'T': trees are blocked
    assert not occ[2, 91]  # '.'
    assert occ[208, 280]  # 'T', the last cell
    # the file holds 24311 '.', 31147 '@' and 3271 'T'
    assert np.count_nonzero(~occ) == 24311
    assert np.count_nonzero(occ) == 31147 + 3271
    np.testing.assert_array_equal(occ, _blocked_by_hand(DATA / "arena2.map"))


@pytest.mark.parametrize(
    ("name", "free_cells", "blocked_cells", "tree"),
    [
        ("8room_000.map", 206642, 54913 + 589, (1, 481)),
        ("16room_000.map", 231854, 30065 + 225, (177, 385)),
    ],
)
def test_read_map_rooms(name: str, free_cells: int, blocked_cells: int, tree) -> None:
    g = read_map(DATA / name)
    assert g.shape == (512, 512)
    assert np.count_nonzero(~g.occupied) == free_cells
    assert np.count_nonzero(g.occupied) == blocked_cells
    assert g.occupied[0, 0]
    assert g.occupied[tree]
    np.testing.assert_array_equal(g.occupied, _blocked_by_hand(DATA / name))


def test_read_map_resolution() -> None:
    g = read_map(DATA / "arena2.map", resolution=0.05)
    assert g.resolution == 0.05
    assert g.width == pytest.approx(281 * 0.05)
    assert g.height == pytest.approx(209 * 0.05)


def test_read_map_small_with_all_terrain(tmp_path: Path) -> None:
    f = tmp_path / "t.map"
    f.write_text("type octile\nheight 3\nwidth 4\nmap\n.GS@\nOTW.\n....\n")
    occ = read_map(f).occupied.astype(int).tolist()
    assert occ == [[0, 0, 0, 1], [1, 1, 1, 0], [0, 0, 0, 0]]


def test_read_map_crlf(tmp_path: Path) -> None:
    f = tmp_path / "crlf.map"
    f.write_bytes(b"type octile\r\nheight 2\r\nwidth 2\r\nmap\r\n.@\r\n..\r\n")
    assert read_map(f).occupied.astype(int).tolist() == [[0, 1], [0, 0]]


# --------------------------------------------------------------------------------------
# read_scen


def test_read_scen_current_set_fields() -> None:
    entries = read_scen(DATA / "8room_000.sample.scen")
    assert len(entries) == 107
    # file line 2: "0  8room_000.map  512  512  105  484  105  485  1.00000000"
    assert entries[0] == ScenEntry(
        line=2,
        bucket=0,
        width=512,
        height=512,
        start=(484, 105),  # (row, col) = (y, x)
        goal=(485, 105),
        optimal=1.0,
        decimals=8,
    )
    assert entries[0].tolerance() == 1e-4
    # last line: "212 ... 495 496 4 11 848.09754638"
    last = entries[-1]
    assert (last.line, last.bucket, last.start, last.goal) == (108, 212, (496, 495), (11, 4))
    assert last.optimal == 848.09754638
    assert last.tolerance() == 1e-4


def test_read_scen_2011_set_fields() -> None:
    entries = read_scen(DATA / "16room_000.sample.scen")
    assert len(entries) == 93
    # "1  maps/rooms/16room_000.map  512  512  297  4  293  3  4.41421": 6 significant digits
    e = entries[0]
    assert (e.line, e.bucket, e.width, e.height) == (2, 1, 512, 512)
    assert (e.start, e.goal) == ((4, 297), (3, 293))
    assert (e.optimal, e.decimals) == (4.41421, 5)
    assert e.tolerance() == pytest.approx(1e-5 * 4.41421)
    # "185 ... 418 31 21 502 743.512": tolerance grows with the length
    assert entries[-1].optimal == 743.512
    assert entries[-1].tolerance() == pytest.approx(743.512e-5)


def test_tolerance_rules() -> None:
    def entry(optimal: float, decimals: int) -> ScenEntry:
        return ScenEntry(2, 0, 1, 1, (0, 0), (0, 0), optimal, decimals)

    assert entry(848.0, 8).tolerance() == 1e-4
    assert entry(0.5, 5).tolerance() == 1e-5  # max(1, L)
    assert entry(6.0, 0).tolerance() == pytest.approx(6e-5)


@pytest.mark.parametrize(("map_name", "scen_name", "count"), SETS)
def test_scen_matches_its_map(map_name: str, scen_name: str, count: int) -> None:
    g = read_map(DATA / map_name)
    entries = read_scen(DATA / scen_name)
    assert len(entries) == count
    assert [e.line for e in entries] == list(range(2, count + 2))
    for e in entries:
        assert (e.height, e.width) == g.shape
        assert not g.occupied[e.start] and not g.occupied[e.goal]


# --------------------------------------------------------------------------------------
# A* reproduces the optimal lengths


@pytest.mark.parametrize(("map_name", "scen_name", "count"), SETS)
def test_astar_lengths_match_the_benchmark(map_name: str, scen_name: str, count: int) -> None:
    occ = read_map(DATA / map_name).occupied
    misses = []
    for e in read_scen(DATA / scen_name):
        p = astar(occ, e.start, e.goal)
        if p.status is not Status.REACHED or abs(p.cost - e.optimal) > e.tolerance():
            misses.append((e.line, p.status.value, p.cost, e.optimal))
    assert misses == []


def test_trees_must_be_blocked_for_arena2() -> None:
    # the data README: with 'T' passable the reference lengths break; check one case that
    # changes, so that the test above really depends on the terrain rule
    occ = read_map(DATA / "arena2.map").occupied
    raw = (DATA / "arena2.map").read_text().splitlines()[4:]
    walls_only = np.array([[ch == "@" for ch in row] for row in raw])
    changed = 0
    for e in read_scen(DATA / "arena2.map.scen")[::10]:
        if walls_only[e.start] or walls_only[e.goal]:
            continue
        c_trees = astar(occ, e.start, e.goal).cost
        c_open = astar(walls_only, e.start, e.goal).cost
        assert math.isclose(c_trees, e.optimal, abs_tol=e.tolerance())
        changed += abs(c_open - e.optimal) > e.tolerance()
    assert changed > 0


# --------------------------------------------------------------------------------------
# malformed files: MapError naming the file and the line


def _write(tmp_path: Path, name: str, text: str) -> Path:
    f = tmp_path / name
    f.write_text(text)
    return f


def test_map_missing_header_key(tmp_path: Path) -> None:
    f = _write(tmp_path, "nowidth.map", "type octile\nheight 2\nmap\n..\n..\n")
    with pytest.raises(MapError, match=r"nowidth\.map: header lacks 'width'"):
        read_map(f)


def test_map_missing_map_line(tmp_path: Path) -> None:
    f = _write(tmp_path, "nomap.map", "type octile\nheight 1\nwidth 2\n")
    with pytest.raises(MapError, match=r"nomap\.map: missing the 'map' line"):
        read_map(f)


def test_map_bad_header_line(tmp_path: Path) -> None:
    f = _write(tmp_path, "hdr.map", "type octile\nheight 2 3\nwidth 2\nmap\n..\n..\n")
    with pytest.raises(MapError, match=r"hdr\.map:2: expected 'key value' header line"):
        read_map(f)


def test_map_non_integer_size(tmp_path: Path) -> None:
    f = _write(tmp_path, "size.map", "type octile\nheight two\nwidth 2\nmap\n..\n..\n")
    with pytest.raises(MapError, match=r"size\.map: height and width must be integers"):
        read_map(f)
    f = _write(tmp_path, "zero.map", "type octile\nheight 0\nwidth 2\nmap\n")
    with pytest.raises(MapError, match=r"zero\.map: height and width must be > 0, got 0 x 2"):
        read_map(f)


def test_map_wrong_row_length(tmp_path: Path) -> None:
    # line 6 (the second map row) is one character short
    f = _write(tmp_path, "short.map", "type octile\nheight 3\nwidth 3\nmap\n...\n..\n...\n")
    with pytest.raises(MapError, match=r"short\.map:6: expected 3 characters, got 2"):
        read_map(f)


@pytest.mark.parametrize("tail", ["...\n", "...\n\n...\n", "\n\n@@@"])
def test_map_more_rows_than_height_is_refused(tmp_path: Path, tail: str) -> None:
    # read silently before: the rows below height were dropped, the map cut short
    f = tmp_path / "rows.map"
    f.write_text("type octile\nheight 2\nwidth 3\nmap\n...\n.@.\n" + tail)
    line = 7 if not tail.startswith("\n") else 9
    more = tail.count(".") // 3 + tail.count("@") // 3
    message = rf"rows\.map:{line}: the header says height 2, but the map goes on below its row 2 "
    with pytest.raises(MapError, match=message + rf"\({more} more non-empty lines\)"):
        read_map(f)


def test_map_trailing_blank_lines_are_fine(tmp_path: Path) -> None:
    f = tmp_path / "rows.map"
    f.write_text("type octile\nheight 1\nwidth 2\nmap\n.@\n\n\r\n  \n")
    assert read_map(f).occupied.tolist() == [[False, True]]


def test_map_too_few_rows(tmp_path: Path) -> None:
    f = _write(tmp_path, "rows.map", "type octile\nheight 3\nwidth 2\nmap\n..\n..")
    with pytest.raises(MapError, match=r"rows\.map: expected 3 map rows, found 2"):
        read_map(f)


def test_map_unknown_terrain(tmp_path: Path) -> None:
    f = _write(tmp_path, "terrain.map", "type octile\nheight 2\nwidth 3\nmap\n...\n.x#\n")
    with pytest.raises(MapError, match=r"terrain\.map:6: unknown terrain characters \['#', 'x'\]"):
        read_map(f)


def test_map_unreadable(tmp_path: Path) -> None:
    with pytest.raises(MapError, match=r"absent\.map: cannot read MovingAI map"):
        read_map(tmp_path / "absent.map")
    f = tmp_path / "binary.map"
    f.write_bytes(b"type octile\nheight 1\nwidth 1\nmap\n\xff\n")
    with pytest.raises(MapError, match=r"binary\.map: cannot read"):
        read_map(f)


SCEN_LINE = "0\tm.map\t4\t3\t0\t1\t2\t2\t2.41421356"


def test_scen_bad_field_count(tmp_path: Path) -> None:
    bad = "0\tm.map\t4\t3\t0\t1\t2\t2"  # 8 fields
    f = _write(tmp_path, "count.scen", f"version 1\n{SCEN_LINE}\n{bad}\n")
    with pytest.raises(MapError, match=r"count\.scen:3: expected 9 tab-separated fields, got 8"):
        read_scen(f)


def test_scen_non_numeric_field(tmp_path: Path) -> None:
    bad = "0\tm.map\t4\t3\tzero\t1\t2\t2\t2.41421356"
    f = _write(tmp_path, "num.scen", f"version 1\n{SCEN_LINE}\n\n{bad}\n")
    # line 3 is blank and skipped; the bad line is line 4
    with pytest.raises(MapError, match=r"num\.scen:4: fields 1, 3-8 must be integers"):
        read_scen(f)
    bad = "0\tm.map\t4\t3\t0\t1\t2\t2\tlong"
    f = _write(tmp_path, "opt.scen", f"version 1\n{bad}\n")
    with pytest.raises(MapError, match=r"opt\.scen:2: fields 1, 3-8 must be integers and 9 a"):
        read_scen(f)


@pytest.mark.parametrize("value", ["-1.0", "nan", "inf"])
def test_scen_bad_optimal_length(tmp_path: Path, value: str) -> None:
    f = _write(tmp_path, "len.scen", f"version 1\n0\tm.map\t4\t3\t0\t1\t2\t2\t{value}\n")
    with pytest.raises(MapError, match=rf"len\.scen:2: optimal length must be .*got {value}"):
        read_scen(f)


def test_scen_missing_version(tmp_path: Path) -> None:
    f = _write(tmp_path, "nover.scen", f"{SCEN_LINE}\n")
    with pytest.raises(MapError, match=r"nover\.scen:1: expected 'version 1'"):
        read_scen(f)
    f = _write(tmp_path, "empty.scen", "")
    with pytest.raises(MapError, match=r"empty\.scen:1: expected 'version 1'"):
        read_scen(f)


def test_scen_extra_columns_and_crlf(tmp_path: Path) -> None:
    f = tmp_path / "extra.scen"
    f.write_bytes(f"version 1\r\n{SCEN_LINE}\textra\r\n".encode())
    (e,) = read_scen(f)
    assert (e.start, e.goal, e.optimal, e.decimals) == ((1, 0), (2, 2), 2.41421356, 8)
