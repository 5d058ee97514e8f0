"""Jump Point Search on 8-connected grids without corner cutting.

JPS (Harabor and Grastien, 2011) is A* that expands only *jump points*: from each node it
scans straight lines and diagonals, skipping every cell whose optimal paths are symmetric
to one through the scanning direction, and stops where a path may have to turn. With no
corner cutting (the MovingAI rule of :mod:`iapf.gridsearch`) a diagonal step needs both
orthogonal neighbours free, so diagonal scans have no forced neighbours of their own: a
diagonal scan stops where one of its two straight sub-scans finds something, and a
straight scan stops just past the end of a wall beside it (where the way round opens up).
Costs and paths are those of :func:`iapf.astar`: optimal, as the tests check against A*,
Dijkstra and the MovingAI optimal lengths. Its jump points are the turning points of the
path, the paper's natural intermediate targets.

The same search runs on precomputed jump distances (:mod:`iapf.jumptable`, which
:class:`iapf.GridSearch` builds once per grid) instead of scans, with the same result.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .gridsearch import (
    INVALID_GOAL,
    INVALID_START,
    NO_PATH,
    OVERFLOW,
    REACHED,
    SHARED_POOL,
    GridPath,
    as_cell,
    as_heuristic,
    as_occupied,
    run,
)
from .heap import lowest_set_bit, radix_full, radix_key, radix_pop, radix_push, radix_start
from .jumptable import DC, DR, table_jump
from .landmarks import alt_bound
from .nrtfree import refcount_free
from .searchcore import (
    LOW,
    MARK,
    f_key,
    g_less,
    g_of,
    g_step,
    g_value,
    h_value,
    row_of,
    set_node,
    set_word,
    trace,
    word_of,
)

__all__ = ["jps"]

NO_TABLE = np.zeros(0, dtype=np.int32)
NO_DIST = np.zeros(0, dtype=np.float64)
ALT_GAIN = 1.02  # landmark bounds are used when, at the start, they beat h by this factor


@refcount_free
def _scan_straight(free: NDArray[np.bool_], node: int, step: int, side: int, goal: int) -> int:
    """Scan from ``node`` along ``step`` (orthogonal); ``side`` is the perpendicular offset.

    Returns the jump point reached, or -1 when the scan runs into a blocked cell.
    """
    n = node
    while True:
        n += step
        if not free[n]:
            return -1
        if n == goal:
            return n
        # a wall beside us ended just behind: from here the robot may turn round its end
        if (free[n + side] and not free[n + side - step]) or (
            free[n - side] and not free[n - side - step]
        ):
            return n


@refcount_free
def _scan_diagonal(free: NDArray[np.bool_], node: int, vert: int, horiz: int, goal: int) -> int:
    """Scan diagonally by ``vert + horiz``; -1 when no jump point lies on the diagonal."""
    n = node
    while True:
        if not (free[n + vert] and free[n + horiz] and free[n + vert + horiz]):
            return -1  # the diagonal step would be blocked or cut a corner
        n += vert + horiz
        if n == goal:
            return n
        if _scan_straight(free, n, horiz, vert, goal) != -1:
            return n
        if _scan_straight(free, n, vert, horiz, goal) != -1:
            return n


@refcount_free
def _scan(free: NDArray[np.bool_], node: int, k: int, goal: int, cols: int) -> tuple[int, int]:
    """The jump along move ``k`` by scanning: ``(jump point, steps)`` or ``(-1, 0)``."""
    v, h = DR[k] * cols, DC[k]
    if k >= 4:
        jp = _scan_diagonal(free, node, v, h, goal)
    else:
        jp = _scan_straight(free, node, v + h, cols if h != 0 else 1, goal)
    if jp == -1:
        return -1, 0
    return jp, abs(jp - node) // abs(v + h)


@refcount_free
def _move(sr: int, sc: int) -> int:
    """The index (order of ``DR``/``DC``) of the move by ``sr`` rows and ``sc`` columns."""
    if sr == 0:
        return 2 if sc < 0 else 3
    if sc == 0:
        return 0 if sr < 0 else 1
    return 4 + 2 * (sr > 0) + (sc > 0)


@refcount_free
def _successors(free: NDArray[np.bool_], node: int, cols: int, sr: int, sc: int) -> int:
    """The moves worth scanning from a node entered along (sr, sc), as a bit mask.

    Diagonal arrival: the diagonal and its two straight parts. Straight arrival: ahead,
    and towards a side only where that side is *forced* -- its cell is free but the one
    behind it blocked (the end of a wall we just passed): the side and the diagonal
    forward to it. Where the cell behind is free, the path round that side through the
    cell behind is as short, so it is left to the scans from behind.
    """
    if sr != 0 and sc != 0:
        return (1 << _move(sr, 0)) | (1 << _move(0, sc)) | (1 << _move(sr, sc))
    back = -(sr * cols + sc)  # one cell back along the arrival
    moves = 1 << _move(sr, sc)
    for side in (-1, 1):
        offset = side if sr != 0 else side * cols
        if free[node + offset] and not free[node + offset + back]:
            if sr != 0:
                moves |= (1 << _move(0, side)) | (1 << _move(sr, side))
            else:
                moves |= (1 << _move(side, 0)) | (1 << _move(side, sc))
    return moves


def kernel(octile: bool, landmarks: bool) -> Callable[..., int]:
    """The compiled JPS for one heuristic, with or without landmark bounds.

    ``(free, cols, start, goal, table, dist, count, rec, gen, ent, nodes, heads) ->
    expanded`` over the padded flat free mask; parents link jump points. The scans are
    walked when ``table`` is empty, else looked up in it (:mod:`iapf.jumptable`). With
    ``landmarks``, h is the larger of the heuristic and the ``count`` landmark bounds of
    ``dist`` (:mod:`iapf.landmarks`). Returns -1 when the heap ran out of room. Node
    records, costs and keys: :mod:`iapf.searchcore`.
    """

    @refcount_free
    def jps_kernel(free, cols, start, goal, table, dist, count, rec, gen, ent, nodes, heads):
        opened = gen << 32
        closed = opened + MARK
        inv = 1.0 / cols
        gr, gc = goal // cols, goal % cols
        set_node(rec, start, 0, opened | start)
        key = f_key(0, abs(start // cols - gr), abs(start % cols - gc), octile)
        state = radix_push(ent, nodes, heads, radix_start(heads), key, start)
        live = 1
        expanded = 0
        while live > 0:
            node, state = radix_pop(ent, nodes, heads, state)
            live -= 1
            word = word_of(rec, node)
            if word >= closed:
                continue
            set_word(rec, node, word + MARK)
            expanded += 1
            if node == goal:
                break
            gn = g_of(rec, node)
            r = row_of(node, inv)
            c = node - r * cols
            todo = 255  # the start scans every way; a jump point only the canonical ones
            if node != start:
                p = word & LOW
                pr = row_of(p, inv)
                pc = p - pr * cols
                todo = _successors(free, node, cols, (r > pr) - (r < pr), (c > pc) - (c < pc))
            while todo:
                k = lowest_set_bit(np.uint64(todo))
                todo &= todo - 1
                if table.size > 0:
                    jp, steps = table_jump(table, node, r, c, k, gr, gc, cols)
                else:
                    jp, steps = _scan(free, node, k, goal, cols)
                if jp == -1:
                    continue
                word = word_of(rec, jp)
                if word >= closed:
                    continue
                cand = g_step(gn, steps, k >= 4, octile)
                if word < opened or g_less(cand, g_of(rec, jp), octile):
                    if radix_full(ent, state):
                        return -1
                    set_node(rec, jp, cand, opened | node)
                    dr, dc = abs(r + steps * DR[k] - gr), abs(c + steps * DC[k] - gc)
                    if landmarks:
                        h = max(h_value(dr, dc, octile), alt_bound(dist, count, jp, goal))
                        key = radix_key(g_value(cand, octile) + h)
                    else:
                        key = f_key(cand, dr, dc, octile)
                    state = radix_push(ent, nodes, heads, state, key, jp)
                    live += 1
        return expanded

    return jps_kernel


_KERNELS = ((kernel(False, False), kernel(False, True)), (kernel(True, False), kernel(True, True)))
_euclidean, _euclidean_alt = _KERNELS[0]
_octile, _octile_alt = _KERNELS[1]


@numba.njit(cache=True, nogil=True)
def search(free, cols, start, goal, octile, table, dist, count, rec, gen, ent, nodes, heads):
    """JPS from ``start`` to ``goal``: ``(code, expanded, cells, cost)`` as astar.search.

    ``table`` (jump distances) and ``dist`` (landmark distances, ``count`` a cell) may be
    empty.
    """
    none = np.empty((0, 2), dtype=np.int64)
    if not free[start]:
        return INVALID_START, 0, none, math.inf
    if not free[goal]:
        return INVALID_GOAL, 0, none, math.inf
    args = (free, cols, start, goal, table, dist, count, rec, gen, ent, nodes, heads)
    if count > 0:
        # the landmark bounds cost a look-up per push: worth it only where they beat the
        # heuristic, as round walls (rooms); on open maps the heuristic is close already
        dr, dc = abs(start // cols - goal // cols), abs(start % cols - goal % cols)
        if alt_bound(dist, count, start, goal) <= ALT_GAIN * h_value(dr, dc, octile):
            count = 0
    if octile:
        expanded = _octile_alt(*args) if count > 0 else _octile(*args)
    else:
        expanded = _euclidean_alt(*args) if count > 0 else _euclidean(*args)
    if expanded < 0:
        return OVERFLOW, 0, none, math.inf
    if rec[2 * goal + 1] < (gen + 1) << 32:
        return NO_PATH, expanded, none, math.inf
    cells, cost = trace(rec, start, goal, cols)
    return REACHED, expanded, cells, cost


def jps(
    occupied: ArrayLike,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    heuristic: str = "octile",
) -> GridPath:
    """Shortest 8-connected path without corner cutting, by Jump Point Search.

    Same arguments and result as :func:`iapf.astar`; ``expanded`` counts jump points. For
    many queries on one grid, :meth:`iapf.GridSearch.jps` looks the scans up in a table
    built once, and is faster still.

    Examples
    --------
    >>> grid = np.array([[0, 0, 0, 0],
    ...                  [0, 1, 1, 0],
    ...                  [0, 0, 0, 0]], dtype=bool)
    >>> p = jps(grid, (1, 0), (1, 3))
    >>> p.cells.tolist(), round(p.cost, 6)
    ([[1, 0], [0, 0], [0, 1], [0, 2], [0, 3], [1, 3]], 5.0)
    """
    octile = as_heuristic(heuristic)
    occ = as_occupied(occupied)
    s = as_cell("start", start, occ.shape)
    g = as_cell("goal", goal, occ.shape)
    cols = occ.shape[1] + 2
    scratch = SHARED_POOL.take((occ.shape[0] + 2) * cols)
    try:
        free = scratch.padded_free(occ)
        flat_s = (s[0] + 1) * cols + s[1] + 1
        flat_g = (g[0] + 1) * cols + g[1] + 1
        return run(search, free, cols, flat_s, flat_g, scratch, octile, NO_TABLE, NO_DIST, 0)
    finally:
        SHARED_POOL.give(scratch)
