"""Vectorised exact geometry kernels on plain arrays (points, segments, polygons).

Everything here is array-in/array-out so that it can be compiled later; the world
classes own validation and objects.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "closest_on_segments",
    "segments_distance",
    "crossings",
    "polygon_is_simple",
]

Array = NDArray[np.float64]


def closest_on_segments(p: Array, a: Array, b: Array) -> tuple[Array, Array]:
    """Closest points on segments ``a[i]-b[i]`` to point(s) ``p`` and their distances.

    ``p`` is ``(2,)`` or ``(N, 2)``; ``a`` and ``b`` are ``(N, 2)``.

    Examples
    --------
    >>> q, d = closest_on_segments(np.array([1.0, 1.0]), np.array([[0.0, 0.0]]),
    ...                            np.array([[2.0, 0.0]]))
    >>> q.tolist(), d.tolist()
    ([[1.0, 0.0]], [1.0])
    """
    ab = b - a
    len2 = np.einsum("ij,ij->i", ab, ab)
    ap = p - a
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.einsum("ij,ij->i", ap, ab) / len2
    t = np.where(len2 > 0.0, np.clip(t, 0.0, 1.0), 0.0)
    q = a + t[:, None] * ab
    diff = p - q
    return q, np.hypot(diff[:, 0], diff[:, 1])


def _cross(o: Array, a: Array, b: Array) -> Array:
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (
        b[..., 0] - o[..., 0]
    )


def segments_distance(p0: Array, p1: Array, a: Array, b: Array) -> Array:
    """Distance between segment ``p0-p1`` and each segment ``a[i]-b[i]`` (0 if they meet).

    Examples
    --------
    >>> segments_distance(np.array([0.0, -1.0]), np.array([0.0, 1.0]),
    ...                   np.array([[-1.0, 0.0], [1.0, 0.0]]),
    ...                   np.array([[1.0, 0.0], [2.0, 0.0]])).tolist()
    [0.0, 1.0]
    """
    p0b = np.broadcast_to(p0, a.shape)
    p1b = np.broadcast_to(p1, a.shape)
    d1 = _cross(p0b, p1b, a)
    d2 = _cross(p0b, p1b, b)
    d3 = _cross(a, b, p0b)
    d4 = _cross(a, b, p1b)
    proper = (d1 * d2 < 0.0) & (d3 * d4 < 0.0)
    dist = np.minimum(
        np.minimum(closest_on_segments(p0, a, b)[1], closest_on_segments(p1, a, b)[1]),
        np.minimum(closest_on_segments(a, p0b, p1b)[1], closest_on_segments(b, p0b, p1b)[1]),
    )
    return np.where(proper, 0.0, dist)


def crossings(p: Array, a: Array, b: Array) -> NDArray[np.int64]:
    """1 where a ray from ``p`` towards +x crosses edge ``a[i]-b[i]`` (even-odd rule).

    Summing over the edges of one polygon gives an odd count when ``p`` is inside.

    Examples
    --------
    >>> square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    >>> a, b = square, np.roll(square, -1, axis=0)
    >>> [int(crossings(np.array(p), a, b).sum()) for p in ([1.0, 1.0], [3.0, 1.0])]
    [1, 0]
    """
    ay, by = a[:, 1], b[:, 1]
    straddles = (ay > p[1]) != (by > p[1])
    with np.errstate(invalid="ignore", divide="ignore"):
        x_at = a[:, 0] + (p[1] - ay) * (b[:, 0] - a[:, 0]) / (by - ay)
    return (straddles & (p[0] < x_at)).astype(np.int64)


def polygon_is_simple(vertices: Array) -> bool:
    """True when no two non-adjacent edges of the closed polygon meet.

    Edges are swept in order of their left end: only pairs whose x ranges (and then y ranges)
    overlap are tested exactly, in compiled code, so a polygon of many thousands of vertices
    takes milliseconds (the exact test is that of :func:`segments_distance`).

    Examples
    --------
    >>> polygon_is_simple(np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float))
    True
    >>> polygon_is_simple(np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float))
    False
    """
    v = np.ascontiguousarray(vertices, dtype=np.float64)
    k = len(v)
    if k < 4:  # every pair of a triangle's edges is adjacent
        return True
    a = v
    b = np.roll(v, -1, axis=0)
    lo = np.minimum(a, b)
    hi = np.maximum(a, b)
    # widen the ranges by far more than a rounding error, so that every pair the exact test
    # could find touching is tested
    pad = 1e-9 * max(1.0, float(np.max(np.abs(v))))
    order = np.argsort(lo[:, 0], kind="stable")
    return bool(_no_crossing(a, b, lo - pad, hi + pad, order))


@numba.njit(cache=True)
def _point_segment(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    # as closest_on_segments, operation for operation
    abx, aby = bx - ax, by - ay
    len2 = abx * abx + aby * aby
    t = 0.0
    if len2 > 0.0:
        t = min(max(((px - ax) * abx + (py - ay) * aby) / len2, 0.0), 1.0)
    return math.hypot(px - (ax + t * abx), py - (ay + t * aby))


@numba.njit(cache=True)
def _cross2(ox: float, oy: float, ax: float, ay: float, bx: float, by: float) -> float:
    return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)


@numba.njit(cache=True)
def _segments_meet(p: Array, q: Array, a: Array, b: Array, i: int, j: int) -> bool:
    """Whether edge ``i`` (``p[i]-q[i]``) and edge ``j`` (``a[j]-b[j]``) meet: the test of
    :func:`segments_distance` ``<= 0``."""
    p0x, p0y, p1x, p1y = p[i, 0], p[i, 1], q[i, 0], q[i, 1]
    ax, ay, bx, by = a[j, 0], a[j, 1], b[j, 0], b[j, 1]
    d1 = _cross2(p0x, p0y, p1x, p1y, ax, ay)
    d2 = _cross2(p0x, p0y, p1x, p1y, bx, by)
    d3 = _cross2(ax, ay, bx, by, p0x, p0y)
    d4 = _cross2(ax, ay, bx, by, p1x, p1y)
    if d1 * d2 < 0.0 and d3 * d4 < 0.0:
        return True
    d = min(
        min(_point_segment(p0x, p0y, ax, ay, bx, by), _point_segment(p1x, p1y, ax, ay, bx, by)),
        min(_point_segment(ax, ay, p0x, p0y, p1x, p1y), _point_segment(bx, by, p0x, p0y, p1x, p1y)),
    )
    return d <= 0.0


@numba.njit(cache=True)
def _no_crossing(a: Array, b: Array, lo: Array, hi: Array, order: NDArray[np.int64]) -> bool:
    k = len(a)
    for s in range(k):
        i = order[s]
        for t in range(s + 1, k):
            j = order[t]
            if lo[j, 0] > hi[i, 0]:
                break  # every later edge starts right of edge i
            if lo[j, 1] > hi[i, 1] or lo[i, 1] > hi[j, 1]:
                continue
            if j == i or (j + 1) % k == i or (i + 1) % k == j:
                continue  # adjacent edges share a vertex
            if _segments_meet(a, b, a, b, i, j):
                return False
    return True
