"""Robot footprints as Nav2 writes them: a polygon in the robot's frame, padded.

A footprint is a list of points ``[x, y]`` in the robot's frame (x forward, y left, metres),
the polygon's vertices in order, as Nav2's ``footprint`` parameter (and ROS 1 costmap_2d's)
gives them; ``footprint_padding`` moves every vertex away from the robot's axes by that much
along each axis (costmap_2d's ``padFootprint``: ``x += sign(x) * padding``, the same for y),
so a box of half-sides ``a, b`` padded by ``p`` is the box of half-sides ``a + p, b + p``.

From the padded polygon, as costmap_2d's ``calculateMinAndMaxDistances`` computes them: the
*inscribed* radius, the least distance from the centre to an edge (or a vertex), and the
*circumscribed* radius, the greatest distance from the centre to a vertex. Inside the
inscribed disc every orientation of the robot is in collision; outside the circumscribed
one none is.

The distance kernels here work on plain arrays (robot side: they know nothing of the world):
:func:`polygon_distance` from a point to the polygon in the robot's frame (0 inside), and
:func:`footprint_gap`, the least distance from the footprint at a pose to a set of points.

Examples
--------
>>> v = pad_footprint(((-0.21, -0.165), (-0.21, 0.165), (0.21, 0.165), (0.21, -0.165)), 0.1)
>>> [[round(float(c), 3) for c in p] for p in v]
[[-0.31, -0.265], [-0.31, 0.265], [0.31, 0.265], [0.31, -0.265]]
>>> [round(r, 6) for r in footprint_radii(v)]
[0.265, 0.40783]
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba
import numpy as np
from numpy.typing import NDArray

from .core_robot import ParameterError

__all__ = [
    "pad_footprint",
    "footprint_radii",
    "check_footprint",
    "polygon_distance",
    "footprint_gap",
    "footprint_gap_cs",
    "footprint_distances",
    "footprint_world",
]

Vec = NDArray[np.float64]


def _sign0(v: float) -> float:
    return 1.0 if v > 0.0 else -1.0 if v < 0.0 else 0.0


def pad_footprint(points: Sequence[Sequence[float]] | Vec, padding: float) -> Vec:
    """The vertices ``(K, 2)`` of ``points`` padded as costmap_2d pads them (module docstring)."""
    v = np.array(points, dtype=np.float64).reshape(-1, 2)
    for p in v:
        p[0] += _sign0(p[0]) * padding
        p[1] += _sign0(p[1]) * padding
    v.setflags(write=False)
    return v


def footprint_radii(vertices: Vec) -> tuple[float, float]:
    """``(inscribed, circumscribed)`` radius of a footprint polygon about the robot's centre,
    as costmap_2d's ``calculateMinAndMaxDistances``: the least and the greatest of the
    distances from the centre to each vertex and to each edge's line segment."""
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 2)
    lo, hi = math.inf, 0.0
    for i in range(len(v)):
        a, b = v[i], v[(i + 1) % len(v)]
        vertex = math.hypot(a[0], a[1])
        edge = _segment_distance(0.0, 0.0, a[0], a[1], b[0], b[1])
        lo = min(lo, vertex, edge)
        hi = max(hi, vertex, edge)
    return float(lo), float(hi)


def _crosses(a: Vec, b: Vec, c: Vec, d: Vec) -> bool:
    def orient(p: Vec, q: Vec, r: Vec) -> float:
        return float((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))

    return (orient(a, b, c) * orient(a, b, d) < 0) and (orient(c, d, a) * orient(c, d, b) < 0)


def check_footprint(points: object, padding: float) -> tuple[tuple[float, float], ...]:
    """``points`` as a tuple of ``(x, y)`` floats when they make a footprint: at least 3
    finite points, a simple polygon of non-zero area whose padded form holds the robot's
    centre strictly inside; else :class:`ParameterError` saying what is wrong.

    Examples
    --------
    >>> check_footprint([[0.2, 0.1], [-0.2, 0.1], [-0.2, -0.1], [0.2, -0.1]], 0.0)[0]
    (0.2, 0.1)
    >>> check_footprint([[1.0, 1.0], [2.0, 1.0], [2.0, 2.0]], 0.0)
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: robot.footprint must hold the robot's centre (0, 0) inside it, got [[1.0, 1.0], [2.0, 1.0], [2.0, 2.0]]
    """  # noqa: E501
    shown = repr(points)[:120]
    try:
        v = np.array(points, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(
            f"robot.footprint must be a list of [x, y] points, got {shown}"
        ) from None
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
        raise ParameterError(f"robot.footprint must be at least 3 [x, y] points, got {shown}")
    if len(v) > 64:
        raise ParameterError(f"robot.footprint must have at most 64 points, got {len(v)}")
    if not np.all(np.isfinite(v)) or np.abs(v).max() > 5.0:
        raise ParameterError(f"robot.footprint points must be finite, within 5 m, got {shown}")
    n = len(v)
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue
            if _crosses(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n]):
                raise ParameterError("robot.footprint is not simple: two of its edges cross")
    area = 0.5 * float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))
    if abs(area) < 1e-9:
        raise ParameterError(f"robot.footprint has zero area: {shown}")
    padded = pad_footprint(v, padding)
    if not _inside(padded, 0.0, 0.0) or footprint_radii(padded)[0] <= 0.0:
        raise ParameterError(
            f"robot.footprint must hold the robot's centre (0, 0) inside it, got {shown}"
        )
    return tuple((float(x), float(y)) for x, y in v)


def _inside(v: Vec, px: float, py: float) -> bool:
    inside = False
    for i in range(len(v)):
        ax, ay = v[i]
        bx, by = v[(i + 1) % len(v)]
        if (ay > py) != (by > py) and px < ax + (py - ay) * (bx - ax) / (by - ay):
            inside = not inside
    return inside


@numba.njit(cache=True)
def _segment_distance(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    dx, dy = bx - ax, by - ay
    l2 = dx * dx + dy * dy
    t = 0.0 if l2 == 0.0 else min(max(((px - ax) * dx + (py - ay) * dy) / l2, 0.0), 1.0)
    return math.hypot(px - (ax + t * dx), py - (ay + t * dy))


@numba.njit(cache=True)
def polygon_distance(v: Vec, px: float, py: float) -> float:
    """Distance from ``(px, py)`` to the polygon ``v`` ``(K, 2)``, both in one frame; 0 on
    or inside it.

    >>> box = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    >>> polygon_distance(box, 4.0, 5.0), polygon_distance(box, 0.5, 0.0)
    (5.0, 0.0)
    """
    best = np.inf
    inside = False
    k = len(v)
    for i in range(k):
        ax, ay = v[i, 0], v[i, 1]
        j = i + 1 if i + 1 < k else 0
        bx, by = v[j, 0], v[j, 1]
        best = min(best, _segment_distance(px, py, ax, ay, bx, by))
        if (ay > py) != (by > py) and px < ax + (py - ay) * (bx - ax) / (by - ay):
            inside = not inside
    return 0.0 if inside else best


@numba.njit(cache=True)
def footprint_gap(
    v: Vec, points: Vec, x: float, y: float, yaw: float, circumscribed: float, cap: float
) -> float:
    """Least distance from the footprint ``v`` (robot frame) at pose ``(x, y, yaw)`` to
    ``points`` ``(M, 2)`` (world frame), 0 when one lies on or inside it; ``cap`` when
    none is nearer than ``cap`` (points farther than ``circumscribed + cap`` from the
    centre are skipped: none of them can be nearer).

    >>> box = np.array([[-0.3, -0.2], [0.3, -0.2], [0.3, 0.2], [-0.3, 0.2]])
    >>> pts = np.array([[0.0, 1.0], [2.0, 0.0]])
    >>> round(footprint_gap(box, pts, 0.0, 0.0, 0.0, 0.37, 5.0), 9)  # 1 - 0.2 above
    0.8
    >>> round(footprint_gap(box, pts, 0.0, 0.0, math.pi / 2, 0.37, 5.0), 9)  # turned
    0.7
    """
    return footprint_gap_cs(v, points, x, y, math.cos(yaw), math.sin(yaw), circumscribed, cap)


@numba.njit(cache=True)
def footprint_gap_cs(
    v: Vec, points: Vec, x: float, y: float, c: float, s: float, circumscribed: float, cap: float
) -> float:
    """:func:`footprint_gap` with the heading as its cosine ``c`` and sine ``s``."""
    best = cap
    far = (circumscribed + cap) ** 2
    for i in range(len(points)):
        dx, dy = points[i, 0] - x, points[i, 1] - y
        if dx * dx + dy * dy > far:
            continue
        d = polygon_distance(v, c * dx + s * dy, -s * dx + c * dy)
        if d < best:
            best = d
            if d == 0.0:
                return 0.0
    return best


def footprint_distances(v: Vec, points: Vec, pose: Sequence[float] | Vec) -> Vec:
    """Distance ``(M,)`` from the footprint ``v`` at ``pose`` to each of ``points`` ``(M, 2)``.

    >>> box = np.array([[-0.3, -0.2], [0.3, -0.2], [0.3, 0.2], [-0.3, 0.2]])
    >>> footprint_distances(box, np.array([[1.0, 0.0], [0.0, 1.0]]), (0.0, 0.0, 0.0)).round(9)
    array([0.7, 0.8])
    """
    pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
    return _distances(np.ascontiguousarray(v), pts, float(pose[0]), float(pose[1]), float(pose[2]))


@numba.njit(cache=True)
def _distances(v: Vec, points: Vec, x: float, y: float, yaw: float) -> Vec:
    c, s = math.cos(yaw), math.sin(yaw)
    out = np.empty(len(points))
    for i in range(len(points)):
        dx, dy = points[i, 0] - x, points[i, 1] - y
        out[i] = polygon_distance(v, c * dx + s * dy, -s * dx + c * dy)
    return out


def footprint_world(v: Vec, pose: Sequence[float]) -> Vec:
    """The footprint's vertices ``(K, 2)`` in the world at ``pose`` ``(x, y, yaw)``.

    >>> footprint_world(np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, -1.0]]), (2.0, 0.0, math.pi))
    array([[ 1.,  0.],
           [ 2., -1.],
           [ 3.,  1.]])
    """
    c, s = math.cos(pose[2]), math.sin(pose[2])
    v = np.asarray(v, dtype=np.float64).reshape(-1, 2)
    out = np.column_stack(
        [pose[0] + c * v[:, 0] - s * v[:, 1], pose[1] + s * v[:, 0] + c * v[:, 1]]
    )
    return np.round(out, 12) + 0.0
