"""Free regions of a grid: the cells a search can reach from each other."""

import numpy as np
import pytest
from scipy import ndimage

from iapf.search.astar import astar
from iapf.search.components import free_regions


def test_labels_blocked_cells_and_numbers_regions_in_scan_order():
    occ = np.array(
        [
            [0, 1, 0, 0],
            [0, 1, 1, 0],
            [0, 0, 1, 0],
            [1, 1, 1, 0],
        ],
        dtype=bool,
    )
    assert free_regions(occ).tolist() == [
        [0, -1, 1, 1],
        [0, -1, -1, 1],
        [0, 0, -1, 1],
        [-1, -1, -1, 1],
    ]


def test_a_diagonal_gap_parts_two_regions_as_the_search_does():
    occ = np.array([[0, 1], [1, 0]], dtype=bool)  # no corner cutting: no path
    labels = free_regions(occ)
    assert labels[0, 0] != labels[1, 1]
    assert not astar(occ, (0, 0), (1, 1))


def test_a_u_shaped_region_joined_from_below_is_one_region():
    occ = np.array([[0, 1, 0], [0, 1, 0], [0, 0, 0]], dtype=bool)
    assert free_regions(occ).tolist() == [[0, -1, 0], [0, -1, 0], [0, 0, 0]]


@pytest.mark.parametrize("seed", range(6))
def test_the_same_partition_as_4_connected_labelling_and_as_the_search(seed):
    rng = np.random.default_rng(seed)
    rows, cols = rng.integers(1, 30, 2)
    occ = rng.random((rows, cols)) < 0.45
    labels = free_regions(occ)
    expected, count = ndimage.label(~occ)
    assert ((labels < 0) == occ).all()
    pairs = set(zip(labels[~occ].tolist(), expected[~occ].tolist(), strict=True))
    assert len(pairs) == count == len(set(labels[~occ].tolist()))
    assert sorted(set(labels[~occ].tolist())) == list(range(count))
    free = np.argwhere(~occ)
    for _ in range(20):
        a, b = free[rng.integers(len(free), size=2)]
        found = bool(astar(occ, tuple(a), tuple(b)))
        assert found == (labels[tuple(a)] == labels[tuple(b)])


def test_a_grid_with_no_free_cell_has_no_region():
    assert free_regions(np.ones((2, 3), bool)).tolist() == [[-1] * 3] * 2
