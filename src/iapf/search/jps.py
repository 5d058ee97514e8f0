"""Jump Point Search on 8-connected grids without corner cutting.

JPS (Harabor and Grastien, 2011) is A* that expands only *jump points*: from each node it
scans straight lines and diagonals, skipping every cell whose optimal paths are symmetric
to one through the scanning direction, and stops where a path may have to turn. With no
corner cutting (the MovingAI rule of :mod:`iapf.search.common`) a diagonal step needs both
orthogonal neighbours free, so diagonal scans have no forced neighbours of their own: a
diagonal scan stops where one of its two straight sub-scans finds something, and a
straight scan stops just past the end of a wall beside it (where the way round opens up).
Costs and paths are those of :func:`iapf.astar`: optimal, as the tests check against A*,
Dijkstra and the MovingAI optimal lengths. Its jump points are the turning points of the
path, the paper's natural intermediate targets.

With the octile heuristic, a jump point reached diagonally is not queued: its canonical
moves (that diagonal and its two straight parts) are known the moment it is found, so its
straight jump points are queued at once, with it as their parent, and the diagonal goes on
("pruning intermediate nodes", Harabor and Grastien, "Improving Jump Point Search",
ICAPS 2014). About half of the nodes a room map's search expanded were such points. The
Euclidean search keeps every jump point in the queue, as earlier versions did, so that its
paths (which feed the planner's targets with ``global_planner="jps"``) stay the same.

The same search runs on precomputed jump distances (:mod:`iapf.search.jumptable`, which
:class:`iapf.GridSearch` builds once per grid) instead of scans, with the same result.
:func:`jps` builds that table itself for a grid it is asked about again and again: each
query compares the grid with a copy of the last one (8 cells at a time), and once the
scanning searches on an unchanged grid have taken about as long as building its table
would (some 60 ns a cell; one search counts at most half of that), it builds the table
and looks the scans up from then on, as a ski rental: a grid asked about once or twice
costs no table, one asked about often pays for it once, and about twice the better of
the two at most. The answers (cells, cost, expanded) are the same either way; a grid
changed in place, or another grid, is compared, found different and searched as it is
now.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..nrtfree import refcount_free
from .common import SHARED_POOL, GridPath, as_cell, as_heuristic, as_occupied, run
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
    g_value,
    h_value,
    outcome,
    row_of,
    set_node,
    set_word,
    word_of,
)
from .heap import lowest_set_bit, radix_full, radix_key, radix_pop, radix_push, radix_start
from .jumptable import DC, DR, build_table, table_jump
from .landmarks import alt_bound

__all__ = ["jps"]

NO_TABLE = np.zeros(0, dtype=np.int32)
NO_DIST = np.zeros(0, dtype=np.float64)
ALT_GAIN = 1.02  # landmark bounds are used when, at the start, they beat h by this factor
TABLE_BUILD_S_PER_CELL = 6e-8  # what a jump table costs to build: 15-25 ms on 514² cells
TABLE_MAX_CELLS = 2**21  # jps keeps a jump table (32 bytes a cell) for grids up to ~1448²


UNBOUNDED = 1 << 40  # steps: a scan no cost bound limits
SLACK = 1e-9  # a cost bound prunes only what lies beyond it by more than this


@refcount_free
def _straight_limit(g: float, bound: float, along: int, across: int) -> int:
    """The most steps a straight scan from a node of cost ``g`` may take while its cells
    can still lie on a path no dearer than ``bound``; the goal is ``along`` steps ahead
    (negative: behind) and ``across`` steps aside.

    Cost grows by 1 a step and h is at least the larger of the row and column distances,
    so ``f(k) >= g + k + max(across, |along - k|)``; the limit is where that lower bound
    passes ``bound``. Cells beyond it have ``f > bound`` and would never leave the queue
    before the goal does, whatever the heuristic (octile or Euclidean).
    """
    if bound == math.inf:
        return UNBOUNDED
    room = bound - g + SLACK
    limit = min(room - across, 0.5 * (room + along))
    return int(math.floor(limit)) if limit >= 0.0 else -1


@refcount_free
def _scan_straight(
    free: NDArray[np.bool_], node: int, step: int, side: int, goal: int, limit: int
) -> int:
    """Scan from ``node`` along ``step`` (orthogonal) for at most ``limit`` steps; ``side``
    is the perpendicular offset.

    Returns the jump point reached, or -1 when the scan runs into a blocked cell or out of
    steps.
    """
    n = node
    for _ in range(limit):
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
    return -1


@refcount_free
def _scan_diagonal(
    free: NDArray[np.bool_],
    node: int,
    vert: int,
    horiz: int,
    goal: int,
    g: float,
    bound: float,
    dr: int,
    dc: int,
    octile: bool,
) -> int:
    """Scan diagonally by ``vert + horiz``; -1 when no jump point lies on the diagonal
    before its cells cost more than ``bound`` (``g`` the node's cost, ``dr``/``dc`` the
    goal's offset in rows and columns along the scan's direction).

    The straight scans that decide whether a diagonal cell is a jump point are not
    bounded: a cell within the bound stays a jump point exactly when it was one.
    """
    n = node
    while True:
        if not (free[n + vert] and free[n + horiz] and free[n + vert + horiz]):
            return -1  # the diagonal step would be blocked or cut a corner
        n += vert + horiz
        if bound != math.inf:
            g += 1.4142135623730951
            dr -= 1
            dc -= 1
            if g + h_value(abs(dr), abs(dc), octile) > bound + SLACK:
                return -1  # f only grows along a scan (h is consistent)
        if n == goal:
            return n
        if _scan_straight(free, n, horiz, vert, goal, np.int64(UNBOUNDED)) != -1:  # type: ignore[arg-type]
            return n
        if _scan_straight(free, n, vert, horiz, goal, np.int64(UNBOUNDED)) != -1:  # type: ignore[arg-type]
            return n


@refcount_free
def _scan(
    free: NDArray[np.bool_],
    node: int,
    r: int,
    c: int,
    k: int,
    goal: int,
    gr: int,
    gc: int,
    cols: int,
    g: float,
    bound: float,
    octile: bool,
) -> tuple[int, int]:
    """The jump along move ``k`` by scanning: ``(jump point, steps)`` or ``(-1, 0)``; no
    farther than a path of cost ``bound`` allows (``g``: the cost of ``node``)."""
    dv, dh = DR[k], DC[k]
    v, h = dv * cols, dh
    # the goal's offset along the move's row and column directions
    along_r, along_c = (gr - r) * dv, (gc - c) * dh
    if k >= 4:
        jp = _scan_diagonal(free, node, v, h, goal, g, bound, along_r, along_c, octile)
    elif dh == 0:
        limit = _straight_limit(g, bound, along_r, abs(gc - c))
        # (np.int64: a literal argument would compile the scan once more for it)
        jp = _scan_straight(free, node, v, np.int64(1), goal, limit)  # type: ignore[arg-type]
    else:
        limit = _straight_limit(g, bound, along_c, abs(gr - r))
        jp = _scan_straight(free, node, h, cols, goal, limit)
    if jp == -1:
        return -1, 0
    return jp, abs(jp - node) // abs(v + h)


def kernel(octile: bool, landmarks: bool, tabled: bool) -> Callable[..., int]:
    """The compiled JPS for one heuristic, with or without landmarks and jump table.

    ``(free, cols, start, goal, table, dist, count, rec, gen, ent, nodes, heads) ->
    expanded`` over the padded flat free mask; parents link jump points. The scans are
    looked up in ``table`` when ``tabled`` (:mod:`iapf.search.jumptable`), else walked. With
    ``landmarks``, h is the larger of the heuristic and the ``count`` landmark bounds of
    ``dist`` (:mod:`iapf.search.landmarks`). Returns -1 when the heap ran out of room. Node
    records, costs and keys: :mod:`iapf.search.core`. The three choices are constants in
    the compiled code, so they cost no branch.
    """

    prune = octile  # intermediate diagonal jump points are not queued (see the module)

    @refcount_free
    def jump(free, table, rec, gen, node, r, c, k, goal, gr, gc, cols, g):
        if tabled:
            return table_jump(table, node, r, c, k, gr, gc, cols)
        # once the goal is reached, no scan need pass where a path would cost more
        bound = math.inf
        if word_of(rec, goal) >= gen << 32:
            bound = g_value(g_of(rec, goal), octile)
        return _scan(free, node, r, c, k, goal, gr, gc, cols, g_value(g, octile), bound, octile)

    @refcount_free
    def relax(rec, ent, nodes, heads, state, dist, count, jp, cand, parent, dr, dc, goal, gen):
        """Queue ``jp`` with cost ``cand`` unless it is closed or no better; +1 when queued,
        -1 when the heap is full."""
        opened = gen << 32
        word = word_of(rec, jp)
        if word >= opened + MARK:
            return state, 0
        if word >= opened and not g_less(cand, g_of(rec, jp), octile):
            return state, 0
        if radix_full(ent, state):
            return state, -1
        set_node(rec, jp, cand, opened | parent)
        if landmarks:
            h = max(h_value(dr, dc, octile), alt_bound(dist, count, jp, goal))
            key = radix_key(g_value(cand, octile) + h)
        else:
            key = f_key(cand, dr, dc, octile)
        return radix_push(ent, nodes, heads, state, key, jp), 1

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
                todo = canonical_moves(free, node, cols, (r > pr) - (r < pr), (c > pc) - (c < pc))
            while todo:
                k = lowest_set_bit(np.uint64(todo))
                todo &= todo - 1
                if prune and k >= 4:
                    state, queued = diagonal(free, table, dist, count, rec, gen, ent, nodes,
                                             heads, state, node, r, c, gn, k, goal,
                                             cols)  # fmt: skip
                else:
                    jp, steps = jump(free, table, rec, gen, node, r, c, k, goal, gr, gc, cols, gn)
                    if jp == -1:
                        continue
                    dr, dc = abs(r + steps * DR[k] - gr), abs(c + steps * DC[k] - gc)
                    cand = g_step(gn, steps, k >= 4, octile)
                    state, queued = relax(rec, ent, nodes, heads, state, dist, count, jp, cand,
                                          node, dr, dc, goal, gen)  # fmt: skip
                if queued < 0:
                    return -1
                live += queued
        return expanded

    @refcount_free
    def diagonal(free, table, dist, count, rec, gen, ent, nodes, heads, state, node, r, c, gn,
                 k, goal, cols):  # fmt: skip
        """The diagonal jumps along move ``k`` from ``node``, its intermediates not queued.

        A jump point on a diagonal is one from which a straight scan finds something. Its
        canonical moves are that diagonal and its two straight parts, so its successors are
        known at once: the straight jump points are queued (with it as their parent) and
        the diagonal goes on, without the jump point itself going through the heap
        (Harabor and Grastien, "Improving Jump Point Search", 2014). It is recorded as
        reached with its cost, so that a later, no better arrival stops there. Returns the
        heap state and the entries queued (-1: the heap is full).
        """
        opened = gen << 32
        gr, gc = goal // cols, goal % cols
        kv, kh = (0 if DR[k] < 0 else 1), (2 if DC[k] < 0 else 3)
        queued = 0
        g = gn
        while True:
            jp, steps = jump(free, table, rec, gen, node, r, c, k, goal, gr, gc, cols, g)
            if jp == -1:
                return state, queued
            r, c = r + steps * DR[k], c + steps * DC[k]
            g = g_step(g, steps, True, octile)
            if jp == goal:
                state, more = relax(rec, ent, nodes, heads, state, dist, count, jp, g, node,
                                    np.int64(0), np.int64(0), goal, gen)  # fmt: skip
                return state, (more if more < 0 else queued + more)
            word = word_of(rec, jp)
            if word >= opened and not g_less(g, g_of(rec, jp), octile):
                return state, queued  # reached before, as cheaply: its successors are known
            set_node(rec, jp, g, opened | node)
            for straight in (kv, kh):
                far, more_steps = jump(
                    free, table, rec, gen, jp, r, c, straight, goal, gr, gc, cols, g
                )
                if far == -1:
                    continue
                fr, fc = r + more_steps * DR[straight], c + more_steps * DC[straight]
                cand = g_step(g, more_steps, False, octile)
                state, more = relax(rec, ent, nodes, heads, state, dist, count, far, cand, jp,
                                    abs(fr - gr), abs(fc - gc), goal, gen)  # fmt: skip
                if more < 0:
                    return state, -1
                queued += more
            node = jp

    return jps_kernel


_scan_octile = kernel(True, False, False)
_scan_euclidean = kernel(False, False, False)
_table_octile = kernel(True, False, True)
_table_octile_alt = kernel(True, True, True)
_table_euclidean = kernel(False, False, True)
_table_euclidean_alt = kernel(False, True, True)

# one entry point per variant, so that a program compiles only the kernels it uses


@numba.njit(cache=True, nogil=True)
def search_octile(free, cols, start, goal, rec, gen, ent, nodes, heads):
    """JPS (octile), scanning: ``(code, expanded, cells, cost)`` as in :mod:`iapf.search.astar`."""
    code = endpoints(free, start, goal)
    expanded = 0
    if code == REACHED:
        args = (free, cols, start, goal, NO_TABLE, NO_DIST, 0, rec, gen, ent, nodes, heads)
        expanded = _scan_octile(*args)
    return outcome(code, expanded, rec, gen, start, goal, cols)


@numba.njit(cache=True, nogil=True)
def search_euclidean(free, cols, start, goal, rec, gen, ent, nodes, heads):
    """JPS (Euclidean), scanning: as :func:`search_octile`."""
    code = endpoints(free, start, goal)
    expanded = 0
    if code == REACHED:
        args = (free, cols, start, goal, NO_TABLE, NO_DIST, 0, rec, gen, ent, nodes, heads)
        expanded = _scan_euclidean(*args)
    return outcome(code, expanded, rec, gen, start, goal, cols)


@numba.njit(cache=True, nogil=True)
def _use_landmarks(dist, count, start, goal, cols, octile) -> bool:
    """Whether the landmark bounds pay: they cost a look-up per push, and beat the
    heuristic only round walls (rooms); on open maps the heuristic is close already."""
    if count == 0:
        return False
    dr, dc = abs(start // cols - goal // cols), abs(start % cols - goal % cols)
    return alt_bound(dist, count, start, goal) > ALT_GAIN * h_value(dr, dc, octile)


@numba.njit(cache=True, nogil=True)
def search_table_octile(free, cols, start, goal, table, dist, count, rec, gen, ent, nodes, heads):
    """JPS (octile) on a jump table and landmark distances: as :func:`search_octile`."""
    code = endpoints(free, start, goal)
    expanded = 0
    if code == REACHED:
        args = (free, cols, start, goal, table, dist, count, rec, gen, ent, nodes, heads)
        if _use_landmarks(dist, count, start, goal, cols, True):
            expanded = _table_octile_alt(*args)
        else:
            expanded = _table_octile(*args)
    return outcome(code, expanded, rec, gen, start, goal, cols)


@numba.njit(cache=True, nogil=True)
def search_table_euclidean(
    free, cols, start, goal, table, dist, count, rec, gen, ent, nodes, heads
):
    """JPS (Euclidean) on a jump table and landmark distances: as :func:`search_octile`."""
    code = endpoints(free, start, goal)
    expanded = 0
    if code == REACHED:
        args = (free, cols, start, goal, table, dist, count, rec, gen, ent, nodes, heads)
        if _use_landmarks(dist, count, start, goal, cols, False):
            expanded = _table_euclidean_alt(*args)
        else:
            expanded = _table_euclidean(*args)
    return outcome(code, expanded, rec, gen, start, goal, cols)


SEARCHES = {True: search_octile, False: search_euclidean}  # by octile
TABLE_SEARCHES = {True: search_table_octile, False: search_table_euclidean}


def jps(
    occupied: ArrayLike,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    heuristic: str = "octile",
) -> GridPath:
    """Shortest 8-connected path without corner cutting, by Jump Point Search.

    Same arguments and result as :func:`iapf.astar` (and the same scratch buffers);
    ``expanded`` counts jump points. Asked often about one grid (the same cells, whether
    the same array or not), it builds that grid's jump table once scanning has cost
    about as much, and looks the scans up from then on, with the same answers (it keeps
    the table, 32 bytes a cell, for grids up to about 1448², until it is asked about
    another grid). :meth:`iapf.GridSearch.jps` builds the table at once, and adds
    landmark bounds.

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
    rows, cols = occ.shape[0] + 2, occ.shape[1] + 2
    scratch = SHARED_POOL.take(rows * cols)
    try:
        free = scratch.padded_free(occ)
        flat_s = (s[0] + 1) * cols + s[1] + 1
        flat_g = (g[0] + 1) * cols + g[1] + 1
        build_s = TABLE_BUILD_S_PER_CELL * rows * cols
        if scratch.table is None and scratch.scan_s >= build_s and rows * cols <= TABLE_MAX_CELLS:
            scratch.table = build_table(free, rows, cols)  # scanning has cost what this will
        if scratch.table is not None:
            more = (scratch.table, NO_DIST, 0)
            return run(TABLE_SEARCHES[octile], free, cols, flat_s, flat_g, scratch, *more)
        t0 = time.perf_counter()
        path = run(SEARCHES[octile], free, cols, flat_s, flat_g, scratch)
        # one search counts at most half: neither a first call (which loads the compiled
        # code) nor a single long search builds a table that no second query may use
        scratch.scan_s += min(time.perf_counter() - t0, 0.5 * build_s)
        return path
    finally:
        SHARED_POOL.give(scratch)
