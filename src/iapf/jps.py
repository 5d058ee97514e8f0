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
from .heap import radix_pop, radix_push
from .jumptable import DC, DR, table_jump
from .searchcore import LOW, MARK, f_key, g_less, g_step, trace

__all__ = ["jps"]

NO_TABLE = np.zeros(0, dtype=np.int32)


@numba.njit(cache=True, nogil=True)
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


@numba.njit(cache=True, nogil=True)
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


@numba.njit(cache=True, nogil=True)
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


@numba.njit(cache=True, nogil=True)
def _successor(free: NDArray[np.bool_], node: int, dv: int, dh: int, v: int, h: int) -> bool:
    """Whether direction (v, h) is worth scanning from a node entered along (dv, dh).

    Diagonal arrival: the diagonal and its two straight parts. Straight arrival: ahead,
    and towards a side only where that side is *forced* -- its cell is free but the one
    behind it blocked (the end of a wall we just passed). Where the cell behind is free,
    the path round that side through the cell behind is as short, so it is left to the
    scans from behind.
    """
    if dv != 0 and dh != 0:
        return (v == dv and h == 0) or (v == 0 and h == dh) or (v == dv and h == dh)
    if dh != 0:
        if v == 0:
            return h == dh
        return (h == 0 or h == dh) and free[node + v] and not free[node + v - dh]
    if h == 0:
        return v == dv
    return (v == 0 or v == dv) and free[node + h] and not free[node + h - dv]


@numba.njit(cache=True, nogil=True)
def _jps(free, cols, start, goal, octile, table, rec, gen, keys, nodes, nxt, heads) -> int:
    """JPS over the padded flat free mask; parents link jump points.

    Scans when ``table`` is empty, else looks them up in it. Returns the expansions, or -1
    when the heap ran out of room. Node records, costs and keys: :mod:`iapf.searchcore`.
    """
    opened = np.int64(gen) << 32
    closed = opened + MARK
    gr, gc = goal // cols, goal % cols
    heads[:] = -1
    capacity = keys.size
    rec[2 * start] = 0
    rec[2 * start + 1] = opened | start
    last = np.uint64(0)
    key = f_key(0, abs(start // cols - gr), abs(start % cols - gc), octile)
    used, spare = radix_push(keys, nodes, nxt, heads, 0, -1, last, key, start)
    live = 1
    expanded = 0
    while live > 0:
        node, last, spare = radix_pop(keys, nodes, nxt, heads, spare, last)
        live -= 1
        word = rec[2 * node + 1]
        if word >= closed:
            continue
        rec[2 * node + 1] = word + MARK
        expanded += 1
        if node == goal:
            break
        gn = rec[2 * node]
        r, c = node // cols, node % cols
        dv = 0  # the direction we came from, as (vertical, horizontal) unit offsets
        dh = 0
        if node != start:
            p = word & LOW
            pr, pc = p // cols, p % cols
            dv = cols * ((r > pr) - (r < pr))
            dh = (c > pc) - (c < pc)
        for k in range(8):
            if node != start and not _successor(free, node, dv, dh, DR[k] * cols, DC[k]):
                continue
            if table.size > 0:
                jp, steps = table_jump(table, node, r, c, k, gr, gc, cols)
            else:
                jp, steps = _scan(free, node, k, goal, cols)
            if jp == -1:
                continue
            word = rec[2 * jp + 1]
            if word >= closed:
                continue
            cand = g_step(gn, steps, k >= 4, octile)
            if word < opened or g_less(cand, rec[2 * jp], octile):
                if spare < 0 and used == capacity:
                    return -1
                rec[2 * jp] = cand
                rec[2 * jp + 1] = opened | node
                key = f_key(cand, abs(r + steps * DR[k] - gr), abs(c + steps * DC[k] - gc), octile)
                used, spare = radix_push(keys, nodes, nxt, heads, used, spare, last, key, jp)
                live += 1
    return expanded


@numba.njit(cache=True, nogil=True)
def search(free, cols, start, goal, octile, table, rec, gen, keys, nodes, nxt, heads):
    """JPS from ``start`` to ``goal``: ``(code, expanded, cells, cost)`` as astar.search."""
    none = np.empty((0, 2), dtype=np.int64)
    if not free[start]:
        return INVALID_START, 0, none, math.inf
    if not free[goal]:
        return INVALID_GOAL, 0, none, math.inf
    expanded = _jps(free, cols, start, goal, octile, table, rec, gen, keys, nodes, nxt, heads)
    if expanded < 0:
        return OVERFLOW, 0, none, math.inf
    if rec[2 * goal + 1] < (np.int64(gen) + 1) << 32:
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
        return run(search, free, cols, flat_s, flat_g, scratch, octile, NO_TABLE)
    finally:
        SHARED_POOL.give(scratch)
