"""The JPS+ jump table gives, for every cell, move and goal, what the scan would find."""

from __future__ import annotations

import numba
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.search.core import pad_free
from iapf.search.jps import _scan
from iapf.search.jumptable import build_table, table_jump

from .test_astar import parse


@numba.njit
def _mismatches(free, table, cols, goals) -> int:
    """Cells, moves and goals where the table's jump differs from the scan's."""
    bad = 0
    for goal in goals:
        gr, gc = goal // cols, goal % cols
        for node in range(free.size):
            if not free[node]:
                continue
            r, c = node // cols, node % cols
            for k in range(8):
                looked_up = table_jump(table, node, r, c, k, gr, gc, cols)
                if looked_up != _scan(free, node, k, goal, cols):
                    bad += 1
    return bad


def padded(occ: np.ndarray) -> tuple[np.ndarray, int, int]:
    rows, cols = occ.shape[0] + 2, occ.shape[1] + 2
    free = np.empty(rows * cols, dtype=np.bool_)
    pad_free(occ, free)
    return free, rows, cols


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 14), st.integers(1, 14), st.floats(0.0, 0.5), st.integers(0, 2**32 - 1))
def test_table_equals_scan_for_every_cell_move_and_goal(rows, cols, density, seed) -> None:
    occ = np.random.default_rng(seed).random((rows, cols)) < density
    free, r, c = padded(occ)
    table = build_table(free, r, c)
    goals = np.flatnonzero(free)
    assert _mismatches(free, table, c, goals) == 0


def test_distances_by_hand() -> None:
    occ, _ = parse(
        """
        ....
        .#..
        ....
        """
    )
    free, rows, cols = padded(occ)
    table = build_table(free, rows, cols)
    node = 1 * cols + 1  # the top-left cell, (0, 0)
    # right: (0, 1) is not a jump point (the wall below it starts there); (0, 2) is: the
    # wall below, (1, 1), ended just behind it
    assert table[8 * node + 3] == 2
    # down: likewise (2, 0), past the end of the wall (1, 1) beside it
    assert table[8 * node + 1] == 2
    # from (0, 3) down: (1, 3), (2, 3), then the border, and no wall ends beside them
    assert table[8 * (1 * cols + 4) + 1] == -2
    # down-right: blocked by (1, 1)
    assert table[8 * node + 7] == 0
    # left and up: the border at once
    assert table[8 * node + 2] == 0 and table[8 * node + 0] == 0
