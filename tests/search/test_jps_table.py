"""Tests of the jump table iapf.jps keeps for the last grid: the same answers as scanning,
and a grid changed in place is searched as it is now."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import iapf
from iapf.io.movingai import read_map, read_scen
from iapf.search import jps as jps_module
from iapf.search.common import HEURISTICS, SHARED_POOL, GridPath

DATA = Path(__file__).parents[1] / "data" / "movingai"


def answer(p: GridPath) -> tuple:
    return p.status, p.cells.tolist(), p.cost, p.expanded


@pytest.fixture
def table_at_once(monkeypatch: pytest.MonkeyPatch) -> None:
    """The table is built at the first search on a grid."""
    monkeypatch.setattr(jps_module, "TABLE_BUILD_S_PER_CELL", 0.0)


@pytest.fixture
def never_a_table(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(jps_module, "TABLE_BUILD_S_PER_CELL", float("inf"))


def kept_table() -> object:
    """The jump table of the scratch that the next iapf.jps call takes."""
    return SHARED_POOL.spare[-1].table if SHARED_POOL.spare else None


def queries(occ: np.ndarray, count: int, seed: int) -> list[tuple[tuple[int, int], ...]]:
    rng = np.random.default_rng(seed)
    free = np.argwhere(~occ)
    picks = rng.integers(len(free), size=(count, 2))
    return [(tuple(map(int, free[a])), tuple(map(int, free[b]))) for a, b in picks]


def test_the_table_answers_as_the_scans_do(monkeypatch: pytest.MonkeyPatch) -> None:
    grids = [read_map(DATA / "8room_000.map").occupied, read_map(DATA / "arena2.map").occupied]
    rng = np.random.default_rng(3)
    grids += [rng.random((31, 45)) < p for p in (0.1, 0.3, 0.45)]
    for i, occ in enumerate(grids):
        asked = queries(occ, 12, i)
        monkeypatch.setattr(jps_module, "TABLE_BUILD_S_PER_CELL", float("inf"))
        scanned = [answer(iapf.jps(occ, s, g, heuristic=h)) for s, g in asked for h in HEURISTICS]
        assert kept_table() is None
        monkeypatch.setattr(jps_module, "TABLE_BUILD_S_PER_CELL", 0.0)
        iapf.jps(occ, *asked[0])  # builds the table first
        assert kept_table() is not None
        tabled = [answer(iapf.jps(occ, s, g, heuristic=h)) for s, g in asked for h in HEURISTICS]
        assert tabled == scanned


@pytest.mark.usefixtures("table_at_once")
def test_benchmark_lengths_with_the_table() -> None:
    occ = read_map(DATA / "16room_000.map").occupied
    entries = read_scen(DATA / "16room_000.sample.scen")
    iapf.jps(occ, entries[0].start, entries[0].goal)
    assert kept_table() is not None
    bad = [
        e.line
        for e in entries
        if abs(iapf.jps(occ, e.start, e.goal).cost - e.optimal) > e.tolerance()
    ]
    assert bad == []


@pytest.mark.usefixtures("table_at_once")
@pytest.mark.parametrize(("cell", "other_gap"), [((0, 4), (6, 4)), ((6, 4), (0, 4))])
def test_a_grid_changed_in_place_is_searched_as_it_is_now(cell, other_gap) -> None:
    occ = np.zeros((7, 9), dtype=bool)
    occ[1:6, 4] = True  # a wall with a gap at the top and one at the bottom
    start, goal = (3, 0), (3, 8)
    before = iapf.jps(occ, start, goal)
    assert kept_table() is not None
    occ[cell] = True  # the same array, one gap closed
    after = iapf.jps(occ, start, goal)
    assert answer(after) == answer(iapf.jps(occ.copy(), start, goal))
    assert after.cost == before.cost  # round the other end, as far
    assert list(other_gap) in after.cells.tolist() and list(cell) not in after.cells.tolist()
    occ[other_gap] = True
    assert iapf.jps(occ, start, goal).status is iapf.Status.NO_PATH


@pytest.mark.usefixtures("table_at_once")
def test_a_change_in_the_last_cells_is_seen() -> None:
    # 7 x 9 = 63 cells: the last 7 are compared one by one, not in words of 8
    occ = np.zeros((7, 9), dtype=bool)
    assert iapf.jps(occ, (0, 0), (6, 8)).status is iapf.Status.REACHED
    assert kept_table() is not None
    occ[6, 8] = True
    assert iapf.jps(occ, (0, 0), (6, 8)).status is iapf.Status.INVALID_GOAL
    occ[6, 8] = False
    assert iapf.jps(occ, (0, 0), (6, 8)).cost == pytest.approx(6 * 2**0.5 + 2)


@pytest.mark.usefixtures("table_at_once")
def test_another_grid_of_the_same_shape_drops_the_table() -> None:
    a = np.zeros((20, 20), dtype=bool)
    b = a.copy()
    b[:19, 10] = True
    pa = iapf.jps(a, (0, 0), (0, 19))
    assert pa.cost == 19.0
    pb = iapf.jps(b, (0, 0), (0, 19))
    assert answer(pb) == answer(iapf.GridSearch(b, landmarks=0).jps((0, 0), (0, 19)))
    assert pb.cost > 19.0


@pytest.mark.usefixtures("never_a_table")
def test_scanning_searches_build_no_table() -> None:
    occ = np.zeros((30, 30), dtype=bool)
    for _ in range(3):
        iapf.jps(occ, (0, 0), (29, 29))
    assert kept_table() is None


def test_one_or_two_queries_build_no_table() -> None:
    # whatever the searches cost, each counts at most half of the table's build
    occ = read_map(DATA / "8room_000.map").occupied
    SHARED_POOL.spare.clear()
    for s, g in queries(occ, 2, 7):
        iapf.jps(occ, s, g)
    assert kept_table() is None
