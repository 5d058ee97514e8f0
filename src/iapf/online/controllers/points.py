"""The scan's points near the robot, bucketed for fast clearance queries.

A controller asks the same question thousands of times a step (DWA: 400 trajectories x
17 poses; the safety check of ``iapf``: a few arcs): how far is this pose from the
nearest laser hit? :class:`PointGrid` buckets the hits into square cells of side ``cap``
around the robot, so that the nearest hit within ``cap`` is among the 3 x 3 cells around
the query: :func:`nearest` is exact below ``cap`` and returns ``cap`` beyond it (which is
all a critic that ignores far obstacles needs). :func:`free_arc` walks a constant-velocity
arc and returns how far the footprint gets before it comes within a margin of a hit;
:func:`stops_clear` drives the robot's own dynamics — a command held for one control
period, then braking — and says whether it comes to rest clear of every hit.
:class:`DistanceGrid` is the same question answered ahead of time, as a costmap is: the
distance to the nearest hit at the corners of a fine grid (exact there, capped), read by
its nearest hit at the nodes of a fine grid, and a query the exact distance to the
nearest of its four nodes' hits (:func:`grid_clearance`): a few nanoseconds, and never
less than the true distance by construction, rarely more (see the tests).

Robot side only: the points come from the scan.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from ..footprint import polygon_distance

__all__ = [
    "PointGrid",
    "point_grid",
    "nearest",
    "free_arc",
    "stops_clear",
    "DistanceGrid",
    "distance_grid",
    "grid_clearance",
]

Vec = NDArray[np.float64]
Ids = NDArray[np.int64]


class PointGrid(NamedTuple):
    """Points ``(M, 2)`` bucketed in an ``nx x ny`` grid of cells ``cell`` wide from
    ``(x0, y0)``; bucket ``j`` holds ``points[items[start[j] : start[j + 1]]]``."""

    points: Vec
    start: Ids
    items: Ids
    x0: float
    y0: float
    cell: float
    nx: int
    ny: int


@numba.njit(cache=True)
def _buckets(points: Vec, x0: float, y0: float, cell: float, nx: int, ny: int) -> tuple[Ids, Ids]:
    where = np.full(len(points), -1, dtype=np.int64)
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    for i in range(len(points)):
        cx = int(math.floor((points[i, 0] - x0) / cell))
        cy = int(math.floor((points[i, 1] - y0) / cell))
        if 0 <= cx < nx and 0 <= cy < ny:
            where[i] = cy * nx + cx
            start[where[i] + 1] += 1
    for j in range(nx * ny):
        start[j + 1] += start[j]
    fill = start[:-1].copy()
    items = np.empty(start[-1], dtype=np.int64)
    for i in range(len(points)):
        if where[i] >= 0:
            items[fill[where[i]]] = i
            fill[where[i]] += 1
    return start, items


@numba.njit(cache=True)
def _far(points: Vec, x: float, y: float) -> float:
    """``max(abs(points - (x, y)))``, NaN if any coordinate is (as numpy's max)."""
    far = 0.0
    for i in range(len(points)):
        for d in (abs(points[i, 0] - x), abs(points[i, 1] - y)):
            if d != d:
                return d
            if d > far:
                far = d
    return far


def point_grid(points: Vec, x: float, y: float, reach: float, cap: float) -> PointGrid:
    """The points within ``reach`` (plus ``cap``) of ``(x, y)``, in cells of side ``cap``.

    Examples
    --------
    >>> g = point_grid(np.array([[1.0, 0.0], [5.0, 5.0]]), 0.0, 0.0, 2.0, 0.5)
    >>> nearest(g, 0.8, 0.0), nearest(g, 0.0, 0.0)   # exact below the cap, the cap beyond
    (0.19999999999999996, 0.5)
    """
    if not cap > 0:
        raise ValueError(f"cap must be > 0, got {cap}")
    pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
    # no wider than the points: beyond them every query is answered cap anyway (a robot of
    # tiny deceleration reaches 1000 m: 16 million empty cells a step)
    far = _far(pts, x, y) if len(pts) else 0.0
    half = min(reach, far) + cap if math.isfinite(far) else reach + cap
    n = max(1, int(math.ceil(2 * half / cap)))
    x0, y0 = x - half, y - half
    start, items = _buckets(pts, x0, y0, cap, n, n)
    return PointGrid(pts, start, items, float(x0), float(y0), float(cap), n, n)


@numba.njit(cache=True)
def nearest(g: PointGrid, x: float, y: float) -> float:
    """Distance from ``(x, y)`` to the nearest point, or ``g.cell`` when none is nearer."""
    cx = int(math.floor((x - g.x0) / g.cell))
    cy = int(math.floor((y - g.y0) / g.cell))
    best = g.cell * g.cell
    for by in range(max(cy - 1, 0), min(cy + 2, g.ny)):
        for bx in range(max(cx - 1, 0), min(cx + 2, g.nx)):
            j = by * g.nx + bx
            for k in range(g.start[j], g.start[j + 1]):
                p = g.items[k]
                d = (g.points[p, 0] - x) ** 2 + (g.points[p, 1] - y) ** 2
                if d < best:
                    best = d
    return math.sqrt(best)


@numba.njit(cache=True)
def _clear(g: PointGrid, v: Vec, radius: float, x: float, y: float, yaw: float) -> float:
    """:func:`nearest` for a disc; for a footprint polygon ``v`` (robot frame), its
    distance to the nearest point plus ``radius`` (the distance a disc of ``radius`` would
    have from its centre, so that one ``clearance`` serves both), exact while the points
    within ``g.cell`` of the centre decide it."""
    if len(v) == 0:
        return nearest(g, x, y)
    circ = 0.0
    for i in range(len(v)):
        circ = max(circ, math.hypot(v[i, 0], v[i, 1]))
    c, s = math.cos(yaw), math.sin(yaw)
    cx = int(math.floor((x - g.x0) / g.cell))
    cy = int(math.floor((y - g.y0) / g.cell))
    best = max(g.cell - circ, 0.0)
    for by in range(max(cy - 1, 0), min(cy + 2, g.ny)):
        for bx in range(max(cx - 1, 0), min(cx + 2, g.nx)):
            j = by * g.nx + bx
            for k in range(g.start[j], g.start[j + 1]):
                p = g.items[k]
                dx, dy = g.points[p, 0] - x, g.points[p, 1] - y
                best = min(best, polygon_distance(v, c * dx + s * dy, -s * dx + c * dy))
    return best + radius


@numba.njit(cache=True)
def free_arc(
    g: PointGrid,
    x: float,
    y: float,
    yaw: float,
    curvature: float,
    length: float,
    clearance: float,
    ds: float,
    v: Vec,
    radius: float,
    body: float,
) -> float:
    """Arc length along the path of constant ``curvature`` (1/m, counter-clockwise > 0)
    from the pose that the centre travels while every point stays more than
    ``clearance`` away; ``length`` when it gets that far. A start already within
    ``clearance`` may still move where the clearance grows (away from the hit).
    A footprint polygon ``v`` (empty for a disc; see :func:`_clear` for ``radius``) is
    turned ``body`` radians from the direction of travel (a holonomic robot moving
    sideways)."""
    n = max(1, int(math.ceil(length / ds)))
    h = length / n
    now = _clear(g, v, radius, x, y, yaw - body)
    for k in range(1, n + 1):
        s = k * h
        if abs(curvature * s) < 1e-9:
            px, py = x + s * math.cos(yaw), y + s * math.sin(yaw)
        else:
            px = x + (math.sin(yaw + curvature * s) - math.sin(yaw)) / curvature
            py = y - (math.cos(yaw + curvature * s) - math.cos(yaw)) / curvature
        d = _clear(g, v, radius, px, py, yaw + curvature * s - body)
        if d <= clearance and d <= now:
            return (k - 1) * h
        now = d if d <= clearance else now
    return length


@numba.njit(cache=True)
def stops_clear(
    g: PointGrid,
    x: float,
    y: float,
    yaw: float,
    v: float,
    w: float,
    command_v: float,
    command_w: float,
    hold: float,
    brake: float,
    lim: Vec,
    clearance: float,
    h: float,
    fp: Vec,
    radius: float,
) -> tuple[bool, float]:
    """Whether a unicycle at ``(x, y, yaw)`` moving at ``(v, w)`` that drives
    ``(command_v, command_w)`` for ``hold`` seconds and then brakes at ``brake`` m/s^2
    (still turning towards ``command_w``) comes to rest with every point farther than
    ``clearance`` from its centre — or, where it starts nearer, never nearer than it was —
    and the least distance to a point on the way. The velocity follows the limits ``lim``
    (:meth:`~iapf.online.RobotModel.limits`) in steps of ``h`` seconds: the path the
    robot would really drive, not the arc of the command (a robot turning right keeps
    turning right for a while after it is told to turn left). A footprint polygon ``fp``
    (empty for a disc) is checked as it turns (see :func:`_clear` for ``radius``), until
    it stops turning too."""
    now = _clear(g, fp, radius, x, y, yaw)
    least = now
    safe = True
    t = 0.0
    while True:
        target = command_v if t < hold else 0.0
        dv = lim[3] * h if t < hold else brake * h
        v = min(max(v + min(max(target - v, -dv), dv), 0.0), lim[0])
        dw = lim[4] * h
        # a polygon also stops turning (its corners sweep): a disc keeps the command's turn
        turn = command_w if t < hold or len(fp) == 0 else 0.0
        w = min(max(w + min(max(turn - w, -dw), dw), -lim[2]), lim[2])
        nx = x + v * h * math.cos(yaw + 0.5 * w * h)
        ny = y + v * h * math.sin(yaw + 0.5 * w * h)
        x, y, yaw = nx, ny, yaw + w * h
        d = _clear(g, fp, radius, x, y, yaw)
        least = min(least, d)
        if d <= clearance and d < now:
            safe = False
        now = min(now, d) if d <= clearance else now
        t += h
        if t >= hold and v <= 0.0 and (len(fp) == 0 or w == 0.0):
            return safe, least


class DistanceGrid(NamedTuple):
    """For each node ``(x0 + i cell, y0 + j cell)`` of an ``(ny, nx)`` grid, the index of
    its nearest point within ``cap`` (``-1``: none)."""

    points: Vec
    label: Ids
    x0: float
    y0: float
    cell: float
    cap: float


@numba.njit(cache=True)
def _stamp(points: Vec, label: Ids, x0: float, y0: float, cell: float, cap: float) -> None:
    """Each point offers itself to the nodes within ``cap`` of it; a node keeps the
    nearest."""
    ny, nx = label.shape
    best = np.full((ny, nx), cap * cap)
    k = int(math.ceil(cap / cell))
    for p in range(len(points)):
        px, py = points[p, 0], points[p, 1]
        cj = int(round((py - y0) / cell))
        for j in range(max(cj - k, 0), min(cj + k + 1, ny)):
            dy = y0 + j * cell - py
            if dy * dy >= cap * cap:
                continue
            reach = math.sqrt(cap * cap - dy * dy)  # the nodes of this row within cap
            lo = max(int(math.ceil((px - reach - x0) / cell)), 0)
            hi = min(int(math.floor((px + reach - x0) / cell)), nx - 1)
            for i in range(lo, hi + 1):
                dx = x0 + i * cell - px
                d = dx * dx + dy * dy
                if d < best[j, i]:
                    best[j, i] = d
                    label[j, i] = p


def distance_grid(
    points: Vec, x: float, y: float, reach: float, cap: float, cell: float = 0.05
) -> DistanceGrid:
    """The nearest of ``points`` (within ``cap``) at the nodes of a grid ``cell`` apart
    covering ``reach`` around ``(x, y)``.

    Examples
    --------
    >>> g = distance_grid(np.array([[1.0, 0.0]]), 0.0, 0.0, 2.0, 0.75)
    >>> round(grid_clearance(g, 0.7, 0.01), 4), grid_clearance(g, -1.0, 0.0)
    (0.3002, 0.75)
    """
    if not (cap > 0 and cell > 0):
        raise ValueError(f"cap and cell must be > 0, got {cap}, {cell}")
    n = max(2, int(math.ceil(2 * reach / cell)) + 1)
    x0, y0 = x - reach, y - reach
    label = np.full((n, n), -1, dtype=np.int64)
    pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
    _stamp(pts, label, x0, y0, cell, cap)
    return DistanceGrid(pts, label, float(x0), float(y0), float(cell), float(cap))


@numba.njit(cache=True)
def grid_clearance(g: DistanceGrid, x: float, y: float) -> float:
    """The distance from ``(x, y)`` to the nearest of the points nearest to the four
    nodes around it (``cap`` when there is none within it, or outside the grid)."""
    ny, nx = g.label.shape
    i = int(math.floor((x - g.x0) / g.cell))
    j = int(math.floor((y - g.y0) / g.cell))
    if i < 0 or j < 0 or i >= nx - 1 or j >= ny - 1:
        return g.cap
    best = g.cap * g.cap
    for jj in range(j, j + 2):
        for ii in range(i, i + 2):
            p = g.label[jj, ii]
            if p >= 0:
                d = (g.points[p, 0] - x) ** 2 + (g.points[p, 1] - y) ** 2
                if d < best:
                    best = d
    return math.sqrt(best)
