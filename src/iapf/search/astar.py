"""A* on 8-connected occupancy grids, and the turning points of its paths.

Moves: see :mod:`iapf.search.common` (no corner cutting, the MovingAI rule). Heuristics:
``"octile"`` (the default) and ``"euclidean"`` (the paper's, which the planner's
:class:`~iapf.field.config.IAPFConfig` uses); both are admissible and consistent, so both return
optimal paths. The search itself is one compiled kernel over plain arrays.

With the octile heuristic (the default), g and h are exact counts of straight and diagonal
moves, so equal f values are equal floats, and among them the node pushed last is expanded
first: the search runs straight along a plateau of equal f instead of widening it
(:mod:`iapf.search.core`). It also relaxes only a node's canonical successors (the moves JPS
would scan, :func:`~iapf.search.core.canonical_moves`): the same nodes are expanded, with
far fewer neighbours looked at. With the Euclidean heuristic, g is a float sum over all
8 moves, as it always was, so its paths are those of earlier versions (the planner's
targets come from them).
"""

from __future__ import annotations

from collections.abc import Callable

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..nrtfree import inlined, refcount_free
from .common import (
    HEURISTICS,
    SHARED_POOL,
    GridPath,
    as_cell,
    as_heuristic,
    as_occupied,
    path_cost,
    run,
    turning_points,
)
from .core import (
    LOW,
    MARK,
    REACHED,
    canonical_moves,
    endpoints,
    f_key,
    g_less,
    g_of,
    g_step,
    outcome,
    row_of,
    set_node,
    set_word,
    word_of,
)
from .heap import radix_full, radix_pop, radix_push, radix_start

__all__ = ["GridPath", "astar", "turning_points", "path_cost", "HEURISTICS"]

# the 8 moves in the order the kernels try them: up, down, left, right, then diagonals
DR = (-1, 1, 0, 0, -1, -1, 1, 1)
DC = (0, 0, -1, 1, -1, 1, -1, 1)


@inlined
def moves(free: NDArray[np.bool_], node: int, cols: int) -> int:
    """Bit k set when move k (order of ``DR``/``DC``) from ``node`` is legal."""
    up = np.int64(free[node - cols])
    down = np.int64(free[node + cols])
    left = np.int64(free[node - 1])
    right = np.int64(free[node + 1])
    m = up | (down << 1) | (left << 2) | (right << 3)
    m |= (up & left & np.int64(free[node - cols - 1])) << 4
    m |= (up & right & np.int64(free[node - cols + 1])) << 5
    m |= (down & left & np.int64(free[node + cols - 1])) << 6
    m |= (down & right & np.int64(free[node + cols + 1])) << 7
    return int(m)


def kernel(octile: bool) -> Callable[..., int]:
    """The compiled A* for one heuristic (a constant inside it, so it costs no branch).

    ``(free, cols, start, goal, rec, gen, ent, nodes, heads) -> expanded`` over the padded
    flat free mask; -1 when the heap was full. Node records, costs and keys:
    :mod:`iapf.search.core`. The moves are tried in the order of ``DR``/``DC``, the order of
    every earlier version.
    """

    @refcount_free
    def astar_kernel(free, cols, start, goal, rec, gen, ent, nodes, heads) -> int:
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
                continue  # a stale entry: the node was pushed again with a better g
            set_word(rec, node, word + MARK)
            expanded += 1
            if node == goal:
                break
            r = row_of(node, inv)
            c = node - r * cols
            gn = g_of(rec, node)
            legal = moves(free, node, cols)
            if octile and node != start:
                # canonical successors only (as JPS, with every cell a jump point): the
                # same nodes are expanded, with fewer neighbours looked at and pushed
                step = node - (word & LOW)
                sr = int(step > 1) - int(step < -1)
                legal &= canonical_moves(free, node, cols, sr, step - sr * cols)
            for k in range(8):
                if not (legal >> k) & 1:
                    continue
                nb = node + DR[k] * cols + DC[k]
                word = word_of(rec, nb)
                if word >= closed:
                    continue
                cand = g_step(gn, 1, k >= 4, octile)
                if word < opened or g_less(cand, g_of(rec, nb), octile):
                    if radix_full(ent, state):
                        return -1
                    set_node(rec, nb, cand, opened | node)
                    key = f_key(cand, abs(r + DR[k] - gr), abs(c + DC[k] - gc), octile)
                    state = radix_push(ent, nodes, heads, state, key, nb)
                    live += 1
        return expanded

    return astar_kernel


_octile = kernel(True)
_euclidean = kernel(False)


# one entry point per heuristic, so that a program compiles only the kernel it uses


@numba.njit(cache=True, nogil=True)
def search_octile(free, cols, start, goal, rec, gen, ent, nodes, heads):
    """A* (octile) from ``start`` to ``goal``, flat indices of the padded ``free`` mask.

    Returns ``(code, expanded, cells, cost)``, the codes of :mod:`iapf.search.core`.
    """
    code = endpoints(free, start, goal)
    expanded = 0
    if code == REACHED:
        expanded = _octile(free, cols, start, goal, rec, gen, ent, nodes, heads)
    return outcome(code, expanded, rec, gen, start, goal, cols)


@numba.njit(cache=True, nogil=True)
def search_euclidean(free, cols, start, goal, rec, gen, ent, nodes, heads):
    """A* (Euclidean) from ``start`` to ``goal``: as :func:`search_octile`."""
    code = endpoints(free, start, goal)
    expanded = 0
    if code == REACHED:
        expanded = _euclidean(free, cols, start, goal, rec, gen, ent, nodes, heads)
    return outcome(code, expanded, rec, gen, start, goal, cols)


SEARCHES = {True: search_octile, False: search_euclidean}  # by octile


def astar(
    occupied: ArrayLike,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    heuristic: str = "octile",
) -> GridPath:
    """Shortest 8-connected path without corner cutting from ``start`` to ``goal``.

    For many queries on one grid, :class:`iapf.GridSearch` is faster: it checks and pads
    the grid once instead of on every call. Between calls, this function keeps its scratch
    buffers (about 36 bytes a cell, for grids up to about 2048²), so a query costs what it
    explores plus one pass over the grid to pad it; calls from several threads each take
    a scratch of their own.

    Parameters
    ----------
    occupied : (H, W) bool array
        True where a cell is blocked.
    start, goal : (row, col)
        Cells on the grid.
    heuristic : {"octile", "euclidean"}
        ``"octile"`` (the default) expands fewer nodes and is 2-4 times faster;
        ``"euclidean"`` is the paper's choice, this function's default before, and still
        the default of :class:`~iapf.field.config.IAPFConfig` (the planner passes it
        explicitly). Both give optimal paths; among equally short paths they may pick
        different ones.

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
        return run(SEARCHES[octile], free, cols, flat_s, flat_g, scratch)
    finally:
        SHARED_POOL.give(scratch)
