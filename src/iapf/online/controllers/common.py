"""What the controllers share: following a path, obstacles from the scan, distances.

All of it works on the robot's side only: the plan, the pose and the scan.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from ..messages import Scan, sensor_pose

__all__ = [
    "PathFollower",
    "scan_obstacles",
    "scan_clusters",
    "min_distance",
    "simplify",
    "space",
]

Vec = NDArray[np.float64]


class PathFollower:
    """The global path and how far along it the robot is (never going back)."""

    def __init__(self) -> None:
        self.set_path(np.empty((0, 2)))

    def set_path(self, path: Vec) -> None:
        self.path = np.ascontiguousarray(path, dtype=np.float64).reshape(-1, 2)
        seg = np.hypot(*np.diff(self.path, axis=0).T) if len(self.path) > 1 else np.zeros(0)
        self.along = np.concatenate([[0.0], np.cumsum(seg)])  # arc length at each vertex
        self.index = 0

    @property
    def empty(self) -> bool:
        return len(self.path) == 0

    def advance(self, xy: Vec, window: float = 2.0) -> int:
        """Move the index to the nearest vertex within ``window`` metres of path ahead."""
        if self.empty:
            return 0
        self.index = _advance(self.path, self.along, self.index, float(xy[0]), float(xy[1]), window)
        return self.index

    def carrot(self, xy: Vec, lookahead: float) -> Vec:
        """The first point of the path ahead at least ``lookahead`` from ``xy`` (the
        segment crossing interpolated), or the path's end."""
        p = self.path
        x, y = float(xy[0]), float(xy[1])
        i = self.index
        while i < len(p) - 1:
            # the compiled scan skips the vertices clearly nearer than the lookahead; the
            # test itself stays Python's math.hypot (the C library's differs in the last bit)
            i = _beyond(p, i, x, y, lookahead)
            if i >= len(p) - 1:
                break
            if not math.hypot(p[i + 1, 0] - xy[0], p[i + 1, 1] - xy[1]) >= lookahead:
                i += 1
                continue
            a, b = p[i], p[i + 1]
            # solve |a + t (b - a) - xy| = lookahead for the larger root in [0, 1]
            d, f = b - a, a - xy
            qa, qb, qc = d @ d, 2 * (f @ d), f @ f - lookahead * lookahead
            disc = qb * qb - 4 * qa * qc
            t = (-qb + math.sqrt(max(disc, 0.0))) / (2 * qa) if qa > 0 else 1.0
            return a + min(max(t, 0.0), 1.0) * d
        return p[-1].copy()

    def remaining(self, xy: Vec) -> float:
        """Length of the path ahead, from ``xy``."""
        if self.empty:
            return 0.0
        p = self.path[self.index]
        return math.hypot(p[0] - xy[0], p[1] - xy[1]) + float(
            self.along[-1] - self.along[self.index]
        )


@numba.njit(cache=True)
def _advance(path: Vec, along: Vec, index: int, x: float, y: float, window: float) -> int:
    """:meth:`PathFollower.advance`'s new index: the first nearest vertex to ``(x, y)``
    among those from ``index`` up to ``window`` metres of path on (at least ``index``)."""
    reach = along[index] + window
    lo, hi = 0, len(along)  # numpy.searchsorted(along, reach, side="right")
    while lo < hi:
        mid = (lo + hi) // 2
        if reach < along[mid]:
            hi = mid
        else:
            lo = mid + 1
    stop = max(lo, index + 1)
    best, at = np.inf, index
    for i in range(index, min(stop, len(path))):
        d = (path[i, 0] - x) ** 2 + (path[i, 1] - y) ** 2
        if d < best:
            best, at = d, i
    return at


@numba.njit(cache=True)
def _beyond(path: Vec, i: int, x: float, y: float, lookahead: float) -> int:
    """The first ``k >= i`` whose next vertex is not clearly nearer to ``(x, y)`` than
    ``lookahead`` (its squared distance below the square of ``lookahead`` less 1e-9 of
    it: the hypot is correctly rounded to an ulp, far inside that margin), or the last."""
    near = (lookahead * (1.0 - 1e-9)) ** 2 if lookahead > 0.0 else -1.0
    for k in range(i, len(path) - 1):
        dx, dy = path[k + 1, 0] - x, path[k + 1, 1] - y
        if not dx * dx + dy * dy < near:
            return k
    return len(path) - 1


@numba.njit(cache=True)
def _point_segment(
    px: float, py: float, ax: float, ay: float, bx: float, by: float
) -> tuple[float, float, float]:
    dx, dy = bx - ax, by - ay
    l2 = dx * dx + dy * dy
    t = 0.0 if l2 == 0.0 else min(max(((px - ax) * dx + (py - ay) * dy) / l2, 0.0), 1.0)
    qx, qy = ax + t * dx, ay + t * dy
    return math.hypot(px - qx, py - qy), qx, qy


@numba.njit(cache=True)
def _clusters(
    x: float,
    y: float,
    yaw: float,
    ca: Vec,
    sa: Vec,
    ranges: Vec,
    gap: float,
    reach: float,
    out: Vec,
    ox: float,
    oy: float,
) -> int:
    """Rows ``dist, qx, qy, cx, cy, span`` of ``out``, one per cluster within ``reach``:
    distance and nearest point, centroid of the hits, distance from first to last hit.
    The beams start at the scanner ``(ox, oy)`` heading ``yaw``; distances are from the
    robot's centre ``(x, y)``."""
    k = 0
    best, bx, by = np.inf, 0.0, 0.0
    lx, ly = 0.0, 0.0
    fx, fy, sx, sy, count = 0.0, 0.0, 0.0, 0.0, 0
    open_ = False
    cy_, sy_ = math.cos(yaw), math.sin(yaw)
    spread = abs(math.atan2(ca[0] * sa[1] - sa[0] * ca[1], ca[0] * ca[1] + sa[0] * sa[1]))
    for b in range(len(ranges) + 1):
        r = ranges[b] if b < len(ranges) else np.inf
        joined = False
        if math.isfinite(r):
            hx = ox + r * (cy_ * ca[b] - sy_ * sa[b])
            hy = oy + r * (sy_ * ca[b] + cy_ * sa[b])
            joined = open_ and math.hypot(hx - lx, hy - ly) <= gap + 2.0 * r * spread
        if open_ and not joined:  # the cluster ends before this beam
            if best <= reach and k < len(out):
                out[k, 0], out[k, 1], out[k, 2] = best, bx, by
                out[k, 3], out[k, 4] = sx / count, sy / count
                out[k, 5] = math.hypot(lx - fx, ly - fy)
                k += 1
            open_ = False
        if not math.isfinite(r):
            continue
        if joined:
            d, cx, cy = _point_segment(x, y, lx, ly, hx, hy)
        else:
            open_ = True
            d, cx, cy = math.hypot(hx - x, hy - y), hx, hy
            best = np.inf
            fx, fy, sx, sy, count = hx, hy, 0.0, 0.0, 0
        if d < best:
            best, bx, by = d, cx, cy
        sx, sy, count = sx + hx, sy + hy, count + 1
        lx, ly = hx, hy
    return k


def scan_clusters(scan: Scan, pose: Vec, gap: float, reach: float, most: int = 64) -> Vec:
    """The sensed obstacles within ``reach`` of the robot (see :func:`scan_obstacles`) as
    rows ``(K, 6)``: distance from the centre, nearest point ``x, y``, centroid of the
    hits ``x, y``, and the distance from the first hit to the last (its size, seen)."""
    out = np.empty((most, 6))
    sensor = sensor_pose(scan, pose)
    k = _clusters(
        float(pose[0]),
        float(pose[1]),
        float(sensor[2]),
        *scan.units(),
        np.ascontiguousarray(scan.ranges),
        gap,
        reach,
        out,
        float(sensor[0]),
        float(sensor[1]),
    )
    return out[:k]


def scan_obstacles(
    scan: Scan, pose: Vec, gap: float, reach: float, most: int = 64
) -> tuple[Vec, Vec, Vec]:
    """The sensed obstacles within ``reach`` of the robot: runs of neighbouring beams whose
    hits lie within ``gap`` (plus the beams' spread) of each other, each with its nearest
    point on the polyline through its hits. Returns distances and nearest points
    ``(dist (K,), qx (K,), qy (K,))``.

    Examples
    --------
    >>> s = Scan(-0.1, 0.1, 0.1, 0.05, 10.0, np.array([1.0, 1.0, np.inf]))
    >>> d, qx, qy = scan_obstacles(s, np.zeros(3), 0.3, 5.0)
    >>> len(d), round(float(d[0]), 3)   # the two hits are one obstacle, nearest at its chord
    (1, 0.999)
    """
    c = scan_clusters(scan, pose, gap, reach, most)
    return c[:, 0].copy(), c[:, 1].copy(), c[:, 2].copy()


@numba.njit(cache=True)
def min_distance(points: Vec, x: float, y: float) -> float:
    """Distance from (x, y) to the nearest of ``points`` ``(M, 2)`` (``inf`` if none)."""
    best = np.inf
    for i in range(len(points)):
        best = min(best, (points[i, 0] - x) ** 2 + (points[i, 1] - y) ** 2)
    return math.sqrt(best)


def simplify(path: Vec, tolerance: float) -> Vec:
    """Ramer-Douglas-Peucker: the fewest vertices whose polyline stays within
    ``tolerance`` of ``path``.

    Examples
    --------
    >>> simplify(np.array([[0.0, 0.0], [1.0, 0.05], [2.0, 0.0], [2.0, 2.0]]), 0.1).tolist()
    [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]]
    """
    keep = np.zeros(len(path), dtype=bool)
    keep[[0, -1]] = True
    stack = [(0, len(path) - 1)]
    while stack:
        i, j = stack.pop()
        if j <= i + 1:
            continue
        a, b = path[i], path[j]
        d = b - a
        n = math.hypot(*d)
        seg = path[i + 1 : j] - a
        off = np.abs(seg[:, 0] * d[1] - seg[:, 1] * d[0]) / n if n > 0 else np.hypot(*seg.T)
        m = int(np.argmax(off))
        if off[m] > tolerance:
            keep[i + 1 + m] = True
            stack += [(i, i + 1 + m), (i + 1 + m, j)]
    return path[keep]


def space(points: Vec, spacing: float) -> Vec:
    """Insert evenly spaced points so that no two neighbours are over ``spacing`` apart.

    Examples
    --------
    >>> space(np.array([[0.0, 0.0], [3.0, 0.0]]), 2.0).tolist()
    [[0.0, 0.0], [1.5, 0.0], [3.0, 0.0]]
    """
    out = [points[0]]
    for a, b in zip(points[:-1], points[1:], strict=True):
        pieces = max(1, math.ceil(math.hypot(*(b - a)) / spacing - 1e-9))
        out += [a + (b - a) * (k / pieces) for k in range(1, pieces + 1)]
    return np.array(out)
