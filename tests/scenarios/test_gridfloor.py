"""Tests of iapf.scenarios.gridfloor: seeded indoor grids and their start/goal pairs."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from iapf.errors import ParameterError
from iapf.scenarios.gridfloor import indoor_grid, query_pairs, room_sides
from iapf.search.astar import astar
from iapf.status import Status

FOUR = ndimage.generate_binary_structure(2, 1)


def longest_run(line: np.ndarray) -> int:
    """Length of the longest run of True in a 1-D bool array."""
    padded = np.concatenate([[False], line, [False]]).astype(np.int8)
    edges = np.flatnonzero(np.diff(padded))
    return int((edges[1::2] - edges[::2]).max(initial=0))


def test_same_seed_same_floor_other_seed_other_floor():
    a = indoor_grid(3, 128)
    assert np.array_equal(a, indoor_grid(3, 128))
    assert not np.array_equal(a, indoor_grid(4, 128))


@pytest.mark.parametrize("size", [64, 128, 512])
def test_outer_wall_closed_and_interior_walls_present(size):
    occ = indoor_grid(0, size)
    assert occ.shape == (size, size) and occ.dtype == np.bool_
    assert occ[0].all() and occ[-1].all() and occ[:, 0].all() and occ[:, -1].all()
    smallest, _ = room_sides(size)
    inner_rows = [longest_run(occ[r, 1:-1]) for r in range(1, size - 1)]
    inner_cols = [longest_run(occ[1:-1, c]) for c in range(1, size - 1)]
    assert max(inner_rows + inner_cols) >= smallest  # a wall, not only furniture
    assert 0.05 < occ.mean() < 0.3


@pytest.mark.parametrize("seed", range(8))
def test_doors_join_every_room_into_one_free_region(seed):
    for size in (64, 128, 256):
        _, count = ndimage.label(~indoor_grid(seed, size), structure=FOUR)
        assert count == 1, (seed, size)


def test_walls_are_one_cell_thick_and_doors_three_to_six_wide():
    occ = indoor_grid(0, 128)
    smallest, _ = room_sides(128)
    # a wall row: many blocked cells in it, and free floor right above and below
    walls = [
        r for r in range(2, 126) if occ[r, 1:-1].mean() > 0.5 and longest_run(occ[r]) >= smallest
    ]
    assert walls
    for r in walls:
        assert not (occ[r - 1].mean() > 0.5 and occ[r + 1].mean() > 0.5), r
    # the gaps of the longest wall row that are clear on both sides are doors
    r = max(walls, key=lambda row: occ[row].sum())
    gap = ~occ[r] & ~occ[r - 1] & ~occ[r + 1]
    padded = np.concatenate([[False], gap, [False]]).astype(np.int8)
    edges = np.flatnonzero(np.diff(padded))
    widths = edges[1::2] - edges[::2]
    assert len(widths) >= 1
    assert widths.min() >= 3 and widths.max() <= 6


def test_size_below_minimum_is_refused():
    with pytest.raises(ParameterError, match="size must be an integer >= 32, got 16"):
        indoor_grid(0, 16)


def test_room_sides_are_capped_on_large_floors():
    assert room_sides(128) == (12, 32)
    assert room_sides(4096) == room_sides(2048) == (18, 48)


@pytest.fixture(scope="module")
def floor_128() -> np.ndarray:
    return indoor_grid(0, 128)


def test_pairs_are_seeded_free_and_far_apart(floor_128):
    pairs = query_pairs(floor_128, 20, seed=5)
    assert pairs == query_pairs(floor_128, 20, seed=5)
    assert pairs != query_pairs(floor_128, 20, seed=6)
    assert len(pairs) == 20
    for s, g in pairs:
        assert not floor_128[s] and not floor_128[g]
        assert abs(s[0] - g[0]) + abs(s[1] - g[1]) >= 128 // 4


def test_pairs_are_reachable_without_corner_cutting(floor_128):
    for s, g in query_pairs(floor_128, 10, seed=0):
        path = astar(floor_128, s, g)
        assert path.status is Status.REACHED, (s, g)
        assert tuple(path.cells[0]) == s and tuple(path.cells[-1]) == g


def test_pairs_stay_in_the_largest_region():
    # left region 3x3 = 9 cells; right region 3x4 = 12 cells, joined only diagonally to
    # nothing: the pairs must all be on the right
    art = """
        #########
        #...#....
        #...#....
        #...#....
        #########
    """
    occ = np.array([[ch == "#" for ch in ln.strip()] for ln in art.strip().splitlines()])
    for s, g in query_pairs(occ, 10, seed=0):
        assert s[1] >= 5 and g[1] >= 5


def test_diagonal_only_contact_does_not_join_regions():
    occ = np.array(
        [
            [0, 0, 1, 1],
            [0, 0, 1, 1],
            [1, 1, 0, 0],
            [1, 1, 0, 0],
        ],
        dtype=bool,
    )
    occ[2:, 2:] = False
    occ[3, 3] = True  # right-bottom region: 3 cells; top-left: 4 cells
    for s, g in query_pairs(occ, 5, seed=2):
        assert max(s) <= 1 and max(g) <= 1


def test_pairs_errors():
    with pytest.raises(ParameterError, match="n must be >= 0, got -1"):
        query_pairs(np.zeros((4, 4), dtype=bool), -1, seed=0)
    with pytest.raises(ParameterError, match="no free cell"):
        query_pairs(np.ones((4, 4), dtype=bool), 1, seed=0)
    assert query_pairs(np.zeros((4, 4), dtype=bool), 0, seed=0) == []
