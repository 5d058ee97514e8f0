"""Compiled parts of the field controllers' per-step work (:mod:`.iapf`).

Each is the numpy expression it replaces, element by element in the same order of
operations (``math.hypot`` compiled is the C library's ``hypot``, as ``numpy.hypot`` is),
so that the answers are the same bit for bit.

Robot side only.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = ["nearest_obstacles"]

Vec = NDArray[np.float64]


@numba.njit(cache=True)
def nearest_obstacles(
    found: Vec,
    pos: Vec,
    rad: Vec,
    margin: float,
    x: float,
    y: float,
    reach: float,
    slots: int,
) -> tuple[Vec, Vec, Vec]:
    """Of the scan's clusters ``found`` (rows of
    :func:`~iapf.online.controllers.common.scan_clusters`), those not on a tracked person
    (``pos`` ``(N, 2)``, ``rad``: seen no wider than the person, nearest within its radius
    plus ``margin`` of its centre) whose nearest point lies within ``reach`` of ``(x, y)``:
    the ``slots`` nearest (ties: the first), in the order of the scan, as distances and
    nearest points ``(dist, qx, qy)``.

    Examples
    --------
    >>> found = np.array([[0, 1.0, 0.0, 0, 0, 0.1], [0, 3.0, 0.0, 0, 0, 0.1],
    ...                   [0, 0.0, 2.0, 0, 0, 0.1]])
    >>> d, qx, qy = nearest_obstacles(found, np.zeros((0, 2)), np.zeros(0), 0.15,
    ...                               0.0, 0.0, 2.5, 64)
    >>> d.tolist(), qx.tolist()
    ([1.0, 2.0], [1.0, 0.0])
    >>> nearest_obstacles(found, np.zeros((0, 2)), np.zeros(0), 0.15, 0.0, 0.0, 2.5, 1)[0]
    array([1.])
    """
    k = len(found)
    dist = np.empty(k)
    cand = np.empty(k, dtype=np.int64)
    m = 0
    for j in range(k):
        on = False
        for i in range(len(pos)):
            d = math.hypot(found[j, 1] - pos[i, 0], found[j, 2] - pos[i, 1])
            if d <= rad[i] + margin and found[j, 5] <= 2 * rad[i] + 2 * margin:
                on = True
                break
        if on:
            continue
        dj = math.hypot(found[j, 1] - x, found[j, 2] - y)
        if dj <= reach:
            dist[m] = dj
            cand[m] = j
            m += 1
    if m > slots:  # the slots nearest, ties to the first (a stable sort's first slots)
        order = np.argsort(dist[:m], kind="mergesort")[:slots]
        chosen = np.sort(order)
        cand2, dist2 = np.empty(slots, dtype=np.int64), np.empty(slots)
        for t in range(slots):
            cand2[t], dist2[t] = cand[chosen[t]], dist[chosen[t]]
        cand, dist, m = cand2, dist2, slots
    out_d, out_x, out_y = np.empty(m), np.empty(m), np.empty(m)
    for t in range(m):
        out_d[t] = dist[t]
        out_x[t], out_y[t] = found[cand[t], 1], found[cand[t], 2]
    return out_d, out_x, out_y
