"""Landmark distances (ALT) that sharpen the heuristic of searches on a fixed grid.

ALT (A*, Landmarks, Triangle inequality; Goldberg and Harrison, 2005): the exact distances
``d(L, n)`` from a few landmark cells ``L`` to every cell give, by the triangle inequality,
the lower bound ``|d(L, n) - d(L, goal)| <= d(n, goal)`` for any cell ``n``. The largest of
these bounds and the octile distance is still admissible and consistent, so A* or JPS with
it stays optimal, and on maps of rooms and streets, where the octile distance ignores every
wall, it is much closer to the truth: the search explores a far thinner band around the
path. Landmarks are chosen by farthest-point selection (each the cell farthest from those
already chosen), which puts them on the map's edges and in its corners, and reaches every
connected part of the map.

The distances are exact: Dijkstra over the same moves, with each cost kept as its pair of
straight and diagonal move counts and turned into a float once, so the bounds carry no
accumulated rounding. Cells that a landmark cannot reach hold ``UNREACHED``; two such cells
give a bound of 0, one such cell a huge bound (the two lie in different parts of the map).

Layout: ``dist[K * n + j]`` (float64) for landmark ``j`` of ``K`` and node ``n`` of the
padded flat grid.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from ..nrtfree import refcount_free
from .astar import DC, DR, moves
from .common import Scratch
from .core import LOW, MARK, canonical_moves, g_of, pair_value, set_node, set_word, word_of
from .heap import radix_full, radix_key, radix_pop, radix_push, radix_start

__all__ = ["UNREACHED", "landmark_distances", "alt_bound"]

UNREACHED = 1e300


@refcount_free
def _dijkstra(free, cols, source, rec, gen, ent, nodes, heads) -> int:
    """Exact distances from ``source`` to every reachable cell, as node records.

    Dijkstra is A* without a heuristic, so it too needs only canonical successors
    (:func:`~iapf.search.core.canonical_moves`). Returns the nodes settled, -1 when the heap
    ran out of room.
    """
    opened = gen << 32
    closed = opened + MARK
    set_node(rec, source, 0, opened | source)
    state = radix_push(ent, nodes, heads, radix_start(heads), radix_key(0.0), source)
    live = 1
    settled = 0
    while live > 0:
        node, state = radix_pop(ent, nodes, heads, state)
        live -= 1
        word = word_of(rec, node)
        if word >= closed:
            continue
        set_word(rec, node, word + MARK)
        settled += 1
        g = g_of(rec, node)
        legal = moves(free, node, cols)
        if node != source:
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
            cand = g + (1 if k >= 4 else 1 << 32)
            if word < opened or pair_value(cand) < pair_value(g_of(rec, nb)):
                if radix_full(ent, state):
                    return -1
                set_node(rec, nb, cand, opened | node)
                state = radix_push(ent, nodes, heads, state, radix_key(pair_value(cand)), nb)
                live += 1
    return settled


@numba.njit(cache=True, nogil=True)
def _distances(free, cols, source, rec, gen, ent, nodes, heads, out) -> None:
    """Distances from ``source`` into ``out`` (``UNREACHED`` where it cannot go)."""
    if _dijkstra(free, cols, source, rec, gen, ent, nodes, heads) < 0:
        raise MemoryError("landmark search: heap full")  # cannot happen: room for every cell
    settled = (gen + 1) << 32
    for i in range(free.size):
        out[i] = pair_value(rec[2 * i]) if rec[2 * i + 1] >= settled else UNREACHED


def landmark_distances(free: NDArray[np.bool_], cols: int, count: int) -> NDArray[np.float64]:
    """``count`` farthest-point landmarks' distances, node-major (see the module)."""
    n = free.size
    scratch = Scratch(n)
    scratch.grow_heap(8 * n + 64)  # each node pushed at most once per neighbour
    dist = np.empty((n, count), dtype=np.float64)
    nearest = np.full(n, np.inf)  # distance to the nearest landmark chosen so far
    column = np.empty(n, dtype=np.float64)
    source = int(np.argmax(free))  # the first free cell
    for j in range(-1, count):
        s = scratch
        _distances(free, cols, source, s.rec, s.next_generation(), s.ent, s.nodes, s.heads, column)
        if j >= 0:
            dist[:, j] = column
            np.minimum(nearest, column, out=nearest)
        # the next landmark: the free cell farthest from those chosen (at first: from the
        # first free cell); an unreached cell starts a part of the map none has reached
        source = int(np.argmax(np.where(free, nearest if j >= 0 else column, -1.0)))
    return dist.ravel()


@refcount_free
def alt_bound(dist: NDArray[np.float64], count: int, node: int, goal: int) -> float:
    """The largest landmark lower bound on the distance from ``node`` to ``goal``."""
    a = np.uint64(count * node)
    b = np.uint64(count * goal)
    best = 0.0
    for j in range(count):
        d = abs(dist[a + np.uint64(j)] - dist[b + np.uint64(j)])
        if d > best:
            best = d
    return best
