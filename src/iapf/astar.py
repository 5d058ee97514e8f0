"""A* on 8-connected occupancy grids, and the turning points of its paths.

Moves: see :mod:`iapf.gridsearch` (no corner cutting, the MovingAI rule). Heuristics:
``"euclidean"`` (the paper's) and ``"octile"``; both are admissible and consistent, so
both return optimal paths. The search itself is one compiled kernel over plain arrays.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .gridsearch import (
    HEURISTICS,
    GridPath,
    heuristic_cost,
    path_cost,
    run_search,
    trace,
)
from .heap import radix_key, radix_new, radix_pop, radix_push

__all__ = ["GridPath", "astar", "turning_points", "path_cost", "HEURISTICS"]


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
    """A* over the flat, padded free mask; fills ``parent``; returns the expansions.

    The mask has a blocked border, so no neighbour test needs a bounds check. ``g`` and
    ``closed`` must be zero on entry: a zero g means "not reached yet" (only the start has
    a true g of 0, and it is closed before any neighbour could be relaxed to it), so both
    come from calloc'd memory that costs nothing until touched. Returns -1 when
    ``capacity`` pushes were not enough (the caller retries with more).
    """
    offsets = np.array([-cols, cols, -1, 1, -cols - 1, -cols + 1, cols - 1, cols + 1])
    keys, nodes, nxt, heads = radix_new(capacity)
    scratch = np.zeros(1)
    last = np.uint64(0)
    g[start] = 0.0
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
            continue  # a stale entry: the node was pushed again with a better g
        closed[node] = True
        expanded += 1
        if node == goal:
            break
        gn = g[node]
        for k in range(8):
            nb = node + offsets[k]
            if not free[nb] or closed[nb]:
                continue
            if k >= 4:
                side = offsets[2 + (k & 1)]  # the horizontal part of the diagonal
                if not (free[node + side] and free[nb - side]):
                    continue  # no corner cutting: both orthogonal neighbours must be free
                cand = gn + 1.4142135623730951
            else:
                cand = gn + 1.0
            old = g[nb]
            if old == 0.0 or cand < old:
                if used == capacity:
                    return -1
                g[nb] = cand
                parent[nb] = node
                key = radix_key(scratch, cand + heuristic_cost(nb, goal, cols, octile))
                used = radix_push(keys, nodes, nxt, heads, used, last, key, nb)
                live += 1
    return expanded


def astar(
    occupied: ArrayLike,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    heuristic: str = "euclidean",
) -> GridPath:
    """Shortest 8-connected path without corner cutting from ``start`` to ``goal``.

    Parameters
    ----------
    occupied : (H, W) bool array
        True where a cell is blocked.
    start, goal : (row, col)
        Cells on the grid.
    heuristic : {"euclidean", "octile"}
        ``"euclidean"`` is the paper's choice; ``"octile"`` expands fewer nodes.

    Examples
    --------
    >>> grid = np.array([[0, 0, 0],  # no corner cutting: (0, 1) -> (1, 2) is not a move
    ...                  [1, 1, 0],
    ...                  [0, 0, 0]], dtype=bool)
    >>> p = astar(grid, (0, 0), (2, 0))
    >>> p.status, p.cells.tolist(), round(p.cost, 6)
    (<Status.REACHED: 'reached'>, [[0, 0], [0, 1], [0, 2], [1, 2], [2, 2], [2, 1], [2, 0]], 6.0)
    >>> bool(astar(grid, (0, 0), (1, 0)))
    False
    """
    return run_search(occupied, start, goal, heuristic, _search, trace)


def turning_points(cells: ArrayLike) -> NDArray[np.int64]:
    """Cells where a path changes direction, with its first and last cell.

    These are the paper's intermediate target points (§3).

    Examples
    --------
    >>> turning_points([[0, 0], [0, 1], [0, 2], [1, 3], [2, 4], [3, 4]]).tolist()
    [[0, 0], [0, 2], [2, 4], [3, 4]]
    """
    c = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    if len(c) <= 2:
        return c.copy()
    d = np.diff(c, axis=0)
    change = np.any(d[1:] != d[:-1], axis=1)
    keep = np.concatenate([[True], change, [True]])
    return c[keep]
