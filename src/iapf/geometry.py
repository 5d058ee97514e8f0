"""Vectorised exact geometry kernels on plain arrays (points, segments, polygons).

Everything here is array-in/array-out so that it can be compiled later; the world
classes own validation and objects.
"""

from __future__ import annotations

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
    """
    ay, by = a[:, 1], b[:, 1]
    straddles = (ay > p[1]) != (by > p[1])
    with np.errstate(invalid="ignore", divide="ignore"):
        x_at = a[:, 0] + (p[1] - ay) * (b[:, 0] - a[:, 0]) / (by - ay)
    return (straddles & (p[0] < x_at)).astype(np.int64)


def polygon_is_simple(vertices: Array) -> bool:
    """True when no two non-adjacent edges of the closed polygon meet.

    Examples
    --------
    >>> polygon_is_simple(np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float))
    True
    >>> polygon_is_simple(np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float))
    False
    """
    k = len(vertices)
    a = vertices
    b = np.roll(vertices, -1, axis=0)
    for i in range(k):
        others = [j for j in range(k) if j != i and (j + 1) % k != i and (i + 1) % k != j]
        if not others:
            continue
        idx = np.array(others)
        if np.any(segments_distance(a[i], b[i], a[idx], b[idx]) <= 0.0):
            return False
    return True
