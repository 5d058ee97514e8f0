"""The swept check of a polygon footprint against the truth, certified by bisection.

The simulator moves a disc robot along chords of its arc (:mod:`iapf.online.sim`). A polygon
turns as it moves, so its swept area is no union of segments; instead each physics
sub-step is checked by bisection on a bound of the motion. Within a sub-step the velocity
``(vx, vy, w)`` is constant, so no point of the footprint moves faster than
``|(vx, vy)| + |w| * R`` (``R`` the circumscribed radius) and no person faster than its
own speed: over a piece of the sub-step whose ends are exact distances ``d0`` and ``d1``
(the footprint at the pose there, to the world's boxes, polygons and grid cells, and to
each person's disc), the distance anywhere in between is at least ``(d0 + d1 - delta) / 2``
with ``delta`` the most a point can move relative to the obstacle over the piece. A piece
whose bound is positive is clear; one whose ``delta`` is below :data:`TOLERANCE` and whose
bound is not is a contact; any other is cut in two. So:

- **no contact is missed**: a footprint that touches an obstacle anywhere along its true
  motion (the exact arc, the exact rotation) is reported;
- **a reported contact is within** :data:`TOLERANCE` (1 micrometre) of a true one: the swept
  footprint came at least that close.

The distance of the footprint at a pose to the world is exact: the least distance of its
edges (:func:`iapf.world.queries.segment_clearance_in`), or 0 when a part of the world
lies wholly inside it. The first contact ends the motion at the start of the piece where
it was found (the last pose known clear). The least of the distances at the poses
sampled is the period's clearance, exact at those poses (at least every sub-step's end)
and within ``delta / 2`` of the swept least between them.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from .core_world import Packed, part_buffer, segment_clearance_in
from .footprint import polygon_distance
from .pedestrians import people_step, sweep_origin
from .robot import integrate, limit_velocity

__all__ = ["TOLERANCE", "footprint_clearance", "advance_polygon"]

Vec = NDArray[np.float64]
TOLERANCE = 1e-6
"""Metres: a piece of motion over which no point moves farther than this, and whose ends
do not prove it clear, counts as a contact."""
MAX_DEPTH = 60


@numba.njit(cache=True)
def _inside(v: Vec, x: float, y: float, c: float, s: float, px: float, py: float) -> bool:
    """Whether world point (px, py) lies inside the footprint ``v`` at (x, y) heading (c, s)."""
    dx, dy = px - x, py - y
    return polygon_distance(v, c * dx + s * dy, -s * dx + c * dy) == 0.0


@numba.njit(cache=True)
def footprint_clearance(
    w: Packed, v: Vec, x: float, y: float, yaw: float, reach: float, buf: NDArray[np.int64]
) -> float:
    """Exact distance from the footprint ``v`` ``(K, 2)`` at pose ``(x, y, yaw)`` to the
    world (0 on contact or when a part lies inside it) when below ``reach``."""
    c, s = math.cos(yaw), math.sin(yaw)
    k = len(v)
    best = np.inf
    lox, loy, hix, hiy = np.inf, np.inf, -np.inf, -np.inf
    for i in range(k):
        j = i + 1 if i + 1 < k else 0
        ax, ay = x + c * v[i, 0] - s * v[i, 1], y + s * v[i, 0] + c * v[i, 1]
        bx, by = x + c * v[j, 0] - s * v[j, 1], y + s * v[j, 0] + c * v[j, 1]
        lox, loy, hix, hiy = min(lox, ax), min(loy, ay), max(hix, ax), max(hiy, ay)
        d = segment_clearance_in(w, ax, ay, bx, by, reach, buf)
        if d < best:
            best = d
            if d <= 0.0:
                return 0.0
    # a part wholly inside the footprint meets no edge: its box's centre lies inside
    c0 = int(math.floor(min(max((lox - w.x0) / w.bucket, 0.0), w.nbx - 1.0)))
    c1 = int(math.floor(min(max((hix - w.x0) / w.bucket, 0.0), w.nbx - 1.0)))
    r0 = int(math.floor(min(max((loy - w.y0) / w.bucket, 0.0), w.nby - 1.0)))
    r1 = int(math.floor(min(max((hiy - w.y0) / w.bucket, 0.0), w.nby - 1.0)))
    for r in range(r0, r1 + 1):
        for col in range(c0, c1 + 1):
            b = r * w.nbx + col
            for q in range(w.bstart[b], w.bstart[b + 1]):
                p = w.bitems[q]
                pb = w.part_box[p]
                if pb[0] >= lox and pb[2] <= hix and pb[1] >= loy and pb[3] <= hiy:
                    if _inside(v, x, y, c, s, 0.5 * (pb[0] + pb[2]), 0.5 * (pb[1] + pb[3])):
                        return 0.0
    return best


@numba.njit(cache=True)
def _people_gap(
    v: Vec, x: float, y: float, yaw: float, ppos: Vec, npos: Vec, pr: Vec, a: float
) -> float:
    """Least distance from the footprint at (x, y, yaw) to the people's discs at the
    fraction ``a`` of the sub-step (positions interpolated from ``ppos`` to ``npos``)."""
    c, s = math.cos(yaw), math.sin(yaw)
    best = np.inf
    for j in range(len(ppos)):
        px = ppos[j, 0] + (npos[j, 0] - ppos[j, 0]) * a - x
        py = ppos[j, 1] + (npos[j, 1] - ppos[j, 1]) * a - y
        best = min(best, polygon_distance(v, c * px + s * py, -s * px + c * py) - pr[j])
    return best


@numba.njit(cache=True)
def _sweep(
    w: Packed,
    v: Vec,
    circ: float,
    x: float,
    y: float,
    yaw: float,
    vel: Vec,
    h: float,
    ppos: Vec,
    npos: Vec,
    pr: Vec,
    reach: float,
    buf: NDArray[np.int64],
    ds_start: float,
    dm_start: float,
) -> tuple[int, float, float, float, float, float]:
    """One sub-step of the polygon ``v`` from (x, y, yaw) at the constant velocity ``vel``
    for ``h`` seconds, the people moving from ``ppos`` to ``npos``: ``(contact, t_clear,
    least static, least moving, static at the end, moving at the end)`` with
    ``t_clear`` the time into the sub-step of the last pose known clear."""
    rate = math.hypot(vel[0], vel[1]) + abs(vel[2]) * circ
    prate = 0.0
    for j in range(len(ppos)):
        prate = max(prate, math.hypot(npos[j, 0] - ppos[j, 0], npos[j, 1] - ppos[j, 1]) / h)
    ex, ey, eyaw = integrate(x, y, yaw, vel[0], vel[1], vel[2], h)
    ds_end = footprint_clearance(w, v, ex, ey, eyaw, reach, buf)
    dm_end = _people_gap(v, ex, ey, eyaw, ppos, npos, pr, 1.0)
    least_s, least_m = min(ds_start, ds_end), min(dm_start, dm_end)
    # pieces (t0, t1, ds0, ds1, dm0, dm1) in time order: the stack pops the earliest
    stack = np.empty((MAX_DEPTH + 2, 6))
    stack[0] = (0.0, h, ds_start, ds_end, dm_start, dm_end)
    top = 1
    while top > 0:
        top -= 1
        t0, t1, s0, s1, m0, m1 = stack[top]
        dt = t1 - t0
        moved = rate * dt
        static_ok = s0 + s1 - moved > 0.0 and s0 > 0.0 and s1 > 0.0
        moving_ok = m0 + m1 - moved - prate * dt > 0.0 and m0 > 0.0 and m1 > 0.0
        if static_ok and moving_ok:
            continue
        if s0 <= 0.0 or m0 <= 0.0 or moved + prate * dt <= TOLERANCE or top >= MAX_DEPTH:
            if s0 <= 0.0 or (m0 > 0.0 and not static_ok):
                return 1, t0, least_s, least_m, ds_end, dm_end
            return 2, t0, least_s, least_m, ds_end, dm_end
        tm = 0.5 * (t0 + t1)
        mx, my, myaw = integrate(x, y, yaw, vel[0], vel[1], vel[2], tm)
        sm = footprint_clearance(w, v, mx, my, myaw, reach, buf)
        mm = _people_gap(v, mx, my, myaw, ppos, npos, pr, tm / h)
        least_s, least_m = min(least_s, sm), min(least_m, mm)
        stack[top] = (tm, t1, sm, s1, mm, m1)
        stack[top + 1] = (t0, tm, s0, sm, m0, mm)
        top += 2
    return 0, h, least_s, least_m, ds_end, dm_end


@numba.njit(cache=True)
def advance_polygon(
    w: Packed,
    lim: Vec,
    v: Vec,
    pose: Vec,
    vel: Vec,
    cmd: Vec,
    h: float,
    substeps: int,
    kind: NDArray[np.int64] | None,
    pr: Vec,
    speed: Vec,
    wps: Vec,
    first: NDArray[np.int64],
    ppos: Vec,
    pvel: Vec,
    ptarget: NDArray[np.int64],
    sees_robot: NDArray[np.bool_],
    prm: Vec,
    reach: float,
    circ: float,
) -> tuple[Vec, Vec, Vec, Vec, NDArray[np.int64], int, float, float]:
    """One control period of a polygon robot (the polygon counterpart of the disc's
    ``_advance`` in :mod:`iapf.online.sim`, with the same people and the same returns;
    ``v`` the footprint's vertices, ``circ`` its circumscribed radius)."""
    x, y, yaw = pose[0], pose[1], pose[2]
    u = vel.copy()
    m = max(w.obstacles, 1)
    scratch = (np.empty(m, dtype=np.int64), np.empty(m), np.empty(m), np.empty(m), part_buffer(w))
    buf = scratch[4]
    ds = footprint_clearance(w, v, x, y, yaw, reach, buf)
    dm = _people_gap(v, x, y, yaw, ppos, ppos, pr, 0.0)
    clear_s, clear_m = ds, dm
    contact = 0
    for _ in range(substeps):
        u = limit_velocity(lim, u, cmd, h)
        c, s = math.cos(yaw), math.sin(yaw)
        robot = np.array([x, y, u[0] * c - u[1] * s, u[0] * s + u[1] * c, circ])
        if kind is None:  # no one: the people's kernels are not compiled for a drive alone
            npos, nvel, ntarget = ppos.copy(), pvel.copy(), ptarget.copy()
            origin = npos
        else:
            npos, nvel, ntarget = people_step(
                w, kind, pr, speed, wps, first, ppos, pvel, ptarget, robot, sees_robot, h, prm,
                scratch,
            )  # fmt: skip
            origin = sweep_origin(kind, wps, first, ppos, ptarget, ntarget)
        if np.any(origin != ppos):  # a scripted person that jumps moves from where it lands
            dm = _people_gap(v, x, y, yaw, origin, origin, pr, 0.0)
        contact, t_clear, ls, lm, ds, dm = _sweep(
            w, v, circ, x, y, yaw, u, h, origin, npos, pr, reach, buf, ds, dm
        )
        clear_s, clear_m = min(clear_s, ls), min(clear_m, lm)
        ppos, pvel, ptarget = npos, nvel, ntarget
        if contact:
            x, y, yaw = integrate(x, y, yaw, u[0], u[1], u[2], t_clear)
            u[:] = 0.0
            break
        x, y, yaw = integrate(x, y, yaw, u[0], u[1], u[2], h)
    return np.array([x, y, yaw]), u, ppos, pvel, ptarget, contact, clear_s, clear_m
