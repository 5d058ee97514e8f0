"""Compiled queries of a shape world: nearest points, clearances, through a bucket grid.

A shape world's obstacles are polygons (rectangles included). Their edges are packed in
arrays, and a uniform grid of buckets lists, for each bucket, the obstacles whose bounding
box overlaps it. A query within ``reach`` of a point looks only at the buckets that the
square ``[x - reach, x + reach] x [y - reach, y + reach]`` covers, so its cost depends on
the obstacles near the point, not on how many the world holds. Everything is exact.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "ShapeArrays",
    "build_shape_arrays",
    "shape_near",
    "shape_clearance",
    "shape_segment_clearance",
    "shape_raster",
    "BUCKET",
]

BUCKET = 1.0
"""Side of a bucket, metres: about the size of a query window of the default rho0."""


class ShapeArrays(NamedTuple):
    """A shape world packed for the kernels (see the module docstring)."""

    ax: NDArray[np.float64]  # (E,) edge starts
    ay: NDArray[np.float64]
    bx: NDArray[np.float64]  # (E,) edge ends
    by: NDArray[np.float64]
    starts: NDArray[np.int64]  # (M + 1,) edges of obstacle i: starts[i] .. starts[i + 1]
    width: float
    height: float
    border: int  # id of the first of the four border walls (left, right, bottom, top)
    x0: float  # lower-left corner of the bucket grid
    y0: float
    nbx: int
    nby: int
    bstart: NDArray[np.int64]  # (nbx * nby + 1,) bucket j lists bitems[bstart[j]:bstart[j+1]]
    bitems: NDArray[np.int64]


def build_shape_arrays(
    shapes: list[NDArray[np.float64]], width: float, height: float
) -> ShapeArrays:
    """Pack obstacle outlines (border walls last, four of them) into :class:`ShapeArrays`."""
    a = np.concatenate(shapes)
    b = np.concatenate([np.roll(s, -1, axis=0) for s in shapes])
    starts = np.cumsum([0] + [len(s) for s in shapes]).astype(np.int64)
    boxes = np.array([[*s.min(axis=0), *s.max(axis=0)] for s in shapes])
    x0, y0 = float(boxes[:, 0].min()), float(boxes[:, 1].min())
    nbx = max(1, math.ceil((boxes[:, 2].max() - x0) / BUCKET))
    nby = max(1, math.ceil((boxes[:, 3].max() - y0) / BUCKET))
    lists: list[list[int]] = [[] for _ in range(nbx * nby)]
    for i, (bx0, by0, bx1, by1) in enumerate(boxes):
        c0, c1 = _span(bx0, bx1, x0, nbx)
        r0, r1 = _span(by0, by1, y0, nby)
        for r in range(r0, r1 + 1):
            for c in range(c0, c1 + 1):
                lists[r * nbx + c].append(i)
    bstart = np.cumsum([0] + [len(items) for items in lists]).astype(np.int64)
    bitems = np.array([i for items in lists for i in items], dtype=np.int64)
    return ShapeArrays(
        np.ascontiguousarray(a[:, 0]),
        np.ascontiguousarray(a[:, 1]),
        np.ascontiguousarray(b[:, 0]),
        np.ascontiguousarray(b[:, 1]),
        starts,
        float(width),
        float(height),
        len(shapes) - 4,
        x0,
        y0,
        nbx,
        nby,
        bstart,
        bitems,
    )


def _span(lo: float, hi: float, origin: float, count: int) -> tuple[int, int]:
    first = min(max(int(math.floor((lo - origin) / BUCKET)), 0), count - 1)
    last = min(max(int(math.floor((hi - origin) / BUCKET)), 0), count - 1)
    return first, last


@numba.njit(cache=True)
def _obstacle_distance(s: ShapeArrays, i: int, px: float, py: float) -> tuple[float, float, float]:
    """Distance from (px, py) to obstacle ``i`` and its nearest point (0 and p inside)."""
    best = np.inf
    qx = px
    qy = py
    inside = False
    for e in range(s.starts[i], s.starts[i + 1]):
        ax, ay, bx, by = s.ax[e], s.ay[e], s.bx[e], s.by[e]
        dx, dy = bx - ax, by - ay
        len2 = dx * dx + dy * dy
        t = ((px - ax) * dx + (py - ay) * dy) / len2 if len2 > 0.0 else 0.0
        t = min(max(t, 0.0), 1.0)
        cx, cy = ax + t * dx, ay + t * dy
        d = math.hypot(px - cx, py - cy)
        if d < best:
            best, qx, qy = d, cx, cy
        if (ay > py) != (by > py) and px < ax + (py - ay) * dx / (by - ay):
            inside = not inside
    if not inside and i >= s.border:
        k = i - s.border  # off the floor is inside the border wall on that side
        inside = (
            (k == 0 and px <= 0.0)
            or (k == 1 and px >= s.width)
            or (k == 2 and py <= 0.0)
            or (k == 3 and py >= s.height)
        )
    if inside:
        return 0.0, px, py
    return best, qx, qy


@numba.njit(cache=True)
def _candidates(
    s: ShapeArrays, xlo: float, ylo: float, xhi: float, yhi: float
) -> NDArray[np.int64]:
    """Ids (ascending, each once) of obstacles listed in the buckets the box covers."""
    m = len(s.starts) - 1
    if not (np.isfinite(xlo) and np.isfinite(xhi) and np.isfinite(ylo) and np.isfinite(yhi)):
        return np.arange(m)
    c0 = min(max(int(math.floor((xlo - s.x0) / BUCKET)), 0), s.nbx - 1)
    c1 = min(max(int(math.floor((xhi - s.x0) / BUCKET)), 0), s.nbx - 1)
    r0 = min(max(int(math.floor((ylo - s.y0) / BUCKET)), 0), s.nby - 1)
    r1 = min(max(int(math.floor((yhi - s.y0) / BUCKET)), 0), s.nby - 1)
    seen = np.zeros(m, dtype=np.bool_)
    count = 0
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            j = r * s.nbx + c
            for q in range(s.bstart[j], s.bstart[j + 1]):
                i = s.bitems[q]
                if not seen[i]:
                    seen[i] = True
                    count += 1
    out = np.empty(count, dtype=np.int64)
    k = 0
    for i in range(m):
        if seen[i]:
            out[k] = i
            k += 1
    return out


@numba.njit(cache=True)
def shape_near(
    s: ShapeArrays,
    px: float,
    py: float,
    reach: float,
    ids: NDArray[np.int64],
    dist: NDArray[np.float64],
    qx: NDArray[np.float64],
    qy: NDArray[np.float64],
) -> int:
    """Obstacles within ``reach`` of (px, py), ascending ids, into the ``out`` arrays.

    The arrays must hold one entry per obstacle; returns how many were filled.
    """
    cand = _candidates(s, px - reach, py - reach, px + reach, py + reach)
    k = 0
    for i in cand:
        d, x, y = _obstacle_distance(s, i, px, py)
        if d <= reach:
            ids[k] = i
            dist[k] = d
            qx[k] = x
            qy[k] = y
            k += 1
    return k


@numba.njit(cache=True)
def shape_clearance(s: ShapeArrays, px: float, py: float, reach: float) -> float:
    """Distance to the nearest obstacle when below ``reach`` (exact), else >= ``reach``."""
    best = np.inf
    for i in _candidates(s, px - reach, py - reach, px + reach, py + reach):
        d = _obstacle_distance(s, i, px, py)[0]
        if d < best:
            best = d
    return best


@numba.njit(cache=True)
def _segments_gap(
    px: float, py: float, rx: float, ry: float, ax: float, ay: float, bx: float, by: float
) -> float:
    """Distance between segments p-r and a-b (0 when they cross)."""
    d1 = (rx - px) * (ay - py) - (ry - py) * (ax - px)
    d2 = (rx - px) * (by - py) - (ry - py) * (bx - px)
    d3 = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
    d4 = (bx - ax) * (ry - ay) - (by - ay) * (rx - ax)
    if d1 * d2 < 0.0 and d3 * d4 < 0.0:
        return 0.0
    return min(
        min(_point_segment(px, py, ax, ay, bx, by), _point_segment(rx, ry, ax, ay, bx, by)),
        min(_point_segment(ax, ay, px, py, rx, ry), _point_segment(bx, by, px, py, rx, ry)),
    )


@numba.njit(cache=True, inline="always")
def _point_segment(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    dx, dy = bx - ax, by - ay
    len2 = dx * dx + dy * dy
    t = ((px - ax) * dx + (py - ay) * dy) / len2 if len2 > 0.0 else 0.0
    t = min(max(t, 0.0), 1.0)
    return math.hypot(px - (ax + t * dx), py - (ay + t * dy))


@numba.njit(cache=True)
def shape_segment_clearance(
    s: ShapeArrays, px: float, py: float, rx: float, ry: float, reach: float
) -> float:
    """Distance from segment p-r to the nearest obstacle when below ``reach``, else >= it."""
    if _off_floor(s, px, py) or _off_floor(s, rx, ry):
        return 0.0
    cand = _candidates(
        s, min(px, rx) - reach, min(py, ry) - reach, max(px, rx) + reach, max(py, ry) + reach
    )
    best = np.inf
    for i in cand:
        if _obstacle_distance(s, i, px, py)[0] == 0.0:
            return 0.0
        for e in range(s.starts[i], s.starts[i + 1]):
            d = _segments_gap(px, py, rx, ry, s.ax[e], s.ay[e], s.bx[e], s.by[e])
            if d < best:
                best = d
    return best


@numba.njit(cache=True, inline="always")
def _off_floor(s: ShapeArrays, x: float, y: float) -> bool:
    return x <= 0.0 or x >= s.width or y <= 0.0 or y >= s.height


@numba.njit(cache=True)
def shape_raster(
    s: ShapeArrays,
    boxes: NDArray[np.float64],
    rows: int,
    cols: int,
    res: float,
    inflation: float,
) -> NDArray[np.bool_]:
    """Cells (row 0 on top) whose centre lies within ``inflation`` of an obstacle."""
    occ = np.zeros((rows, cols), dtype=np.bool_)
    for i in range(len(s.starts) - 1):
        c0 = max(int(math.ceil((boxes[i, 0] - inflation) / res - 0.5)), 0)
        c1 = min(int(math.floor((boxes[i, 2] + inflation) / res - 0.5)), cols - 1)
        b0 = max(int(math.ceil((boxes[i, 1] - inflation) / res - 0.5)), 0)  # rows from bottom
        b1 = min(int(math.floor((boxes[i, 3] + inflation) / res - 0.5)), rows - 1)
        for rb in range(b0, b1 + 1):
            y = (rb + 0.5) * res
            r = rows - 1 - rb
            for c in range(c0, c1 + 1):
                if occ[r, c]:
                    continue
                if _obstacle_distance(s, i, (c + 0.5) * res, y)[0] <= inflation:
                    occ[r, c] = True
    return occ
