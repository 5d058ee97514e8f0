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

from .heap import radix_key, radix_new, radix_pop, radix_push, radix_start
from .nrtfree import refcount_free
from .searchcore import pair_value

__all__ = ["UNREACHED", "landmark_distances", "alt_bound"]

UNREACHED = 1e300
DR = (-1, 1, 0, 0, -1, -1, 1, 1)
DC = (0, 0, -1, 1, -1, 1, -1, 1)


@numba.njit(cache=True, nogil=True)
def _dijkstra(free: NDArray[np.bool_], cols: int, source: int, out: NDArray[np.float64]) -> None:
    """Exact distances from ``source`` to every cell, into ``out`` (UNREACHED elsewhere)."""
    n = free.size
    cost = np.full(n, -1, dtype=np.int64)  # packed (straight, diagonal) pairs; -1: not reached
    done = np.zeros(n, dtype=np.bool_)
    ent, nodes, heads = radix_new(n + 64)
    cost[source] = 0
    state = radix_push(ent, nodes, heads, radix_start(heads), radix_key(0.0), source)
    live = 1
    while live > 0:
        node, state = radix_pop(ent, nodes, heads, state)
        live -= 1
        if done[node]:
            continue
        done[node] = True
        for k in range(8):
            nb = node + DR[k] * cols + DC[k]
            if not free[nb] or done[nb]:
                continue
            if k >= 4 and not (free[node + DR[k] * cols] and free[node + DC[k]]):
                continue  # no corner cutting
            cand = cost[node] + (1 if k >= 4 else np.int64(1) << 32)
            if cost[nb] < 0 or pair_value(cand) < pair_value(cost[nb]):
                if 2 * state[0] == ent.size and state[1] < 0:  # room for every re-push
                    extra_ent, extra_nodes, _ = radix_new(ent.size)  # doubles the room
                    ent = np.concatenate((ent, extra_ent))
                    nodes = np.concatenate((nodes, extra_nodes))
                cost[nb] = cand
                state = radix_push(ent, nodes, heads, state, radix_key(pair_value(cand)), nb)
                live += 1
    for i in range(n):
        out[i] = pair_value(cost[i]) if cost[i] >= 0 else UNREACHED


@numba.njit(cache=True, nogil=True)
def landmark_distances(free: NDArray[np.bool_], cols: int, count: int) -> NDArray[np.float64]:
    """``count`` farthest-point landmarks' distances, node-major (see the module)."""
    n = free.size
    dist = np.empty(count * n, dtype=np.float64)
    nearest = np.full(n, np.inf)  # distance to the nearest landmark chosen so far
    column = np.empty(n, dtype=np.float64)
    first = 0
    while first < n and not free[first]:
        first += 1
    _dijkstra(free, cols, first, column)
    source = _farthest(free, column)
    for j in range(count):
        _dijkstra(free, cols, source, column)
        for i in range(n):
            dist[count * i + j] = column[i]
            if column[i] < nearest[i]:
                nearest[i] = column[i]
        source = _farthest(free, nearest)
    return dist


@numba.njit(cache=True, nogil=True)
def _farthest(free: NDArray[np.bool_], d: NDArray[np.float64]) -> int:
    """The free cell of largest ``d`` (an unreached one first: it starts a new part)."""
    best = -1
    for i in range(d.size):
        if free[i] and (best < 0 or d[i] > d[best]):
            best = i
    return best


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
