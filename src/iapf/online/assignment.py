"""The least-cost assignment of rows to columns (tracks to clusters), compiled.

The Hungarian method by shortest augmenting paths with potentials (Kuhn 1955; Jonker and
Volgenant 1987), for rectangular cost matrices: the problem that
``scipy.optimize.linear_sum_assignment`` solves, here callable from compiled code.
:func:`assign_gated` solves it apart for each group of rows and columns that pairs within
a gate join, which gives the assignment of the whole matrix with the pairs outside the
gate forbidden and costs about as much as the largest group.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from .core_robot import inlined

__all__ = ["assign", "assign_gated"]

Vec = NDArray[np.float64]


@numba.njit(cache=True)
def _assign_rows(cost: Vec) -> NDArray[np.int64]:
    """For ``cost`` ``(n, m)`` with ``n <= m``: the column of each row in the assignment of
    least total cost (shortest augmenting paths with potentials, the Hungarian method)."""
    n, m = cost.shape
    u, v = np.zeros(n + 1), np.zeros(m + 1)
    p = np.zeros(m + 1, dtype=np.int64)  # p[j]: the row (1-based) of column j, 0 if free
    way = np.zeros(m + 1, dtype=np.int64)
    minv = np.empty(m + 1)
    used = np.empty(m + 1, dtype=np.bool_)
    for i in range(1, n + 1):
        p[0] = i
        j0 = 0
        minv[:] = np.inf
        used[:] = False
        while True:
            used[j0] = True
            i0, delta, j1 = p[j0], np.inf, 0
            for j in range(1, m + 1):
                if not used[j]:
                    cur = cost[i0 - 1, j - 1] - u[i0] - v[j]
                    if cur < minv[j]:
                        minv[j], way[j] = cur, j0
                    if minv[j] < delta:
                        delta, j1 = minv[j], j
            for j in range(m + 1):
                if used[j]:
                    u[p[j]] += delta
                    v[j] -= delta
                else:
                    minv[j] -= delta
            j0 = j1
            if p[j0] == 0:
                break
        while j0:
            j1 = way[j0]
            p[j0] = p[j1]
            j0 = j1
    out = np.full(n, -1, dtype=np.int64)
    for j in range(1, m + 1):
        if p[j] > 0:
            out[p[j] - 1] = j - 1
    return out


@numba.njit(cache=True)
def _assign(cost: Vec) -> NDArray[np.int64]:
    """The column of each row (-1: none) of the least-cost assignment of ``cost``."""
    n, m = cost.shape
    if n == 0 or m == 0:
        return np.full(n, -1, dtype=np.int64)
    if n <= m:
        return _assign_rows(cost)
    cols = _assign_rows(cost.T.copy())
    out = np.full(n, -1, dtype=np.int64)
    for j in range(m):
        out[cols[j]] = j
    return out


@numba.njit(cache=True)
def _root(parent: NDArray[np.int64], a: int) -> int:
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


@inlined
def _stable_order(keys: NDArray[np.int64]) -> NDArray[np.int64]:
    """``np.argsort(keys, kind="stable")`` of keys in ``0 .. len(keys) - 1``, by counting:
    numba's merge sort is a large kernel to compile for a list of a few people."""
    n = len(keys)
    start = np.zeros(n + 1, dtype=np.int64)
    for a in range(n):
        start[keys[a] + 1] += 1
    for k in range(n):
        start[k + 1] += start[k]
    order = np.empty(n, dtype=np.int64)
    for a in range(n):
        order[start[keys[a]]] = a
        start[keys[a]] += 1
    return order


@numba.njit(cache=True)
def assign_gated(cost: Vec, gate: float) -> NDArray[np.int64]:
    """The column of each row (-1: none) of the least-cost assignment of ``cost`` among
    the pairs within ``gate``: solved apart for each connected group of rows and columns
    that gated pairs join (most groups are one track and one cluster), which gives the
    same assignment as the whole matrix with the other pairs forbidden.

    Examples
    --------
    >>> assign_gated(np.array([[1.0, 50.0], [2.0, 50.0], [50.0, 3.0]]), 9.0).tolist()
    [0, -1, 1]
    """
    n, m = cost.shape
    parent = np.arange(n + m)
    for i in range(n):
        for j in range(m):
            if cost[i, j] <= gate:
                ra, rb = _root(parent, i), _root(parent, n + j)
                if ra != rb:
                    parent[ra] = rb
    out = np.full(n, -1, dtype=np.int64)
    roots = np.empty(n + m, dtype=np.int64)
    for a in range(n + m):
        roots[a] = _root(parent, a)
    order = _stable_order(roots)  # each group's rows, then its columns
    rows, cols = np.empty(n, dtype=np.int64), np.empty(m, dtype=np.int64)
    start = 0
    while start < n + m:
        stop = start
        while stop < n + m and roots[order[stop]] == roots[order[start]]:
            stop += 1
        nr = nc = 0
        for q in range(start, stop):
            if order[q] < n:
                rows[nr] = order[q]
                nr += 1
            else:
                cols[nc] = order[q] - n
                nc += 1
        start = stop
        if nr == 0 or nc == 0:
            continue
        if nr == 1 and nc == 1:
            out[rows[0]] = cols[0]
            continue
        sub = np.empty((nr, nc))
        for a in range(nr):
            for b in range(nc):
                sub[a, b] = cost[rows[a], cols[b]]
        got = _assign(sub)
        for a in range(nr):
            if got[a] >= 0 and sub[a, got[a]] <= gate:
                out[rows[a]] = cols[got[a]]
    return out


def assign(cost: Vec) -> NDArray[np.int64]:
    """The column of each row of the rectangular assignment of least total cost (-1 for
    the rows left over when there are more rows than columns).

    Examples
    --------
    >>> assign(np.array([[4.0, 1.0, 3.0], [2.0, 0.0, 5.0]])).tolist()
    [1, 0]
    >>> assign(np.array([[1.0], [0.5]])).tolist()
    [-1, 0]
    """
    return _assign(np.ascontiguousarray(cost, dtype=np.float64))
