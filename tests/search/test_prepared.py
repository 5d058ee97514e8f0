"""Tests of iapf.GridSearch: many queries on one grid built once.

Costs against scipy's Dijkstra and against iapf.astar / iapf.jps on random grids, exact
paths on ASCII maps (``#`` blocked, ``S`` start, ``G`` goal; maps with a unique shortest
path, so the cells do not depend on tie-breaking), statuses, errors, reuse of one instance
(its buffers are never cleared, so every answer is compared with a fresh instance's),
immutability, threads, and the MovingAI optimal lengths.
"""

from __future__ import annotations

import math
import threading
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import iapf
from iapf import GridSearch
from iapf.errors import ParameterError
from iapf.io.movingai import read_map, read_scen
from iapf.search.common import HEURISTICS
from iapf.search.core import MAX_GENERATION
from iapf.status import Status

from .test_astar import MAPS, assert_valid_path, parse, problems, reference_distances

DATA = Path(__file__).parents[1] / "data" / "movingai"
SQRT2 = math.sqrt(2.0)


def same(a: iapf.GridPath, b: iapf.GridPath) -> bool:
    """Two results agree in every field."""
    return (
        a.status is b.status
        and np.array_equal(a.cells, b.cells)
        and a.cost == b.cost
        and a.expanded == b.expanded
    )


# --------------------------------------------------------------------------------------
# exact answers on small maps


def test_staircase_exact_path_both_searches() -> None:
    occ, m = parse(
        """
        S.######
        ...#####
        #...####
        ##...###
        ###....G
        """
    )
    gs = GridSearch(occ)
    want = [[0, 0], [1, 1], [2, 2], [3, 3], [4, 4], [4, 5], [4, 6], [4, 7]]
    for p in (gs.astar(m["S"], m["G"]), gs.jps(m["S"], m["G"])):
        assert p.status is Status.REACHED and bool(p)
        assert p.cost == 3 + 4 * SQRT2  # exact: 3 straight and 4 diagonal moves
        assert p.cells.tolist() == want
        assert p.cells.dtype == np.int64


def test_winding_corridor_and_box() -> None:
    occ, m = parse(
        """
        S..#....
        ##.#.##.
        ...#..#G
        .#...##.
        """
    )
    gs = GridSearch(occ)
    for p in (gs.astar(m["S"], m["G"]), gs.jps(m["S"], m["G"])):
        assert p.cost == 15.0 and len(p.cells) == 16
    occ, m = parse(
        """
        .....
        .###.
        .#G#.
        .#.#.
        S....
        """
    )
    gs = GridSearch(occ)
    for p in (gs.astar(m["S"], m["G"]), gs.jps(m["S"], m["G"])):
        assert p.cells.tolist() == [[4, 0], [4, 1], [4, 2], [3, 2], [2, 2]]
        assert p.cost == 4.0


def test_no_corner_cutting() -> None:
    occ, m = parse(
        """
        S#.
        ..G
        """
    )
    gs = GridSearch(occ)
    for p in (gs.astar(m["S"], m["G"]), gs.jps(m["S"], m["G"])):
        assert p.cells.tolist() == [[0, 0], [1, 0], [1, 1], [1, 2]]  # not (0,0)->(1,1)
        assert p.cost == 3.0
    squeeze, _ = parse(
        """
        .#
        #.
        """
    )
    gs = GridSearch(squeeze)
    assert gs.astar((0, 0), (1, 1)).status is Status.NO_PATH
    assert gs.jps((0, 0), (1, 1)).status is Status.NO_PATH


def test_diagonal_wall_touching_at_corners_separates() -> None:
    occ, m = parse(
        """
        S......
        ......#
        .....#.
        ....#..
        ...#...
        ..#...G
        """
    )
    gs = GridSearch(occ)
    for heuristic in HEURISTICS:
        for p in (gs.astar(m["S"], m["G"], heuristic=heuristic), gs.jps(m["S"], m["G"])):
            assert p.status is Status.NO_PATH and not p
            assert p.cost == math.inf and p.cells.shape == (0, 2)


def test_statuses() -> None:
    occ, _ = parse(
        """
        #..
        ...
        ..#
        """
    )
    gs = GridSearch(occ)
    for search in (gs.astar, gs.jps):
        p = search((0, 0), (1, 1))
        assert p.status is Status.INVALID_START and not p and p.cost == math.inf
        assert p.cells.shape == (0, 2) and p.cells.dtype == np.int64
        assert search((1, 1), (2, 2)).status is Status.INVALID_GOAL
        assert search((0, 0), (2, 2)).status is Status.INVALID_START  # start reported first
        p = search((1, 1), (1, 1))
        assert p.status is Status.REACHED and p.cost == 0.0 and p.cells.tolist() == [[1, 1]]
    walled, m = parse(
        """
        S.#..
        ..#.G
        ..#..
        """
    )
    p = GridSearch(walled).astar(m["S"], m["G"])
    assert p.status is Status.NO_PATH and p.expanded == 6  # every cell left of the wall


def test_all_blocked_grid() -> None:
    gs = GridSearch(np.ones((3, 4), dtype=bool))
    assert gs.landmarks == 0
    assert gs.jps((0, 0), (2, 3)).status is Status.INVALID_START
    assert gs.astar((1, 1), (2, 3)).status is Status.INVALID_START


# --------------------------------------------------------------------------------------
# bad input


def test_errors_name_the_problem() -> None:
    gs = GridSearch(np.zeros((3, 4), dtype=bool))
    with pytest.raises(ParameterError, match=r"start \(3, 0\) lies outside the grid of shape"):
        gs.astar((3, 0), (0, 0))
    with pytest.raises(ParameterError, match=r"goal \(0, -1\) lies outside the grid"):
        gs.jps((0, 0), (0, -1))
    with pytest.raises(ParameterError, match=r"start must be a \(row, col\) pair, got"):
        gs.jps((0, 0, 0), (0, 0))
    with pytest.raises(ParameterError, match=r"goal must be a \(row, col\) pair, got 'ab'"):
        gs.astar((0, 0), "ab")
    with pytest.raises(ParameterError, match=r"heuristic must be one of .*'manhattan'"):
        gs.astar((0, 0), (1, 1), heuristic="manhattan")
    with pytest.raises(ParameterError, match=r"heuristic must be one of"):
        gs.jps((0, 0), (1, 1), heuristic="Octile")


def test_bad_grid_and_landmarks() -> None:
    with pytest.raises(ParameterError, match=r"non-empty 2-D array, got shape \(4,\)"):
        GridSearch(np.zeros(4, dtype=bool))
    with pytest.raises(ParameterError, match=r"non-empty 2-D array, got shape \(0, 3\)"):
        GridSearch(np.zeros((0, 3), dtype=bool))
    with pytest.raises(ParameterError, match=r"bool \(or 0/1\) array, got dtype float64"):
        GridSearch(np.zeros((2, 2)))
    with pytest.raises(ParameterError, match=r"landmarks must be None or an int >= 0, got -1"):
        GridSearch(np.zeros((2, 2), dtype=bool), landmarks=-1)
    with pytest.raises(ParameterError, match=r"landmarks must be None or an int >= 0, got 2.5"):
        GridSearch(np.zeros((2, 2), dtype=bool), landmarks=2.5)  # type: ignore[arg-type]
    # 0/1 integers and numpy cells are accepted
    gs = GridSearch(np.array([[0, 1], [0, 0]]))
    assert gs.astar(np.array([0, 0]), (np.int64(1), np.int32(1))).cost == 2.0


# --------------------------------------------------------------------------------------
# an immutable value


def test_the_grid_is_copied_and_read_only() -> None:
    occ = np.zeros((4, 6), dtype=bool)
    gs = GridSearch(occ)
    occ[:, 3] = True  # a wall added afterwards does not reach the search
    assert gs.astar((0, 0), (0, 5)).cost == 5.0
    assert not gs.occupied.any() and gs.shape == (4, 6)
    with pytest.raises(ValueError, match="read-only"):
        gs.occupied[0, 0] = True
    with pytest.raises(AttributeError, match="immutable"):
        gs.landmarks = 3  # type: ignore[misc]
    with pytest.raises(AttributeError, match="immutable"):
        gs.anything = 1  # type: ignore[attr-defined]
    assert "4x6 cells, 0 blocked" in repr(gs)
    assert gs.nbytes > occ.nbytes


# --------------------------------------------------------------------------------------
# against the references


@settings(max_examples=150, deadline=None)
@given(problems(), st.sampled_from(HEURISTICS))
def test_costs_match_dijkstra(problem, heuristic) -> None:
    occ, start, goal = problem
    ref = reference_distances(occ, start)[goal]
    gs = GridSearch(occ)
    for p in (gs.astar(start, goal, heuristic=heuristic), gs.jps(start, goal, heuristic=heuristic)):
        if math.isinf(ref):
            assert p.status is Status.NO_PATH and p.cells.shape == (0, 2)
            continue
        assert p.status is Status.REACHED
        assert p.cost == pytest.approx(ref, rel=1e-12, abs=1e-12)
        assert_valid_path(occ, p, start, goal)  # adjacent steps, no corner cut, exact cost


@settings(max_examples=100, deadline=None)
@given(problems(), st.sampled_from(HEURISTICS))
def test_same_answers_as_the_functions(problem, heuristic) -> None:
    occ, start, goal = problem
    assert same(
        GridSearch(occ).astar(start, goal, heuristic=heuristic),
        iapf.astar(occ, start, goal, heuristic=heuristic),
    )
    # without landmarks, the jump table gives exactly the scanning search's answer
    assert same(
        GridSearch(occ, landmarks=0).jps(start, goal, heuristic=heuristic),
        iapf.jps(occ, start, goal, heuristic=heuristic),
    )


@pytest.mark.parametrize("art", MAPS)
def test_jps_expands_fewer_nodes(art: str) -> None:
    occ, m = parse(art)
    gs = GridSearch(occ)
    a, j = gs.astar(m["S"], m["G"]), gs.jps(m["S"], m["G"])
    assert j.cost == a.cost and j.expanded < a.expanded


# --------------------------------------------------------------------------------------
# one instance, many queries: the buffers are reused without clearing


def random_grid(seed: int, shape=(40, 50), density=0.3) -> np.ndarray:
    return np.random.default_rng(seed).random(shape) < density


def random_queries(occ: np.ndarray, count: int, seed: int) -> list:
    rng = np.random.default_rng(seed)
    free = np.argwhere(~occ)
    out = []
    for _ in range(count):
        s, g = (tuple(int(v) for v in free[i]) for i in rng.integers(len(free), size=2))
        out.append((s, g))
    out.append(((0, 0), (1, 1)))  # maybe invalid, maybe blocked: every status in the mix
    return out


def test_repeated_queries_equal_fresh_instances() -> None:
    occ = random_grid(1)
    queries = random_queries(occ, 60, 2)
    gs = GridSearch(occ)
    answers = [
        (gs.astar(s, g), gs.jps(s, g), gs.astar(s, g, heuristic="euclidean")) for s, g in queries
    ]
    assert {a.status for a, _, _ in answers} >= {Status.REACHED, Status.NO_PATH}
    for (s, g), (a, j, e) in zip(queries, answers, strict=True):
        fresh = GridSearch(occ)
        assert same(a, fresh.astar(s, g))
        assert same(j, GridSearch(occ).jps(s, g))
        assert same(e, GridSearch(occ).astar(s, g, heuristic="euclidean"))
    # and the same queries again, in reverse order, on the used instance
    for (s, g), (a, j, _) in zip(reversed(queries), reversed(answers), strict=True):
        assert same(gs.astar(s, g), a) and same(gs.jps(s, g), j)


def test_generation_wrap_around_clears_the_marks() -> None:
    occ = random_grid(3, (20, 20), 0.2)
    queries = random_queries(occ, 10, 4)
    gs = GridSearch(occ)
    before = [gs.astar(s, g) for s, g in queries]
    (scratch,) = gs._pool.spare  # white box: the one scratch this instance has used
    scratch.gen = MAX_GENERATION - 3  # the next searches cross the wrap-around
    after = [gs.astar(s, g) for s, g in queries]
    assert scratch.gen < 100  # the marks were cleared and counting restarted
    assert all(same(a, b) for a, b in zip(before, after, strict=True))


def test_a_full_heap_grows_and_the_search_runs_again() -> None:
    occ = np.zeros((30, 30), dtype=bool)
    gs = GridSearch(occ)
    want = gs.astar((0, 0), (29, 17))
    (scratch,) = gs._pool.spare
    scratch.grow_heap(2)  # far too small: the first run overflows
    got = gs.astar((0, 0), (29, 17))
    assert same(got, want) and scratch.nodes.size > 2


def test_threads_share_one_instance() -> None:
    occ = random_grid(5, (60, 60), 0.25)
    queries = random_queries(occ, 40, 6)
    gs = GridSearch(occ)
    want = [(gs.astar(s, g), gs.jps(s, g)) for s, g in queries]
    got: dict[int, list] = {}
    barrier = threading.Barrier(4)

    def work(k: int) -> None:
        barrier.wait()
        got[k] = [(gs.astar(s, g), gs.jps(s, g)) for s, g in queries]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in range(4):
        for (a, j), (a2, j2) in zip(want, got[k], strict=True):
            assert same(a, a2) and same(j, j2)


# --------------------------------------------------------------------------------------
# MovingAI optimal lengths


@pytest.mark.parametrize(
    "map_name,scen_name",
    [
        ("arena2.map", "arena2.map.scen"),
        ("8room_000.map", "8room_000.sample.scen"),
        ("16room_000.map", "16room_000.sample.scen"),
    ],
)
def test_lengths_match_the_benchmark(map_name: str, scen_name: str) -> None:
    grid = read_map(DATA / map_name)
    gs = GridSearch(grid.occupied)
    entries = read_scen(DATA / scen_name)
    assert gs.landmarks > 0

    def off(p: iapf.GridPath, e) -> bool:
        return abs(p.cost - e.optimal) > e.tolerance()

    bad_jps = [e.line for e in entries if off(gs.jps(e.start, e.goal), e)]
    some = entries[::5]
    bad_astar = [e.line for e in some if off(gs.astar(e.start, e.goal), e)]
    assert bad_jps == [] and bad_astar == []
