"""Tests of iapf.jps: the same optimal costs as A* and Dijkstra, valid no-corner-cut paths."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import iapf
from iapf.io.movingai import read_map, read_scen
from iapf.search.common import HEURISTICS, path_cost
from iapf.status import Status

from .test_astar import MAPS, assert_valid_path, parse, problems, reference_distances

DATA = Path(__file__).parents[1] / "data" / "movingai"


@pytest.mark.parametrize("art", MAPS)
def test_same_cost_as_astar_on_hand_maps(art: str) -> None:
    occ, m = parse(art)
    a = iapf.astar(occ, m["S"], m["G"])
    j = iapf.jps(occ, m["S"], m["G"])
    assert j.cost == a.cost
    assert_valid_path(occ, j, m["S"], m["G"])
    assert j.expanded < a.expanded  # jump points only


def test_open_grid_jumps_straight_to_the_goal() -> None:
    occ = np.zeros((50, 50), bool)
    p = iapf.jps(occ, (0, 0), (49, 30))
    assert p.cost == pytest.approx(30 * math.sqrt(2) + 19)
    assert p.expanded <= 3
    assert len(p.cells) == 50


def test_statuses_and_errors() -> None:
    occ, m = parse(
        """
        S#.
        ##G
        """
    )
    assert iapf.jps(occ, m["S"], m["G"]).status is Status.NO_PATH
    assert iapf.jps(occ, (0, 1), m["G"]).status is Status.INVALID_START
    assert iapf.jps(occ, m["S"], (1, 1)).status is Status.INVALID_GOAL
    assert iapf.jps(occ, m["S"], m["S"]).cost == 0.0
    with pytest.raises(iapf.ParameterError, match="goal"):
        iapf.jps(occ, m["S"], (5, 5))


def test_squeeze_past_corners_is_refused() -> None:
    occ, m = parse(
        """
        S#..
        #...
        ...G
        """
    )
    assert iapf.jps(occ, m["S"], m["G"]).status is Status.NO_PATH


@settings(max_examples=300, deadline=None)
@given(problems(), st.sampled_from(HEURISTICS))
def test_jps_matches_dijkstra(problem, heuristic) -> None:
    occ, start, goal = problem
    p = iapf.jps(occ, start, goal, heuristic=heuristic)
    ref = reference_distances(occ, start)[goal]
    if math.isinf(ref):
        assert p.status is Status.NO_PATH and p.cells.shape == (0, 2)
        return
    assert p.status is Status.REACHED
    assert p.cost == pytest.approx(ref, rel=1e-12, abs=1e-12)
    assert_valid_path(occ, p, start, goal)


@pytest.mark.parametrize(
    "map_name,scen_name",
    [
        ("arena2.map", "arena2.map.scen"),
        ("8room_000.map", "8room_000.sample.scen"),
        ("16room_000.map", "16room_000.sample.scen"),
    ],
)
def test_jps_lengths_match_the_benchmark(map_name: str, scen_name: str) -> None:
    grid = read_map(DATA / map_name)
    bad = [
        e.line
        for e in read_scen(DATA / scen_name)
        if abs(iapf.jps(grid.occupied, e.start, e.goal).cost - e.optimal) > e.tolerance()
    ]
    assert bad == []


# With global_planner="jps" the planner's targets come from the Euclidean JPS: its paths
# must not change with the search's internals. Several shortest paths exist here; the
# Euclidean cells are those of revision 58a928e, before the rework of the kernels.
@pytest.mark.parametrize(
    ("art", "euclidean", "other"),
    [
        (
            """
            #..##....
            .........
            S#.##....
            ....#...G
            ........#
            """,
            [[2, 0], [3, 0], [4, 1], [4, 2], [4, 3], [4, 4], [4, 5], [3, 6], [3, 7], [3, 8]],
            [[2, 0], [1, 0], [1, 1], [1, 2], [1, 3], [1, 4], [1, 5], [2, 6], [3, 7], [3, 8]],
        ),
        (
            """
            .........
            .........
            S.#....#G
            .........
            ........#
            """,
            [[2, 0], [3, 1], [3, 2], [3, 3], [3, 4], [3, 5], [3, 6], [3, 7], [3, 8], [2, 8]],
            [[2, 0], [1, 1], [1, 2], [1, 3], [1, 4], [1, 5], [1, 6], [1, 7], [1, 8], [2, 8]],
        ),
    ],
)
def test_euclidean_paths_are_those_of_earlier_versions(art, euclidean, other) -> None:
    occ, m = parse(art)
    e = iapf.jps(occ, m["S"], m["G"], heuristic="euclidean")
    assert e.cells.tolist() == euclidean
    # ``other`` is another shortest path: the Euclidean cells are a choice among several
    assert other != euclidean and path_cost(other) == e.cost
    assert iapf.jps(occ, m["S"], m["G"]).cost == e.cost
    # the jump table of GridSearch (without landmarks) gives the same cells
    gs = iapf.GridSearch(occ, landmarks=0)
    assert gs.jps(m["S"], m["G"], heuristic="euclidean").cells.tolist() == euclidean
