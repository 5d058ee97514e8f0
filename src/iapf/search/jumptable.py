"""Precomputed jump distances (JPS+) for grids without corner cutting.

JPS+ (S. Rabin, "JPS+: Over 100x Faster than A*", Game AI Pro 2, 2015) stores, for every
cell and each of the 8 directions, how far Jump Point Search's scan from that cell would
go: a positive ``d`` is the distance to the first jump point, and ``d <= 0`` means that
the scan meets a wall after ``-d`` free cells without finding one. A query then looks a
scan up instead of walking it. Only the goal is not in the table: a scan also stops on the
goal, and a diagonal scan stops where a straight scan from it reaches the goal; both are
checked at query time from the goal's row and column (:func:`table_jump`).

The distances follow this package's no-corner-cutting rule exactly as the scans of
:mod:`iapf.search.jps` do (a straight scan stops just past the end of a wall beside it, a
diagonal scan where one of its two straight sub-scans finds a jump point), so a search on
the table expands the same nodes in the same order, and returns the same path, as the
scanning search.

Layout: ``table[8 * node + k]`` (int32) for a node of the padded flat grid and move ``k``
in the order up, down, left, right, up-left, up-right, down-left, down-right.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from ..nrtfree import refcount_free

__all__ = ["build_table", "table_jump"]

DR = (-1, 1, 0, 0, -1, -1, 1, 1)
DC = (0, 0, -1, 1, -1, 1, -1, 1)


@numba.njit(cache=True, nogil=True)
def _straight(free: NDArray[np.bool_], table: NDArray[np.int32], rows: int, cols: int, k: int):
    """Fill direction ``k`` (0-3): a sweep against the direction, so each cell reads the next."""
    step = DR[k] * cols + DC[k]
    side = 1 if DC[k] == 0 else cols
    vertical = DC[k] == 0
    forward = (DR[k] if vertical else DC[k]) < 0  # sweep in increasing order
    outer = cols - 2 if vertical else rows - 2
    inner = rows - 2 if vertical else cols - 2
    for a in range(1, outer + 1):
        for i in range(inner):
            b = i + 1 if forward else inner - i
            n = b * cols + a if vertical else a * cols + b
            m = n + step
            if not free[m]:
                table[8 * n + k] = 0
            elif (free[m + side] and not free[m + side - step]) or (
                free[m - side] and not free[m - side - step]
            ):
                table[8 * n + k] = 1  # m is a jump point: a wall beside it ended at m - step
            else:
                d = table[8 * m + k]
                table[8 * n + k] = d + 1 if d > 0 else d - 1


@numba.njit(cache=True, nogil=True)
def _diagonal(free: NDArray[np.bool_], table: NDArray[np.int32], rows: int, cols: int, k: int):
    """Fill direction ``k`` (4-7) from the straight distances; rows swept against it."""
    vert, horiz = DR[k] * cols, DC[k]
    kv = 0 if DR[k] < 0 else 1  # the straight directions inside the diagonal
    kh = 2 if DC[k] < 0 else 3
    for i in range(rows - 2):
        r = i + 1 if DR[k] < 0 else rows - 2 - i
        for c in range(1, cols - 1):
            n = r * cols + c
            m = n + vert + horiz
            if not (free[n + vert] and free[n + horiz] and free[m]):
                table[8 * n + k] = 0  # blocked, or it would cut a corner
            elif table[8 * m + kh] > 0 or table[8 * m + kv] > 0:
                table[8 * n + k] = 1
            else:
                d = table[8 * m + k]
                table[8 * n + k] = d + 1 if d > 0 else d - 1


@numba.njit(cache=True, nogil=True)
def build_table(free: NDArray[np.bool_], rows: int, cols: int) -> NDArray[np.int32]:
    """Jump distances of the padded flat free mask of ``rows`` x ``cols`` cells."""
    table = np.zeros(8 * rows * cols, dtype=np.int32)
    for k in range(4):
        _straight(free, table, rows, cols, k)
    for k in range(4, 8):
        _diagonal(free, table, rows, cols, k)
    return table


@refcount_free
def _reaches(table, n: int, k: int, ahead: int) -> bool:
    """Whether the straight scan from ``n`` along ``k`` passes a goal ``ahead`` cells on."""
    return ahead > 0 and ahead <= abs(table[8 * n + k])


@refcount_free
def table_jump(table, node: int, r: int, c: int, k: int, gr: int, gc: int, cols: int):
    """The jump from ``node`` (row ``r``, col ``c``) along move ``k``, towards goal ``(gr, gc)``.

    Returns ``(jump point, steps)``, or ``(-1, 0)`` when the scan would find nothing.
    """
    d = table[8 * node + k]
    dv, dh = DR[k], DC[k]
    if k < 4:
        ahead = 0
        if dh == 0 and c == gc:
            ahead = (gr - r) * dv
        elif dv == 0 and r == gr:
            ahead = (gc - c) * dh
        if ahead > 0 and ahead <= abs(d):
            return node + ahead * (dv * cols + dh), ahead
        if d > 0:
            return node + d * (dv * cols + dh), d
        return -1, 0
    reach = abs(d)
    best = d if d > 0 else reach + 1
    t = (gr - r) * dv  # steps to the goal's row: from there a straight scan along dh
    if 0 < t < best:
        n = node + t * (dv * cols + dh)
        if c + t * dh == gc or _reaches(table, n, 2 if dh < 0 else 3, (gc - c - t * dh) * dh):
            best = t
    t = (gc - c) * dh  # steps to the goal's column: from there a straight scan along dv
    if 0 < t < best:
        n = node + t * (dv * cols + dh)
        if r + t * dv == gr or _reaches(table, n, 0 if dv < 0 else 1, (gr - r - t * dv) * dv):
            best = t
    if best > reach:
        return -1, 0
    return node + best * (dv * cols + dh), best
