"""Exact queries over a packed world (:mod:`iapf.world.packed`), compiled.

A query within ``reach`` of a point looks only at the parts in the buckets that the square
``[x - reach, x + reach] x [y - reach, y + reach]`` covers: its cost follows the parts near
the point, not the size of the map or the number of obstacles. Everything is exact:
distances to boxes by clamping, to polygons by their edges, with inside tests.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from ..nrtfree import inlined, refcount_free
from .packed import Packed, pack
from .protocol import Nearest

__all__ = [
    "Packed",
    "pack",
    "packed_near",
    "packed_near_sides",
    "part_buffer",
    "found_buffer",
    "clearance_in",
    "segment_clearance_in",
    "segment_blocker_in",
    "parts_in_box",
    "segment_clearance_among",
    "packed_clearance",
    "packed_segment_clearance",
    "packed_raster",
    "packed_path_clearance",
    "packed_nearest",
]

Vec = NDArray[np.float64]
Ids = NDArray[np.int64]


# -- one part -----------------------------------------------------------------------------
@inlined
def _owner(w: Packed, p: int) -> int:
    nb = len(w.box_owner)
    return w.box_owner[p] if p < nb else w.poly_owner[p - nb]


@refcount_free
def _part_distance(w: Packed, p: int, px: float, py: float) -> tuple[float, float, float]:
    """Distance from (px, py) to part ``p`` and its nearest point ((0, px, py) inside)."""
    nb = len(w.box_owner)
    if p < nb:
        qx = min(max(px, w.box[p, 0]), w.box[p, 2])
        qy = min(max(py, w.box[p, 1]), w.box[p, 3])
        return math.hypot(px - qx, py - qy), qx, qy
    q = p - nb
    best = np.inf
    qx = px
    qy = py
    inside = False
    for e in range(w.poly_start[q], w.poly_start[q + 1]):
        ax, ay, bx, by = w.ax[e], w.ay[e], w.bx[e], w.by[e]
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
    if inside:
        return 0.0, px, py
    return best, qx, qy


@inlined
def _point_segment(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    dx, dy = bx - ax, by - ay
    len2 = dx * dx + dy * dy
    t = ((px - ax) * dx + (py - ay) * dy) / len2 if len2 > 0.0 else 0.0
    t = min(max(t, 0.0), 1.0)
    return math.hypot(px - (ax + t * dx), py - (ay + t * dy))


@inlined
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


@refcount_free
def _segment_part(w: Packed, p: int, px: float, py: float, rx: float, ry: float) -> float:
    """Distance from segment p-r to part ``p`` (0 when they meet)."""
    nb = len(w.box_owner)
    if p < nb:
        x0, y0, x1, y1 = w.box[p, 0], w.box[p, 1], w.box[p, 2], w.box[p, 3]
        # Liang-Barsky clip decides whether the segment enters the box
        t0, t1 = 0.0, 1.0
        hit = True
        for dim in range(2):
            a = px if dim == 0 else py
            d = (rx - px) if dim == 0 else (ry - py)
            lo = x0 if dim == 0 else y0
            hi = x1 if dim == 0 else y1
            if d == 0.0:
                if a < lo or a > hi:
                    hit = False
            else:
                ta, tb = (lo - a) / d, (hi - a) / d
                t0 = max(t0, min(ta, tb))
                t1 = min(t1, max(ta, tb))
        if hit and t0 <= t1:
            return 0.0
        best = min(_part_distance(w, p, px, py)[0], _part_distance(w, p, rx, ry)[0])
        best = min(best, _point_segment(x0, y0, px, py, rx, ry))
        best = min(best, _point_segment(x1, y0, px, py, rx, ry))
        best = min(best, _point_segment(x1, y1, px, py, rx, ry))
        return min(best, _point_segment(x0, y1, px, py, rx, ry))
    if _part_distance(w, p, px, py)[0] == 0.0:
        return 0.0
    q = p - nb
    best = np.inf
    for e in range(w.poly_start[q], w.poly_start[q + 1]):
        best = min(best, _segments_gap(px, py, rx, ry, w.ax[e], w.ay[e], w.bx[e], w.by[e]))
    return best


# -- queries ----------------------------------------------------------------------------
FEW_PARTS = 48
"""Up to this many parts, a query tests every part's bounding box instead of the buckets."""


@inlined
def _clamp_index(v: float, count: int) -> int:
    """floor(v) clamped to 0 .. count - 1 (in floats first: v may be huge)."""
    return int(math.floor(min(max(v, 0.0), count - 1.0)))


@refcount_free
def _candidates(w: Packed, xlo: float, ylo: float, xhi: float, yhi: float, out: Ids) -> int:
    """Parts listed in the buckets that the box covers, each once (in bucket order), into
    ``out`` (room for every part); returns how many. In a world of few parts: those whose
    bounding box meets the box (looking at each is cheaper than walking the buckets)."""
    parts = len(w.part_box)
    if parts <= FEW_PARTS:
        m = 0
        for p in range(parts):
            b = w.part_box[p]
            if b[0] <= xhi and b[2] >= xlo and b[1] <= yhi and b[3] >= ylo:
                out[m] = p
                m += 1
        return m
    c0 = _clamp_index((xlo - w.x0) / w.bucket, w.nbx)
    c1 = _clamp_index((xhi - w.x0) / w.bucket, w.nbx)
    r0 = _clamp_index((ylo - w.y0) / w.bucket, w.nby)
    r1 = _clamp_index((yhi - w.y0) / w.bucket, w.nby)
    m = 0
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            j = r * w.nbx + c
            for q in range(w.bstart[j], w.bstart[j + 1]):
                p = w.bitems[q]
                # a part listed in several buckets counts in the first of them in the window
                if c == max(w.part_c0[p], c0) and r == max(w.part_r0[p], r0):
                    out[m] = p
                    m += 1
    return m


@numba.njit(cache=True)
def part_buffer(w: Packed) -> Ids:
    """Scratch room for the candidate parts of one query (one slot a part)."""
    return np.empty(max(len(w.part_box), 1), dtype=np.int64)


@numba.njit(cache=True)
def found_buffer(w: Packed) -> Vec:
    """Scratch room for the distance and nearest point of every candidate part of a query."""
    return np.empty(3 * max(len(w.part_box), 1))


@refcount_free
def packed_near(
    w: Packed,
    px: float,
    py: float,
    reach: float,
    ids: Ids,
    dist: Vec,
    qx: Vec,
    qy: Vec,
    buf: Ids,
) -> int:
    """Obstacles within ``reach`` (finite) of (px, py): ascending ids, exact distances and
    nearest points, written to the arrays (room for every obstacle); returns how many.
    ``buf`` is scratch room for the candidate parts (:func:`part_buffer`).
    """
    count = _candidates(w, px - reach, py - reach, px + reach, py + reach, buf)
    k = 0
    for i in range(count):
        p = buf[i]
        d, x, y = _part_distance(w, p, px, py)
        if d <= reach:
            k = _keep_nearest(ids, dist, qx, qy, k, _owner(w, p), d, x, y)
    _sort_by_id(ids, dist, qx, qy, k)
    return k


@inlined
def _keep_nearest(
    ids: Ids, dist: Vec, qx: Vec, qy: Vec, k: int, o: int, d: float, x: float, y: float
) -> int:
    """Point (x, y) at ``d`` of obstacle ``o`` kept if it is the obstacle's nearest so far (the
    first on ties) among the ``k`` kept; returns the new count."""
    j = 0
    while j < k and ids[j] != o:
        j += 1
    if j == k:
        ids[k] = o
        dist[k] = d
        qx[k] = x
        qy[k] = y
        return k + 1
    if d < dist[j]:
        dist[j] = d
        qx[j] = x
        qy[j] = y
    return k


@inlined
def _sort_by_id(ids: Ids, dist: Vec, qx: Vec, qy: Vec, k: int) -> None:
    """Ascending ids (k is small): insertion sort keeps equal keys in order."""
    for i in range(1, k):
        j = i
        while j > 0 and ids[j - 1] > ids[j]:
            ids[j - 1], ids[j] = ids[j], ids[j - 1]
            dist[j - 1], dist[j] = dist[j], dist[j - 1]
            qx[j - 1], qx[j] = qx[j], qx[j - 1]
            qy[j - 1], qy[j] = qy[j], qy[j - 1]
            j -= 1


SIDE_COS = -0.5
"""A part faces the robot from the *other side* of its obstacle when the direction from
it to the robot makes more than 120 degrees (cosine below this) with the direction from
the obstacle's nearest point; its weight ramps from 0 there to 1 at 180 degrees."""


@refcount_free
def packed_near_sides(
    w: Packed,
    px: float,
    py: float,
    reach: float,
    ids: Ids,
    dist: Vec,
    qx: Vec,
    qy: Vec,
    weight: Vec,
    buf: Ids,
    found: Vec,
) -> tuple[int, int]:
    """:func:`packed_near`, plus the nearest point of each obstacle on the robot's other
    side: ``(k, total)`` with the ``k`` nearest points first and the other sides after them.

    An obstacle that reaches round the robot (the two walls of a corridor on a grid map,
    which are one blocked region) has a nearest point that jumps from one wall to the other
    as the robot crosses the middle; its other side, where the direction to the robot turns
    more than 120 degrees from the nearest one, is counted as well, weighted up from 0 at
    120 degrees (``weight``), so the repulsion changes continuously. The arrays need room
    for twice the obstacles; ``found`` is scratch room for three floats a part
    (:func:`found_buffer`): each candidate's distance is computed once.
    """
    count = _candidates(w, px - reach, py - reach, px + reach, py + reach, buf)
    k = 0
    for i in range(count):
        p = buf[i]
        d, x, y = _part_distance(w, p, px, py)
        found[3 * i], found[3 * i + 1], found[3 * i + 2] = d, x, y
        if d <= reach:
            k = _keep_nearest(ids, dist, qx, qy, k, _owner(w, p), d, x, y)
    _sort_by_id(ids, dist, qx, qy, k)
    for j in range(k):
        weight[j] = 1.0
    if len(w.part_box) == w.obstacles:
        return k, k  # every obstacle is one part (a shape world): no other sides
    for j in range(k):
        weight[k + j] = 0.0
        dist[k + j] = np.inf
    for i in range(count):
        p = buf[i]
        d, x, y = found[3 * i], found[3 * i + 1], found[3 * i + 2]
        if d > reach or d <= 0.0:
            continue
        o = _owner(w, p)
        j = 0
        while ids[j] != o:
            j += 1
        if dist[j] <= 0.0 or d >= dist[k + j]:
            continue
        c = ((px - x) * (px - qx[j]) + (py - y) * (py - qy[j])) / (d * dist[j])
        if c < SIDE_COS:
            dist[k + j] = d
            qx[k + j] = x
            qy[k + j] = y
            weight[k + j] = min((SIDE_COS - c) / (1.0 + SIDE_COS), 1.0)
    total = k
    for j in range(k):
        if weight[k + j] > 0.0:
            ids[total] = ids[j]
            dist[total] = dist[k + j]
            qx[total] = qx[k + j]
            qy[total] = qy[k + j]
            weight[total] = weight[k + j]
            total += 1
    return k, total


@inlined
def _grow(w: Packed) -> float:
    """A first search radius: one bucket."""
    return w.bucket


@numba.njit(cache=True)
def packed_clearance(w: Packed, px: float, py: float, reach: float) -> float:
    """Distance to the nearest obstacle: exact when below ``reach`` (``inf`` searches
    windows of growing size until one holds a part within it)."""
    return clearance_in(w, px, py, reach, part_buffer(w))


@refcount_free
def clearance_in(w: Packed, px: float, py: float, reach: float, buf: Ids) -> float:
    """:func:`packed_clearance` with scratch room ``buf`` (:func:`part_buffer`)."""
    r = min(reach, _grow(w))
    while True:
        best = np.inf
        for i in range(_candidates(w, px - r, py - r, px + r, py + r, buf)):
            d = _part_distance(w, buf[i], px, py)[0]
            if d < best:
                best = d
        if best <= r or r >= reach or r > 1e12:
            return best
        r *= 4.0


@numba.njit(cache=True)
def packed_segment_clearance(
    w: Packed, px: float, py: float, rx: float, ry: float, reach: float
) -> float:
    """Distance from segment p-r to the nearest obstacle: exact when below ``reach``."""
    return segment_clearance_in(w, px, py, rx, ry, reach, part_buffer(w))


@refcount_free
def segment_clearance_in(
    w: Packed, px: float, py: float, rx: float, ry: float, reach: float, buf: Ids
) -> float:
    """:func:`packed_segment_clearance` with scratch room ``buf`` (:func:`part_buffer`)."""
    r = min(reach, _grow(w))
    while True:
        best = np.inf
        lo_x, lo_y, hi_x, hi_y = min(px, rx) - r, min(py, ry) - r, max(px, rx) + r, max(py, ry) + r
        for i in range(_candidates(w, lo_x, lo_y, hi_x, hi_y, buf)):
            d = _segment_part(w, buf[i], px, py, rx, ry)
            if d < best:
                best = d
                if d == 0.0:
                    return 0.0
        if best <= r or r >= reach or r > 1e12:
            return best
        r *= 4.0


@refcount_free
def segment_blocker_in(
    w: Packed, px: float, py: float, rx: float, ry: float, clear: float, hint: int, buf: Ids
) -> int:
    """A part closer than ``clear`` to segment p-r, ``hint`` (a part, or -1) tried first;
    -1 when there is none, which is when :func:`segment_clearance_in` with reach ``clear``
    is at least ``clear``.

    A line-of-sight test answers the same as that comparison, and faster where the way is
    blocked: the first part found closer ends it, and the part that blocked the previous
    sight line (the hint) often blocks the next one too.
    """
    if hint >= 0 and _segment_part(w, hint, px, py, rx, ry) < clear:
        return hint
    lo_x, lo_y = min(px, rx) - clear, min(py, ry) - clear
    hi_x, hi_y = max(px, rx) + clear, max(py, ry) + clear
    for i in range(_candidates(w, lo_x, lo_y, hi_x, hi_y, buf)):
        if _segment_part(w, buf[i], px, py, rx, ry) < clear:
            return buf[i]
    return -1


@refcount_free
def parts_in_box(w: Packed, xlo: float, ylo: float, xhi: float, yhi: float, buf: Ids) -> int:
    """Every part that may meet the box, each once, into ``buf``; returns how many (those
    listed in the buckets the box covers: a part that meets it is among them)."""
    return _candidates(w, xlo, ylo, xhi, yhi, buf)


PRUNE_SLACK = 1.0 + 1e-9
"""A part is passed over when its bounding box lies farther than this times the nearest
distance so far: the bound is exact up to rounding, and the slack keeps rounding from ever
passing over a part that is nearer."""


@refcount_free
def segment_clearance_among(
    w: Packed, parts: Ids, count: int, px: float, py: float, rx: float, ry: float, cap: float
) -> float:
    """``min(cap, d)``, ``d`` the distance from segment p-r to the nearest of
    ``parts[:count]``: the segment's clearance up to ``cap`` when the parts listed include
    every part within ``cap`` of it (as :func:`parts_in_box` of a box round it finds
    them), the same value as ``min(segment_clearance_in(..., cap), cap)``. A part whose
    bounding box lies farther than the nearest so far is passed over."""
    best = cap
    sx0, sx1 = min(px, rx), max(px, rx)
    sy0, sy1 = min(py, ry), max(py, ry)
    for i in range(count):
        p = parts[i]
        dx = max(w.part_box[p, 0] - sx1, sx0 - w.part_box[p, 2], 0.0)
        dy = max(w.part_box[p, 1] - sy1, sy0 - w.part_box[p, 3], 0.0)
        if dx * dx + dy * dy > best * best * PRUNE_SLACK:
            continue
        d = _segment_part(w, p, px, py, rx, ry)
        if d < best:
            best = d
            if d == 0.0:
                return 0.0
    return best


@numba.njit(cache=True)
def packed_path_clearance(w: Packed, path: Vec) -> float:
    """Distance from the polyline ``path`` (``(N, 2)``, N >= 1) to the nearest obstacle."""
    buf = part_buffer(w)
    best = clearance_in(w, path[0, 0], path[0, 1], np.inf, buf)
    for i in range(len(path) - 1):
        d = segment_clearance_in(
            w, path[i, 0], path[i, 1], path[i + 1, 0], path[i + 1, 1], best, buf
        )
        best = min(best, d)
        if best == 0.0:
            break
    return best


@numba.njit(cache=True)
def packed_raster(
    w: Packed, rows: int, cols: int, res: float, ox: float, oy: float, inflation: float
) -> NDArray[np.bool_]:
    """Cells (row 0 on top, lower-left corner at (ox, oy)) whose centre lies within
    ``inflation`` of an obstacle."""
    occ = np.zeros((rows, cols), dtype=np.bool_)
    for p in range(len(w.part_box)):
        c0 = max(int(math.ceil((w.part_box[p, 0] - inflation - ox) / res - 0.5)), 0)
        c1 = min(int(math.floor((w.part_box[p, 2] + inflation - ox) / res - 0.5)), cols - 1)
        b0 = max(int(math.ceil((w.part_box[p, 1] - inflation - oy) / res - 0.5)), 0)
        b1 = min(int(math.floor((w.part_box[p, 3] + inflation - oy) / res - 0.5)), rows - 1)
        for rb in range(b0, b1 + 1):
            y = oy + (rb + 0.5) * res
            r = rows - 1 - rb
            for c in range(c0, c1 + 1):
                if not occ[r, c] and _part_distance(w, p, ox + (c + 0.5) * res, y)[0] <= inflation:
                    occ[r, c] = True
    return occ


def packed_nearest(w: Packed, xy: NDArray[np.float64], reach: float) -> Nearest:
    """:class:`~iapf.world.Nearest` of the obstacles within ``reach`` of ``xy``.

    With an infinite ``reach``: the obstacles within the nearest one's distance (the
    nearest always among them).
    """
    x, y = float(xy[0]), float(xy[1])
    if not np.isfinite(reach):
        reach = float(packed_clearance(w, x, y, np.inf))
    m = max(w.obstacles, 1)
    ids = np.empty(m, dtype=np.int64)
    dist, qx, qy = np.empty(m), np.empty(m), np.empty(m)
    k = packed_near(w, x, y, float(reach), ids, dist, qx, qy, part_buffer(w))
    return Nearest(ids[:k], dist[:k], np.stack([qx[:k], qy[:k]], axis=1))


class PackedQueries:
    """``clearance`` and ``segment_clearance`` of the :class:`~iapf.world.protocol.World`
    protocol for any world with packed ``arrays``: the one implementation that
    :class:`~iapf.world.shapes.ShapeWorld` and :class:`~iapf.world.gridworld.GridWorld` share."""

    __slots__ = ()
    arrays: Packed

    def clearance(self, xy: NDArray[np.float64]) -> float:
        """Distance from ``xy`` to the nearest obstacle, metres (0 inside one)."""
        return float(packed_clearance(self.arrays, float(xy[0]), float(xy[1]), np.inf))

    def segment_clearance(self, a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
        """Smallest distance from the segment ``a``-``b`` to an obstacle, metres."""
        return float(
            packed_segment_clearance(
                self.arrays, float(a[0]), float(a[1]), float(b[0]), float(b[1]), np.inf
            )
        )
