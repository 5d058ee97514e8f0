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
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .gridsearch import GridPath, heuristic_cost, run_search
from .heap import radix_key, radix_new, radix_pop, radix_push

__all__ = ["jps"]


@numba.njit(cache=True)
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


@numba.njit(cache=True)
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


@numba.njit(cache=True)
def _search(
    free: NDArray[np.bool_],
    cols: int,
    start: int,
    goal: int,
    octile: bool,
    closed: NDArray[np.bool_],
    g: NDArray[np.float64],
    parent: NDArray[np.int32],
    capacity: int,
) -> int:
    """JPS over the flat, padded free mask; ``parent`` links jump points. See astar._search."""
    verts = np.array([-cols, cols, 0, 0, -cols, -cols, cols, cols])
    horizs = np.array([0, 0, -1, 1, -1, 1, -1, 1])
    keys, nodes, nxt, heads = radix_new(capacity)
    scratch = np.zeros(1)
    last = np.uint64(0)
    parent[start] = -1
    used = radix_push(
        keys,
        nodes,
        nxt,
        heads,
        0,
        last,
        radix_key(scratch, heuristic_cost(start, goal, cols, octile)),
        start,
    )
    live = 1
    expanded = 0
    while live > 0:
        node, last = radix_pop(keys, nodes, nxt, heads, last)
        live -= 1
        if closed[node]:
            continue
        closed[node] = True
        expanded += 1
        if node == goal:
            break
        gn = g[node]
        p = parent[node]
        # the direction we came from, as (vertical, horizontal) unit offsets
        dv = 0
        dh = 0
        if p >= 0:
            pr, pc = p // cols, p % cols
            nr, nc = node // cols, node % cols
            dv = cols * ((nr > pr) - (nr < pr))
            dh = (nc > pc) - (nc < pc)
        for k in range(8):
            v = verts[k]
            h = horizs[k]
            if p >= 0 and not _successor(free, node, dv, dh, v, h):
                continue
            if v != 0 and h != 0:
                jp = _scan_diagonal(free, node, v, h, goal)
            else:
                step = v + h
                jp = _scan_straight(free, node, step, cols if h != 0 else 1, goal)
            if jp == -1 or closed[jp]:
                continue
            # jump points lie on a straight line or a diagonal from the node
            steps = abs(jp - node) // abs(v + h)
            cand = gn + (steps * 1.4142135623730951 if v != 0 and h != 0 else float(steps))
            old = g[jp]
            if old == 0.0 or cand < old:
                if used == capacity:
                    return -1
                g[jp] = cand
                parent[jp] = node
                key = radix_key(scratch, cand + heuristic_cost(jp, goal, cols, octile))
                used = radix_push(keys, nodes, nxt, heads, used, last, key, jp)
                live += 1
    return expanded


@numba.njit(cache=True)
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


@numba.njit(cache=True)
def _trace_jumps(parent: NDArray[np.int32], start: int, goal: int, cols: int) -> NDArray[np.int64]:
    """Every cell (row, col) of the unpadded grid along the jump points, start to goal."""
    length = 1
    node = goal
    while node != start:
        p = parent[node]
        length += max(abs(node // cols - p // cols), abs(node % cols - p % cols))
        node = p
    cells = np.empty((length, 2), dtype=np.int64)
    i = length - 1
    node = goal
    cells[i, 0] = node // cols - 1
    cells[i, 1] = node % cols - 1
    while node != start:
        p = parent[node]
        r, c = node // cols, node % cols
        pr, pc = p // cols, p % cols
        sr = (pr > r) - (pr < r)
        sc = (pc > c) - (pc < c)
        while r != pr or c != pc:
            r += sr
            c += sc
            i -= 1
            cells[i, 0] = r - 1
            cells[i, 1] = c - 1
        node = p
    return cells


def jps(
    occupied: ArrayLike,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    heuristic: str = "octile",
) -> GridPath:
    """Shortest 8-connected path without corner cutting, by Jump Point Search.

    Same arguments and result as :func:`iapf.astar`; ``expanded`` counts jump points.

    Examples
    --------
    >>> grid = np.array([[0, 0, 0, 0],
    ...                  [0, 1, 1, 0],
    ...                  [0, 0, 0, 0]], dtype=bool)
    >>> p = jps(grid, (1, 0), (1, 3))
    >>> p.cells.tolist(), round(p.cost, 6)
    ([[1, 0], [0, 0], [0, 1], [0, 2], [0, 3], [1, 3]], 5.0)
    """
    return run_search(occupied, start, goal, heuristic, _search, _trace_jumps)
