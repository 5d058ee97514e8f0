"""The fastest speed along the path ahead that the robot's limits allow.

A unicycle that reaches a corner of the path too fast runs wide of it: it turns at most
``omega_max``, so a turn of ``theta`` radians takes ``theta / omega_max`` seconds, in
which it travels ``v theta / omega_max`` metres. A footprint polygon that overshoots a
corner between posts may find itself where it can neither turn nor go on (it does not
reverse). So each corner of the path ahead gets a speed limit, and the speed now is the
time-optimal profile to those limits under the acceleration limits (the classic
forward-backward pass over the path's vertices):

- a corner turning ``theta`` at a vertex is turned within ``corner_length`` metres of
  path: ``v <= omega_max * corner_length / theta``, and the sideways acceleration of that
  turn ``v^2 theta / corner_length`` stays within ``a_lat``:
  ``v <= sqrt(a_lat * corner_length / theta)`` (:func:`corner_speeds`);
- the goal is reached at rest;
- backward, a vertex is no faster than the robot can brake from to the next one's limit
  (``v_i <= sqrt(v_{i+1}^2 + 2 b L_i)``), forward no faster than it can accelerate to from
  the last (``v_{i+1} <= sqrt(v_i^2 + 2 a L_i)``) (:func:`time_optimal`);
- the speed at the robot is the least over the vertices ahead of
  ``sqrt(v_k^2 + 2 b s_k)``, ``s_k`` the path length to vertex ``k`` (:func:`speed_ahead`).

Time-optimal under these limits: every vertex is as fast as both passes allow, and between
vertices the robot accelerates or brakes at the limit (Bobrow, Dubowsky and Gibson,
"Time-optimal control of robotic manipulators along specified paths", 1985, for a point
mass on a path).

Examples
--------
>>> pts = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]])   # one right-angle corner
>>> lim = corner_speeds(pts, v_max=2.0, omega_max=4.0, a_lat=100.0, corner_length=0.5)
>>> [round(float(v), 4) for v in lim]                       # 4 * 0.5 / (pi / 2) at it
[2.0, 1.2732, 0.0]
>>> [round(float(v), 4) for v in time_optimal(pts, lim, v0=0.0, accel=2.0, decel=2.0)]
[0.0, 1.2732, 0.0]
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["corner_speeds", "time_optimal", "speed_ahead"]

Vec = NDArray[np.float64]


def _headings(points: Vec) -> Vec:
    d = np.diff(points, axis=0)
    return np.arctan2(d[:, 1], d[:, 0])


def corner_speeds(
    points: Vec, v_max: float, omega_max: float, a_lat: float, corner_length: float
) -> Vec:
    """The speed limit at each vertex of the polyline ``points`` ``(N, 2)``: ``v_max`` at
    the start, the corner limits of the module docstring at the interior vertices, 0 at
    the end (the goal is reached at rest).

    Examples
    --------
    >>> pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])   # straight: no limit
    >>> corner_speeds(pts, 2.0, 4.0, 10.0, 0.5).tolist()
    [2.0, 2.0, 0.0]
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    lim = np.full(len(pts), float(v_max))
    if len(pts) >= 3:
        h = _headings(pts)
        theta = np.abs((np.diff(h) + math.pi) % (2 * math.pi) - math.pi)
        with np.errstate(divide="ignore"):
            turn = np.where(theta > 1e-9, omega_max * corner_length / theta, np.inf)
            side = np.where(theta > 1e-9, np.sqrt(a_lat * corner_length / theta), np.inf)
        lim[1:-1] = np.minimum(lim[1:-1], np.minimum(turn, side))
    if len(pts):
        lim[-1] = 0.0
    return lim


def time_optimal(points: Vec, limits: Vec, v0: float, accel: float, decel: float) -> Vec:
    """The time-optimal speeds at the vertices of ``points`` under the vertex ``limits``,
    starting at ``v0`` (clipped to the first limit), accelerating at most ``accel`` and
    braking at most ``decel`` (m/s^2) along the path (the module docstring's passes).

    Examples
    --------
    >>> pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    >>> v = time_optimal(pts, np.array([5.0, 5.0, 0.0]), 0.0, 2.0, 2.0)
    >>> [round(float(x), 4) for x in v]          # up at 2 m/s^2 for 1 m, down for 1 m
    [0.0, 2.0, 0.0]
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    v = np.asarray(limits, dtype=np.float64).copy()
    if len(v) == 0:
        return v
    seg = np.hypot(*np.diff(pts, axis=0).T) if len(pts) > 1 else np.empty(0)
    v[0] = min(v[0], max(float(v0), 0.0))
    for i in range(len(v) - 2, -1, -1):
        v[i] = min(v[i], math.sqrt(v[i + 1] ** 2 + 2.0 * decel * seg[i]))
    for i in range(len(v) - 1):
        v[i + 1] = min(v[i + 1], math.sqrt(v[i] ** 2 + 2.0 * accel * seg[i]))
    return v


def speed_ahead(points: Vec, speeds: Vec, decel: float) -> float:
    """The speed at the first vertex of ``points`` from which the robot can still brake
    at ``decel`` to every later vertex's speed in ``speeds``: the least of
    ``sqrt(v_k^2 + 2 decel s_k)``.

    Examples
    --------
    >>> pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    >>> speed_ahead(pts, np.array([9.0, 9.0, 0.0]), 2.0)   # sqrt(2 * 2 * 2)
    2.8284271247461903
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(pts) == 0:
        return math.inf
    seg = np.hypot(*np.diff(pts, axis=0).T)
    s = np.concatenate(([0.0], np.cumsum(seg)))
    v = np.asarray(speeds, dtype=np.float64)
    return float(np.min(np.sqrt(v * v + 2.0 * decel * s)))
