"""Tests of iapf.astar: exact costs and paths on ASCII maps, and A* against Dijkstra.

Maps: ``#`` blocked, ``.`` free, ``S`` start, ``G`` goal (both free). The maps with an
exact expected path were checked to have a unique shortest path, so the expected cells
do not depend on tie-breaking.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from iapf.errors import ParameterError
from iapf.search.astar import astar
from iapf.search.common import HEURISTICS, GridPath, path_cost, turning_points
from iapf.status import Status

SQRT2 = math.sqrt(2.0)


def parse(art: str) -> tuple[np.ndarray, dict[str, tuple[int, int]]]:
    """Occupancy (True = ``#``) and the ``S``/``G`` cells of an ASCII map."""
    rows = [ln.strip() for ln in art.strip().splitlines()]
    assert len({len(r) for r in rows}) == 1, "ragged map"
    occ = np.array([[ch == "#" for ch in r] for r in rows], dtype=bool)
    marks = {ch: (r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch in "SG"}
    return occ, marks


def draw(occ: np.ndarray, cells: np.ndarray) -> str:
    """The map with the path's cells drawn as ``*``."""
    out = [["#" if b else "." for b in row] for row in occ]
    for r, c in cells:
        out[r][c] = "*"
    return "\n".join("".join(row) for row in out)


def dedent(art: str) -> str:
    return "\n".join(ln.strip() for ln in art.strip().splitlines())


def plan(art: str, heuristic: str = "euclidean") -> tuple[np.ndarray, GridPath]:
    occ, m = parse(art)
    return occ, astar(occ, m["S"], m["G"], heuristic=heuristic)


# --------------------------------------------------------------------------------------
# exact costs and paths


def test_diagonal_staircase_then_straight() -> None:
    occ, p = plan(
        """
        S.######
        ...#####
        #...####
        ##...###
        ###....G
        """
    )
    assert p.status is Status.REACHED and bool(p)
    # 4 diagonal moves down the staircase, then 3 straight: 3 + 4 sqrt(2) = 8.65685...
    assert p.cost == 3 + 4 * SQRT2
    assert p.cells.tolist() == [[0, 0], [1, 1], [2, 2], [3, 3], [4, 4], [4, 5], [4, 6], [4, 7]]
    assert p.cells.dtype == np.int64
    assert draw(occ, p.cells) == dedent(
        """
        *.######
        .*.#####
        #.*.####
        ##.*.###
        ###.****
        """
    )


def test_winding_corridor() -> None:
    occ, p = plan(
        """
        S..#....
        ##.#.##.
        ...#..#G
        .#...##.
        """
    )
    # 15 orthogonal moves; no diagonal is legal at any bend (each would cut a corner)
    assert p.cost == 15.0
    assert draw(occ, p.cells) == dedent(
        """
        ***#****
        ##*#*##*
        ..*#*.#*
        .#***##.
        """
    )
    assert p.cells[0].tolist() == [0, 0] and p.cells[-1].tolist() == [2, 7]
    assert len(p.cells) == 16


def test_spiral_into_a_box() -> None:
    occ, p = plan(
        """
        .....
        .###.
        .#G#.
        .#.#.
        S....
        """
    )
    assert p.cost == 4.0
    assert p.cells.tolist() == [[4, 0], [4, 1], [4, 2], [3, 2], [2, 2]]


def test_docstring_map_goes_round_the_wall() -> None:
    occ, p = plan(
        """
        S..
        ##.
        G..
        """
    )
    # (0, 1) -> (1, 2) would cut the corner of (1, 1): 6 orthogonal moves instead
    assert p.cost == 6.0
    assert p.cells.tolist() == [[0, 0], [0, 1], [0, 2], [1, 2], [2, 2], [2, 1], [2, 0]]


def test_free_diagonal_is_taken() -> None:
    occ, p = plan(
        """
        S.
        .G
        """
    )
    assert p.cost == SQRT2
    assert p.cells.tolist() == [[0, 0], [1, 1]]


def test_start_equals_goal() -> None:
    occ = np.zeros((3, 3), bool)
    p = astar(occ, (1, 1), (1, 1))
    assert p.status is Status.REACHED
    assert p.cells.tolist() == [[1, 1]]
    assert p.cost == 0.0


# --------------------------------------------------------------------------------------
# no corner cutting


def test_squeeze_between_two_blocked_cells_is_refused() -> None:
    occ, p = plan(
        """
        S#
        #G
        """
    )
    assert p.status is Status.NO_PATH


def test_diagonal_past_one_blocked_corner_is_refused() -> None:
    occ, p = plan(
        """
        S#
        .G
        """
    )
    # not (0,0) -> (1,1) directly (sqrt 2) but round the corner: 2
    assert p.cost == 2.0
    assert p.cells.tolist() == [[0, 0], [1, 0], [1, 1]]
    occ, p = plan(
        """
        S#.
        ..G
        """
    )
    assert p.cost == 3.0
    assert p.cells.tolist() == [[0, 0], [1, 0], [1, 1], [1, 2]]


def test_diagonal_wall_touching_at_corners_separates() -> None:
    # the blocked cells touch only at corners; with corner cutting there would be gaps
    occ, p = plan(
        """
        S......
        ......#
        .....#.
        ....#..
        ...#...
        ..#...G
        """
    )
    assert p.status is Status.NO_PATH
    assert not p
    assert p.cost == math.inf


# --------------------------------------------------------------------------------------
# failures: statuses and errors


def test_unreachable_goal() -> None:
    occ, p = plan(
        """
        S.#..
        ..#.G
        ..#..
        """
    )
    assert p.status is Status.NO_PATH
    assert bool(p) is False
    assert p.cost == math.inf
    assert p.cells.shape == (0, 2)
    assert p.cells.dtype == np.int64
    # the search looked at every cell it could reach: the 6 left of the wall
    assert p.expanded == 6


def test_blocked_start_and_goal() -> None:
    occ = parse(
        """
        #..
        ...
        ..#
        """
    )[0]
    p = astar(occ, (0, 0), (1, 1))
    assert p.status is Status.INVALID_START
    assert not p and p.cost == math.inf and p.cells.shape == (0, 2)
    p = astar(occ, (1, 1), (2, 2))
    assert p.status is Status.INVALID_GOAL
    assert not p and p.cost == math.inf and p.cells.shape == (0, 2)
    # both blocked: the start is reported
    assert astar(occ, (0, 0), (2, 2)).status is Status.INVALID_START


def test_out_of_grid_start_and_goal_raise() -> None:
    occ = np.zeros((3, 4), bool)
    with pytest.raises(
        ParameterError, match=r"start \(3, 0\) lies outside the grid of shape \(3, 4\)"
    ):
        astar(occ, (3, 0), (0, 0))
    with pytest.raises(ParameterError, match=r"goal \(0, -1\) lies outside the grid"):
        astar(occ, (0, 0), (0, -1))
    with pytest.raises(ParameterError, match=r"start must be a \(row, col\) pair"):
        astar(occ, (0, 0, 0), (0, 0))


def test_bad_heuristic_raises() -> None:
    with pytest.raises(ParameterError, match=r"heuristic must be one of .*'manhattan'"):
        astar(np.zeros((2, 2), bool), (0, 0), (1, 1), heuristic="manhattan")


def test_bad_occupancy_raises() -> None:
    with pytest.raises(ParameterError, match=r"non-empty 2-D array, got shape \(4,\)"):
        astar(np.zeros(4, bool), (0, 0), (0, 1))
    with pytest.raises(ParameterError, match=r"bool \(or 0/1\) array, got dtype float64"):
        astar(np.zeros((2, 2)), (0, 0), (1, 1))
    with pytest.raises(ParameterError, match=r"bool \(or 0/1\) array"):
        astar(np.full((2, 2), 2), (0, 0), (1, 1))
    # 0/1 integers are accepted
    assert astar(np.array([[0, 1], [0, 0]]), (0, 0), (1, 1)).cost == 2.0


# --------------------------------------------------------------------------------------
# heuristics


MAPS = [
    """
    S..#....
    ##.#.##.
    ...#..#G
    .#...##.
    """,
    """
    S.......
    .######.
    .#....#.
    .#.##.#.
    ...#G.#.
    """,
    """
    S.........
    ..#####...
    ......#...
    ####..#...
    ......#..G
    """,
]


@pytest.mark.parametrize("art", MAPS)
def test_heuristics_give_equal_costs(art: str) -> None:
    costs = {h: plan(art, h)[1].cost for h in HEURISTICS}
    assert costs["euclidean"] == costs["octile"]
    assert math.isfinite(costs["euclidean"])


def test_heuristics_on_an_open_grid() -> None:
    # 10 x 10 free: (0, 0) -> (9, 6): 6 diagonal + 3 straight
    occ = np.zeros((10, 10), bool)
    for h in HEURISTICS:
        assert astar(occ, (0, 0), (9, 6), heuristic=h).cost == 3 + 6 * SQRT2


def test_default_heuristic_is_octile() -> None:
    occ, m = parse(MAPS[1])
    assert same_path(astar(occ, m["S"], m["G"]), astar(occ, m["S"], m["G"], heuristic="octile"))


# Paths of the Euclidean A* feed the planner's targets: they must not change with the
# search's internals. These maps have several shortest paths; the first cells below are
# what the Euclidean A* returned before the scratch buffers, the radix heap and the octile
# search were reworked (revision 58a928e), and what it must keep returning.
EUCLIDEAN_PATHS = [
    (
        """
        S.......
        ...##...
        ...##...
        .......G
        """,
        [[0, 0], [1, 1], [2, 1], [3, 2], [3, 3], [3, 4], [3, 5], [3, 6], [3, 7]],
        [[0, 0], [1, 1], [2, 2], [3, 2], [3, 3], [3, 4], [3, 5], [3, 6], [3, 7]],
    ),
    (
        """
        S.........
        .##.......
        .##..###..
        .....###..
        .........G
        """,
        [
            [0, 0],
            [0, 1],
            [0, 2],
            [0, 3],
            [1, 4],
            [1, 5],
            [1, 6],
            [1, 7],
            [1, 8],
            [2, 8],
            [3, 9],
            [4, 9],
        ],  # fmt: skip
        [
            [0, 0],
            [0, 1],
            [0, 2],
            [0, 3],
            [1, 4],
            [1, 5],
            [1, 6],
            [1, 7],
            [1, 8],
            [2, 9],
            [3, 9],
            [4, 9],
        ],  # fmt: skip
    ),
    (
        """
        ..........
        .S..#.....
        ....#.....
        ....#...G.
        ..........
        """,
        [[1, 1], [1, 2], [0, 3], [0, 4], [0, 5], [1, 6], [2, 7], [3, 8]],
        [[1, 1], [0, 2], [0, 3], [0, 4], [0, 5], [1, 6], [2, 7], [3, 8]],
    ),
]


@pytest.mark.parametrize(("art", "euclidean", "other"), EUCLIDEAN_PATHS)
def test_euclidean_paths_are_those_of_earlier_versions(art, euclidean, other) -> None:
    occ, p = plan(art, "euclidean")
    assert p.cells.tolist() == euclidean
    # ``other`` is another shortest path (the one an earlier octile search took): the
    # Euclidean cells above are a choice among several, not the only answer
    assert other != euclidean and path_cost(other) == p.cost
    assert_valid_path(occ, GridPath(p.status, np.array(other), p.cost), p.cells[0], p.cells[-1])
    _, q = plan(art, "octile")
    assert q.cost == p.cost


def same_path(a: GridPath, b: GridPath) -> bool:
    return a.status is b.status and a.cells.tolist() == b.cells.tolist() and a.cost == b.cost


# --------------------------------------------------------------------------------------
# turning_points and path_cost


def test_turning_points_examples() -> None:
    # straight line: only the ends
    assert turning_points([[0, 0], [0, 1], [0, 2], [0, 3]]).tolist() == [[0, 0], [0, 3]]
    # an L: the corner
    assert turning_points([[0, 0], [0, 1], [0, 2], [1, 2], [2, 2]]).tolist() == [
        [0, 0],
        [0, 2],
        [2, 2],
    ]
    # straight, diagonal, straight: both bends
    assert turning_points([[0, 0], [0, 1], [0, 2], [1, 3], [2, 4], [3, 4]]).tolist() == [
        [0, 0],
        [0, 2],
        [2, 4],
        [3, 4],
    ]
    # a zig-zag turns at every cell
    zig = [[0, 0], [0, 1], [1, 2], [1, 3], [2, 4]]
    assert turning_points(zig).tolist() == zig
    # one or two cells come back as they are; an empty path stays empty with shape (0, 2)
    assert turning_points([[4, 5]]).tolist() == [[4, 5]]
    assert turning_points([[4, 5], [5, 6]]).tolist() == [[4, 5], [5, 6]]
    assert turning_points(np.empty((0, 2), np.int64)).shape == (0, 2)


def test_turning_points_of_an_astar_path() -> None:
    occ, p = plan(
        """
        S.######
        ...#####
        #...####
        ##...###
        ###....G
        """
    )
    assert turning_points(p.cells).tolist() == [[0, 0], [4, 4], [4, 7]]


def test_path_cost_exact() -> None:
    # orthogonal, diagonal, diagonal, orthogonal, orthogonal: 3 + 2 sqrt(2)
    assert path_cost([[0, 0], [0, 1], [1, 2], [2, 3], [2, 4], [2, 5]]) == 3 + 2 * SQRT2
    assert path_cost([[0, 0], [1, 1], [2, 2]]) == 2 * SQRT2
    assert path_cost([[3, 3], [2, 3], [1, 3]]) == 2.0
    assert path_cost([[3, 3]]) == 0.0
    assert path_cost(np.empty((0, 2))) == 0.0


# --------------------------------------------------------------------------------------
# property: A* cost equals Dijkstra on an explicit no-corner-cutting graph


def reference_distances(occ: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    """Shortest 8-connected distances from ``start`` without corner cutting (scipy Dijkstra).

    Orthogonal edges join two free neighbours; a diagonal edge of a 2 x 2 block exists only
    when all four cells of the block are free (both ends and both corners).
    """
    h, w = occ.shape
    free = ~occ
    idx = np.arange(h * w).reshape(h, w)
    src, dst, wt = [], [], []

    def add(mask: np.ndarray, a: np.ndarray, b: np.ndarray, cost: float) -> None:
        src.append(a[mask])
        dst.append(b[mask])
        wt.append(np.full(np.count_nonzero(mask), cost))

    add(free[:, :-1] & free[:, 1:], idx[:, :-1], idx[:, 1:], 1.0)  # right
    add(free[:-1, :] & free[1:, :], idx[:-1, :], idx[1:, :], 1.0)  # down
    block = free[:-1, :-1] & free[:-1, 1:] & free[1:, :-1] & free[1:, 1:]
    add(block, idx[:-1, :-1], idx[1:, 1:], SQRT2)  # down-right
    add(block, idx[:-1, 1:], idx[1:, :-1], SQRT2)  # down-left
    graph = coo_matrix(
        (np.concatenate(wt), (np.concatenate(src), np.concatenate(dst))), shape=(h * w, h * w)
    ).tocsr()
    return dijkstra(graph, directed=False, indices=start[0] * w + start[1]).reshape(h, w)


def assert_valid_path(occ: np.ndarray, p: GridPath, start, goal) -> None:
    cells = p.cells
    assert cells[0].tolist() == list(start) and cells[-1].tolist() == list(goal)
    assert not occ[cells[:, 0], cells[:, 1]].any(), "path through a blocked cell"
    d = np.diff(cells, axis=0)
    assert (np.abs(d).max(axis=1) == 1).all(), "consecutive cells not adjacent"
    diag = (d[:, 0] != 0) & (d[:, 1] != 0)
    r, c = cells[:-1][diag].T
    nr, nc = cells[1:][diag].T
    assert not occ[r, nc].any() and not occ[nr, c].any(), "corner cut"
    assert p.cost == path_cost(cells)


@st.composite
def problems(draw_):
    rows = draw_(st.integers(1, 30))
    cols = draw_(st.integers(1, 30))
    density = draw_(st.floats(0.0, 0.4))
    seed = draw_(st.integers(0, 2**32 - 1))
    start = (draw_(st.integers(0, rows - 1)), draw_(st.integers(0, cols - 1)))
    goal = (draw_(st.integers(0, rows - 1)), draw_(st.integers(0, cols - 1)))
    occ = np.random.default_rng(seed).random((rows, cols)) < density
    occ[start] = False
    occ[goal] = False
    return occ, start, goal


@settings(max_examples=150, deadline=None)
@given(problems(), st.sampled_from(HEURISTICS))
def test_astar_matches_dijkstra(problem, heuristic) -> None:
    occ, start, goal = problem
    p = astar(occ, start, goal, heuristic=heuristic)
    ref = reference_distances(occ, start)[goal]
    if math.isinf(ref):
        assert p.status is Status.NO_PATH
        assert p.cost == math.inf and p.cells.shape == (0, 2)
        return
    assert p.status is Status.REACHED
    assert p.cost == pytest.approx(ref, rel=1e-12, abs=1e-12)
    assert_valid_path(occ, p, start, goal)


def test_reference_graph_on_a_hand_map() -> None:
    # guard for the reference itself: the corner rule of the maps above
    occ, m = parse(
        """
        S#.
        ..G
        """
    )
    d = reference_distances(occ, m["S"])
    assert d[m["G"]] == 3.0
    assert d[1, 1] == 2.0
    assert d[0, 2] == 4.0  # (1,1) -> (0,2) would cut the corner of (0,1)
