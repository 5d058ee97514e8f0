"""A path that keeps what room there is: a grid search on a clearance cost, as a costmap's.

:func:`~iapf.online.planning.plan_path` on a binary map inflated by one radius finds the
shortest way that radius allows, and a shortest way hugs every obstacle at exactly that
radius. A footprint polygon (the Jackal's box) plans at its circumscribed radius where it
can, but one gap that only the inscribed radius passes forces the whole plan down to the
inscribed radius: every post on the way is then grazed at the box's half-width, where the
box can pass only aligned with the way and can turn nowhere. It wedges between two posts
that the path brushed on either side.

Nav2's costmap does otherwise: the cells within the inscribed radius of an obstacle are
lethal, and the cost of the cells beyond falls off with the distance up to the
circumscribed radius (plus an inflation margin), so that its planner takes the middle of a
gap and the open side of a post, and squeezes past a post only where it must.
:func:`clearance_path` is that search: A* over the 8-connected cells, each step costing
its length times ``1 + weight * f``, ``f`` rising from 0 at ``outer`` metres from the
nearest obstacle to 1 at ``inner`` (quadratically: a little room costs little, the last
centimetres much); cells nearer than ``inner`` are impassable. The octile distance is an
admissible heuristic (no step costs less than its length), so the path is the cheapest.

Examples
--------
>>> occ = np.zeros((30, 30), bool); occ[10:20, 13] = True   # a wall with room either side
>>> grid = OccupancyGrid(occ, 0.1)
>>> p = clearance_path(grid, np.array([0.55, 1.55]), np.array([2.55, 1.55]), 0.2, 0.6, 4.0)
>>> p[0].tolist(), p[-1].tolist(), bool(p[:, 1].min() < 0.95 or p[:, 1].max() > 2.05)
([0.55, 1.55], [2.55, 1.55], True)
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from .core_robot import OccupancyGrid, dilate

__all__ = ["clearance_cost", "clearance_path", "open_around"]

Vec = NDArray[np.float64]
SQRT2 = math.sqrt(2.0)


def clearance_cost(grid: OccupancyGrid, inner: float, outer: float, weight: float) -> Vec:
    """The cost factor of each cell of ``grid``: ``inf`` where its centre lies within
    ``inner`` metres of a blocked square (or off the map, which is blocked), ``1`` from
    ``outer`` on, ``1 + weight * ((outer - d) / (outer - inner))^2`` between.

    Examples
    --------
    >>> occ = np.zeros((9, 9), bool); occ[4, 0] = True
    >>> c = clearance_cost(OccupancyGrid(occ, 1.0), 0.6, 3.0, 4.0)
    >>> [round(float(v), 3) for v in c[4, :]]   # off the map too is blocked
    [inf, inf, 2.562, 1.174, 1.0, 1.0, 1.174, 2.562, inf]
    """
    lethal = dilate(grid, inner).occupied
    padded = np.pad(grid.occupied, 1, constant_values=True)
    d = ndimage.distance_transform_edt(~padded)[1:-1, 1:-1] * grid.resolution
    d = np.maximum(d - 0.5 * grid.resolution, 0.0)  # from the centre to the square's edge
    span = max(outer - inner, 1e-9)
    f = np.clip((outer - d) / span, 0.0, 1.0)
    cost = 1.0 + weight * f * f
    cost[lethal] = np.inf
    return np.asarray(cost, dtype=np.float64)


def open_around(
    occ: NDArray[np.bool_], raw: NDArray[np.bool_], grid: OccupancyGrid, xy: Vec, reach: float
) -> tuple[int, int]:
    """Open (in place) the cells of the inflated ``occ`` within ``reach`` of ``xy`` that
    are not occupied in ``raw`` themselves; the cell ``(row, col)`` of ``xy``.

    Examples
    --------
    >>> raw = np.zeros((3, 3), bool); raw[0, 0] = True
    >>> occ = np.ones((3, 3), bool)
    >>> open_around(occ, raw, OccupancyGrid(raw, 1.0), np.array([1.5, 1.5]), 1.0)
    (1, 1)
    >>> occ.astype(int).tolist()
    [[1, 0, 1], [0, 0, 0], [1, 0, 1]]
    """
    rows, cols = occ.shape
    r0, c0 = (int(v) for v in grid.xy_to_rc(xy))
    r0, c0 = min(max(r0, 0), rows - 1), min(max(c0, 0), cols - 1)
    k = int(math.ceil(reach / grid.resolution))
    rs = slice(max(r0 - k, 0), min(r0 + k + 1, rows))
    cs = slice(max(c0 - k, 0), min(c0 + k + 1, cols))
    centres = grid.rc_to_xy(np.stack(list(np.mgrid[rs, cs]), axis=-1))
    near = np.hypot(centres[..., 0] - xy[0], centres[..., 1] - xy[1]) <= reach
    occ[rs, cs] &= ~(near & ~raw[rs, cs])
    occ[r0, c0] = False
    return r0, c0


@numba.njit(cache=True)
def _search(cost: Vec, sr: int, sc: int, gr: int, gc: int) -> NDArray[np.int64]:
    """A* over the 8-connected cells of ``cost`` (a step costs its length in cells times
    the cost of the cell it enters); the cells ``(K, 2)`` from start to goal, empty if
    the goal is not reached."""
    rows, cols = cost.shape
    n = rows * cols
    g = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    closed = np.zeros(n, dtype=np.bool_)
    heap_f = np.empty(8 * n + 8)
    heap_i = np.empty(8 * n + 8, dtype=np.int64)
    size = 0
    start, goal = sr * cols + sc, gr * cols + gc
    g[start] = 0.0
    heap_f[0], heap_i[0], size = 0.0, start, 1
    drs = (-1, -1, -1, 0, 0, 1, 1, 1)
    dcs = (-1, 0, 1, -1, 1, -1, 0, 1)
    while size > 0:
        u = heap_i[0]
        size -= 1  # pop: move the last to the root and sift it down
        lf, li = heap_f[size], heap_i[size]
        k = 0
        while True:
            c = 2 * k + 1
            if c >= size:
                break
            if c + 1 < size and heap_f[c + 1] < heap_f[c]:
                c += 1
            if heap_f[c] >= lf:
                break
            heap_f[k], heap_i[k] = heap_f[c], heap_i[c]
            k = c
        heap_f[k], heap_i[k] = lf, li
        if closed[u]:
            continue
        closed[u] = True
        if u == goal:
            break
        ur, uc = u // cols, u % cols
        for j in range(8):
            vr, vc = ur + drs[j], uc + dcs[j]
            if vr < 0 or vr >= rows or vc < 0 or vc >= cols:
                continue
            v = vr * cols + vc
            if closed[v] or not math.isfinite(cost[vr, vc]):
                continue
            step = SQRT2 if drs[j] != 0 and dcs[j] != 0 else 1.0
            if step > 1.0 and (
                not math.isfinite(cost[ur, vc]) or not math.isfinite(cost[vr, uc])
            ):  # no corner cutting between two blocked cells
                continue
            ng = g[u] + step * cost[vr, vc]
            if ng < g[v]:
                g[v], parent[v] = ng, u
                dr, dc = abs(vr - gr), abs(vc - gc)
                h = max(dr, dc) + (SQRT2 - 1.0) * min(dr, dc)
                k = size  # push and sift up
                size += 1
                f = ng + h
                while k > 0:
                    p = (k - 1) // 2
                    if heap_f[p] <= f:
                        break
                    heap_f[k], heap_i[k] = heap_f[p], heap_i[p]
                    k = p
                heap_f[k], heap_i[k] = f, v
    if not closed[goal]:
        return np.empty((0, 2), dtype=np.int64)
    count, u = 1, goal
    while u != start:
        u = parent[u]
        count += 1
    out = np.empty((count, 2), dtype=np.int64)
    u = goal
    for i in range(count - 1, -1, -1):
        out[i, 0], out[i, 1] = u // cols, u % cols
        if i > 0:
            u = parent[u]
    return out


def clearance_path(
    grid: OccupancyGrid, start: Vec, goal: Vec, inner: float, outer: float, weight: float
) -> Vec | None:
    """The cheapest path ``(K, 2)`` from ``start`` to ``goal`` on ``grid`` under
    :func:`clearance_cost` (the module docstring), its ends at ``start`` and ``goal``
    exactly; None when no path keeps ``inner`` from every obstacle. The cells around
    ``start`` within ``inner`` (unless blocked themselves) and the goal's cell are opened,
    since the robot stands there validly."""
    cost = clearance_cost(grid, inner, outer, weight)
    blocked = ~np.isfinite(cost)
    s = open_around(blocked, grid.occupied, grid, start, inner)
    gl = open_around(blocked, grid.occupied, grid, goal, 0.0)
    cost[~blocked & ~np.isfinite(cost)] = 1.0 + weight  # opened: the costliest passable
    cells = _search(cost, s[0], s[1], gl[0], gl[1])
    if len(cells) == 0:
        return None
    path = grid.rc_to_xy(cells)
    path[0], path[-1] = start, goal
    return np.asarray(path, dtype=np.float64)
