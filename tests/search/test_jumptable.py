"""The JPS+ jump table gives, for every cell, move and goal, what the scan would find."""

from __future__ import annotations

import math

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
                scanned = _scan(free, node, r, c, k, goal, gr, gc, cols, 0.0, math.inf, True)
                if looked_up != scanned:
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


def test_straight_limit_by_hand() -> None:
    from iapf.search.jps import UNBOUNDED, _straight_limit

    assert _straight_limit(0.0, math.inf, 5, 0) == UNBOUNDED
    # the goal 3 ahead on the line, bound 3: every step up to it may be on a 3-path
    assert _straight_limit(0.0, 3.0, 3, 0) == 3
    # goal 1 ahead and 1 aside, bound sqrt(2): f(k) >= k + max(1, |1 - k|): k <= 0.41
    assert _straight_limit(0.0, math.sqrt(2.0), 1, 1) == 0
    # away from the goal (1 behind), bound 1: the first step already costs f >= 1 + 2
    assert _straight_limit(0.0, 1.0, -1, 0) == 0
    # a node dearer than the bound scans nothing
    assert _straight_limit(5.0, 4.0, 10, 0) == -1


@numba.njit
def _bound_errors(free, cols, goals, g, bound) -> int:
    """Moves where the bounded scan differs from the unbounded one other than by leaving
    out a jump point that lies beyond the bound (by the octile f)."""
    bad = 0
    for goal in goals:
        gr, gc = goal // cols, goal % cols
        for node in range(free.size):
            if not free[node]:
                continue
            r, c = node // cols, node % cols
            for k in range(8):
                full = _scan(free, node, r, c, k, goal, gr, gc, cols, g, math.inf, True)
                cut = _scan(free, node, r, c, k, goal, gr, gc, cols, g, bound, True)
                if cut[0] == full[0]:
                    continue
                if cut[0] != -1 or full[0] == -1:
                    bad += 1
                    continue
                jr, jc = full[0] // cols, full[0] % cols
                dr, dc = abs(jr - gr), abs(jc - gc)
                step = math.sqrt(2.0) if k >= 4 else 1.0
                f = g + full[1] * step + max(dr, dc) + (math.sqrt(2.0) - 1) * min(dr, dc)
                if f <= bound:
                    bad += 1
    return bad


@settings(max_examples=40, deadline=None)
@given(
    st.integers(1, 12),
    st.integers(1, 12),
    st.floats(0.0, 0.4),
    st.integers(0, 2**32 - 1),
    st.floats(0.0, 4.0),
    st.floats(0.0, 12.0),
)
def test_a_cost_bound_only_prunes_what_lies_beyond_it(rows, cols, density, seed, g, bound):
    occ = np.random.default_rng(seed).random((rows, cols)) < density
    free, _, c = padded(occ)
    assert _bound_errors(free, c, np.flatnonzero(free), g, bound) == 0
