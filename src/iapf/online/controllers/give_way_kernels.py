"""Compiled parts of :func:`~iapf.online.controllers.people.give_way`'s per-step work.

Each is the numpy expression it replaces, element by element in the same order of
operations (``math.hypot`` compiled is the C library's ``hypot``, as ``numpy.hypot`` is;
square roots are exact), so that the answers are the same bit for bit: a dozen numpy calls
on arrays of ten people or a few options cost more than their arithmetic.

Robot side only.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = ["reachable", "judge", "least_gap"]

Vec = NDArray[np.float64]


@numba.njit(cache=True)
def reachable(
    pos: Vec,
    vel: Vec,
    cov: Vec,
    rad: Vec,
    x: float,
    y: float,
    body: float,
    margin: float,
    v_max: float,
    reach: float,
    sigmas: float,
) -> NDArray[np.bool_]:
    """Which people ``(N, 2)`` can come within reach of a robot at ``(x, y)`` in time: the
    gap from the robot's ``body`` (plus ``margin``) to the person's disc no more than the
    robot and the person (its speed plus ``sigmas`` of its velocity's spread) close in
    ``2 reach`` seconds, plus ``sigmas`` of its position's spread.

    Examples
    --------
    >>> pos, vel = np.array([[2.0, 0.0], [40.0, 0.0]]), np.zeros((2, 2))
    >>> reachable(pos, vel, np.zeros((2, 4, 4)), np.array([0.3, 0.3]), 0.0, 0.0, 0.3,
    ...           0.05, 1.0, 2.0, 1.0).tolist()
    [True, False]
    """
    keep = np.empty(len(pos), dtype=np.bool_)
    for i in range(len(pos)):
        near = math.hypot(pos[i, 0] - x, pos[i, 1] - y) - rad[i] - body - margin
        drift = math.hypot(vel[i, 0], vel[i, 1]) + sigmas * math.sqrt(
            abs(cov[i, 2, 2] + cov[i, 3, 3])
        )
        keep[i] = near <= (v_max + drift) * 2 * reach + sigmas * math.sqrt(
            abs(cov[i, 0, 0] + cov[i, 1, 1])
        )
    return keep


@numba.njit(cache=True)
def judge(
    times: Vec, options: Vec, now_speed: float, a_max: float, dt: float, horizon: float
) -> tuple[NDArray[np.bool_], Vec, NDArray[np.bool_]]:
    """For the rollouts' ``times`` ``(K, 2)`` (to a person, to a wall) of ``options``
    ``(K, 3)``: whether each is clear, how late (in horizons, or in braking times from the
    faster of the option and ``now_speed``) it meets something, and whether it stops short
    of the walls.

    Examples
    --------
    >>> times = np.array([[np.inf, np.inf], [1.0, np.inf]])
    >>> ok, late, walls = judge(times, np.zeros((2, 3)), 0.0, 1.0, 0.05, 2.0)
    >>> ok.tolist(), late.tolist(), walls.tolist()
    ([True, False], [inf, 0.5], [True, True])
    """
    k = len(times)
    ok = np.empty(k, dtype=np.bool_)
    late = np.empty(k)
    walls = np.empty(k, dtype=np.bool_)
    h = max(horizon, 1e-9)
    for i in range(k):
        speed = max(math.hypot(options[i, 0], options[i, 1]), now_speed)
        brake = speed / (2 * a_max) + dt
        wall = times[i, 1] / brake
        late[i] = min(times[i, 0] / h, wall)
        ok[i] = late[i] >= 1.0
        walls[i] = wall >= 1.0
    return ok, late, walls


@numba.njit(cache=True)
def least_gap(pos: Vec, rad: Vec, x: float, y: float, radius: float) -> float:
    """``min(hypot(pos - (x, y)) - rad - radius)``: the smallest gap from a disc of
    ``radius`` at ``(x, y)`` to the people's discs (NaN if any is, as numpy's min).

    Examples
    --------
    >>> least_gap(np.array([[3.0, 0.0], [0.0, 2.0]]), np.array([0.3, 0.3]), 0.0, 0.0, 0.2)
    1.5
    """
    best = np.inf
    for i in range(len(pos)):
        g = math.hypot(pos[i, 0] - x, pos[i, 1] - y) - rad[i] - radius
        if g != g:
            return g
        best = min(best, g)
    return best
