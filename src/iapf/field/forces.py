"""Potential-field forces and potentials: compiled kernels over plain arrays.

Notation (docs/method.md, "The method"): robot position ``x``, attraction point ``g`` (the goal
or the current target), ``rho_g = |x - g|``; per obstacle ``i`` near the robot, ``rho[i]``
is the distance from the robot's boundary to the obstacle and ``grad[i]`` the unit vector from the
obstacle's nearest point to the robot. Only obstacles with ``rho <= rho0`` contribute.

- attraction: ``F_att = -xi (x - g)``
- classic repulsion: ``eta (1/rho - 1/rho0) / rho**2 * grad``
- improved repulsion, eq. 2: ``F_rep1 = eta (1/rho - 1/rho0) / rho**2 * rho_g**n * grad``
- improved repulsion, eq. 3: ``F_rep2 = -(n/2) eta (1/rho - 1/rho0)**2 rho_g**(n-1) (x-g)/rho_g``

Each law is written once, as a scalar kernel; the array functions below and the
simulation's :func:`resultant` (the whole force at a point, with the tangent side memory)
both call those kernels.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from ..nrtfree import inlined, refcount_free

__all__ = [
    "attraction",
    "classic_repulsion",
    "improved_repulsion",
    "redirect_tangential",
    "attractive_potential",
    "classic_repulsive_potential",
    "improved_repulsive_potential",
    "resultant",
    "RHO_FLOOR",
]

Vec = NDArray[np.float64]

RHO_FLOOR = 1e-9
"""Distances below this are clamped so that a robot touching an obstacle gets a finite force."""

SIDE, NEAR_X, NEAR_Y, AT_X, AT_Y = range(5)
"""Columns of the side memory: the side, the nearest point and the robot position when it
was last set (see :func:`resultant`)."""
SIDE_COLUMNS = 5
JUMP_SLACK = 1e-6
"""Metres of round-off allowed when comparing the nearest point's move with the robot's."""


# -- the laws, once ----------------------------------------------------------------------
@inlined
def _gap(rho: float, rho0: float) -> tuple[float, float]:
    """``(r, 1/r - 1/rho0)`` with ``r`` clamped above 0; the second is 0 beyond ``rho0``."""
    r = max(rho, RHO_FLOOR)
    return r, (1.0 / r - 1.0 / rho0) if rho <= rho0 else 0.0


@inlined
def _classic_magnitude(rho: float, eta: float, rho0: float) -> float:
    r, k = _gap(rho, rho0)
    return eta * k / (r * r)


@inlined
def _improved_magnitudes(
    rho: float, rho_g: float, eta: float, rho0: float, n: float
) -> tuple[float, float]:
    """Magnitudes of eq. 2 (away from the obstacle) and eq. 3 (towards g)."""
    r, k = _gap(rho, rho0)
    return eta * k / (r * r) * rho_g**n, 0.5 * n * eta * k * k * rho_g ** (n - 1.0)


@refcount_free
def _turn(
    fx: float,
    fy: float,
    gx: float,
    gy: float,
    ax: float,
    ay: float,
    side: float,
    ramp: float,
) -> tuple[float, float, float]:
    """Tangential redirection of one ``F_rep1`` = (fx, fy) against ``F_att`` = (ax, ay).

    Returns the force and the side (+1 left of grad, -1 right; 0 when not opposed and no
    side was kept). ``side`` is the remembered side (0: none). The force keeps its
    magnitude and turns from ``grad`` towards the tangent by ``pi/2 * min(c / ramp, 1)``,
    where ``c`` in (0, 1] is how directly it opposes ``F_att`` (the cosine of the angle
    between ``-grad`` and ``F_att``): with ``ramp`` 0 it turns all the way as soon as the
    angle passes 90 degrees (the paper's rule); with ``ramp`` 1 the turn grows with ``c``
    and the force changes continuously as an obstacle comes abreast of the robot.
    """
    if fx * ax + fy * ay >= 0.0:
        return fx, fy, side
    lx, ly = -gy, gx
    if side == 0.0:
        dot_left = lx * ax + ly * ay
        # |dot| tiny relative to |F_att| is the collinear tie of Fig. 1a: the left side
        if abs(dot_left) <= 1e-12 * math.hypot(ax, ay):
            side = 1.0
        else:
            side = 1.0 if dot_left > 0.0 else -1.0
    mag = math.hypot(fx, fy)
    c = -(gx * ax + gy * ay) / math.hypot(ax, ay)
    if ramp <= 0.0 or c >= ramp:
        return mag * side * lx, mag * side * ly, side
    turn = 0.5 * math.pi * c / ramp
    cos_t, sin_t = math.cos(turn), math.sin(turn)
    return mag * (cos_t * gx + sin_t * side * lx), mag * (cos_t * gy + sin_t * side * ly), side


# -- array functions (the documented, tested surface) ---------------------------------
def attraction(x: Vec, g: Vec, xi: float) -> Vec:
    """``F_att = -xi (x - g)``.

    Examples
    --------
    >>> attraction(np.array([1.0, 2.0]), np.array([4.0, 6.0]), 25.0).tolist()
    [75.0, 100.0]
    """
    return -xi * (x - g)


@numba.njit(cache=True)
def _classic_rows(rho: Vec, grad: Vec, eta: float, rho0: float) -> Vec:
    out = np.empty((len(rho), 2))
    for i in range(len(rho)):
        m = _classic_magnitude(rho[i], eta, rho0)
        out[i, 0] = m * grad[i, 0]
        out[i, 1] = m * grad[i, 1]
    return out


def classic_repulsion(rho: Vec, grad: Vec, eta: float, rho0: float) -> Vec:
    """Khatib's repulsion of each obstacle, ``(K, 2)``; zero beyond ``rho0``.

    Examples
    --------
    >>> classic_repulsion(np.array([0.5, 2.0]), np.array([[1.0, 0.0], [0.0, 1.0]]),
    ...                   8.0, 1.0).tolist()
    [[32.0, 0.0], [0.0, 0.0]]
    """
    return _classic_rows(
        np.asarray(rho, np.float64),
        np.asarray(grad, np.float64).reshape(-1, 2),
        float(eta),
        float(rho0),
    )


@numba.njit(cache=True)
def _improved_rows(
    rho: Vec, grad: Vec, x: Vec, g: Vec, eta: float, rho0: float, n: float
) -> tuple[Vec, Vec]:
    dx, dy = x[0] - g[0], x[1] - g[1]
    rho_g = math.hypot(dx, dy)
    rep1 = np.empty((len(rho), 2))
    rep2 = np.zeros((len(rho), 2))
    for i in range(len(rho)):
        m1, m2 = _improved_magnitudes(rho[i], rho_g, eta, rho0, n)
        rep1[i, 0] = m1 * grad[i, 0]
        rep1[i, 1] = m1 * grad[i, 1]
        if rho_g != 0.0:
            rep2[i, 0] = -m2 * (dx / rho_g)
            rep2[i, 1] = -m2 * (dy / rho_g)
    return rep1, rep2


def improved_repulsion(
    rho: Vec, grad: Vec, x: Vec, g: Vec, eta: float, rho0: float, n: float
) -> tuple[Vec, Vec]:
    """The two parts of the improved repulsion, eq. 2 and eq. 3, each ``(K, 2)``.

    Examples
    --------
    >>> f1, f2 = improved_repulsion(np.array([0.5]), np.array([[0.0, 1.0]]),
    ...     np.array([2.0, 0.0]), np.array([0.0, 0.0]), 8.0, 1.0, 2.0)
    >>> f1.tolist(), (f2 + 0.0).tolist()  # 8*1/0.25*4 = 128 away; 8*1*2 = 16 towards g
    ([[0.0, 128.0]], [[-16.0, 0.0]])
    """
    return _improved_rows(
        np.asarray(rho, np.float64),
        np.asarray(grad, np.float64).reshape(-1, 2),
        np.asarray(x, np.float64),
        np.asarray(g, np.float64),
        float(eta),
        float(rho0),
        float(n),
    )


@numba.njit(cache=True)
def _redirect_rows(rep1: Vec, grad: Vec, f_att: Vec, sides: Vec, ramp: float) -> tuple[Vec, Vec]:
    out = np.empty_like(rep1)
    new_sides = np.empty_like(sides)
    for i in range(len(rep1)):
        fx, fy, s = _turn(
            rep1[i, 0], rep1[i, 1], grad[i, 0], grad[i, 1], f_att[0], f_att[1], sides[i], ramp
        )
        out[i, 0] = fx
        out[i, 1] = fy
        new_sides[i] = s
    return out, new_sides


def redirect_tangential(
    rep1: Vec, grad: Vec, f_att: Vec, sides: Vec, *, ramp: float = 1.0
) -> tuple[Vec, Vec]:
    """Turn each ``F_rep1`` that opposes ``F_att`` (angle > 90 deg) towards its tangent.

    The tangent keeps the magnitude and is perpendicular to ``grad``; its side is the one
    with a positive dot product with ``F_att``. ``sides`` (``(K,)``, +1 left of ``grad``,
    -1 right, 0 none yet) is the side already chosen for each obstacle: it is kept, so
    the robot does not chatter. A tie (``F_att`` parallel to ``grad``) takes the left
    side. With ``ramp`` 0 an opposing force turns all the way to the tangent [paper]; with
    ``ramp`` r > 0 it turns by ``90 deg * min(c / r, 1)``, where ``c`` is the cosine of the
    angle between ``-grad`` and ``F_att`` (1: the obstacle dead ahead), so the force does
    not jump when an obstacle comes abreast. Returns the new forces and the updated sides.

    Examples
    --------
    >>> f, s = redirect_tangential(np.array([[-10.0, 0.0]]), np.array([[-1.0, 0.0]]),
    ...                            np.array([5.0, 0.0]), np.zeros(1), ramp=0.0)
    >>> (f + 0.0).tolist(), s.tolist()  # dead ahead: left of (-1, 0) is (0, -1); tie: left
    ([[0.0, -10.0]], [1.0])
    >>> f, _ = redirect_tangential(np.array([[-10.0, 0.0]]), np.array([[-1.0, 0.0]]),
    ...                            np.array([1.0, 1.0]), np.zeros(1), ramp=1.0)
    >>> np.round(f, 4).tolist()  # c = cos 45 deg: turned by 63.6 deg towards +y
    [[-4.4402, 8.9602]]
    """
    return _redirect_rows(
        np.asarray(rep1, np.float64).reshape(-1, 2),
        np.asarray(grad, np.float64).reshape(-1, 2),
        np.asarray(f_att, np.float64),
        np.asarray(sides, np.float64),
        float(ramp),
    )


def attractive_potential(x: Vec, g: Vec, xi: float) -> float:
    """``U_att = xi rho_g**2 / 2``.

    Examples
    --------
    >>> attractive_potential(np.array([3.0, 4.0]), np.zeros(2), xi=2.0)
    25.0
    """
    d = x - g
    return 0.5 * xi * float(d @ d)


def classic_repulsive_potential(rho: Vec, eta: float, rho0: float) -> float:
    """Sum of ``eta (1/rho - 1/rho0)**2 / 2`` over obstacles within ``rho0``.

    Examples
    --------
    >>> classic_repulsive_potential(np.array([0.5, 3.0]), eta=8.0, rho0=1.0)  # 3 m: outside
    4.0
    """
    r = np.maximum(rho, RHO_FLOOR)
    k = np.where(rho <= rho0, 1.0 / r - 1.0 / rho0, 0.0)
    return float(0.5 * eta * np.sum(k * k))


def improved_repulsive_potential(
    rho: Vec, x: Vec, g: Vec, eta: float, rho0: float, n: float
) -> float:
    """Eq. 1 summed: ``eta (1/rho - 1/rho0)**2 rho_g**n / 2``.

    It vanishes at the goal (``rho_g = 0``), which is what makes a goal near an obstacle
    reachable (GNRON).

    Examples
    --------
    >>> rho, g = np.array([0.5]), np.zeros(2)
    >>> improved_repulsive_potential(rho, np.array([2.0, 0.0]), g, eta=8.0, rho0=1.0, n=2.0)
    16.0
    >>> improved_repulsive_potential(rho, g, g, eta=8.0, rho0=1.0, n=2.0)
    0.0
    """
    d = x - g
    return classic_repulsive_potential(rho, eta, rho0) * float(np.hypot(d[0], d[1])) ** n


# -- the whole force at a point ----------------------------------------------------------
@refcount_free
def resultant(
    x: float,
    y: float,
    tx: float,
    ty: float,
    rx: float,
    ry: float,
    improved: bool,
    xi: float,
    eta: float,
    rho0: float,
    n: float,
    radius: float,
    ramp: float,
    ids: NDArray[np.int64],
    dist: Vec,
    qx: Vec,
    qy: Vec,
    weight: Vec,
    main: int,
    k: int,
    sides: NDArray[np.float64],
    memory: NDArray[np.int64],
    remember: bool,
    new_sides: Vec,
) -> tuple[float, float]:
    """Attraction to the target (tx, ty) plus the repulsion of the ``k`` near points.

    ``ids, dist, qx, qy`` are the near obstacles' ids, distances (from the robot's centre)
    and nearest points: the first ``main`` are each obstacle's nearest point, the rest the
    other sides of obstacles that reach round the robot (see
    :func:`iapf.world.queries.packed_near_sides`), each repelling with its ``weight``. The
    improved field measures ``rho_g`` to (rx, ry) (the target or the goal, by
    ``rho_g_reference``) and turns opposing ``F_rep1`` towards tangents (``ramp``: see
    :func:`redirect_tangential`). ``sides[id]`` is the side memory of the nearest points:
    the side (+1, -1, 0), the nearest point and the robot position when it was set;
    ``memory[0]`` counts the ids with a side, listed in ``memory[1:]``. With ``remember``
    the memory becomes the sides of this step (an obstacle out of reach forgets its side);
    without it (a probe) nothing is written. Other sides choose their side afresh.
    ``new_sides`` is scratch room for ``main`` sides.

    A side is kept while the nearest point moves with the robot. The nearest point of a
    convex piece moves at most as far as the robot does (a projection onto a convex set is
    1-Lipschitz), so a longer jump means that the robot now faces another part of the
    obstacle, say the other post of a door in a wall that is all one obstacle on a grid
    map; that part gets its side afresh.
    """
    ax = -xi * (x - tx)
    ay = -xi * (y - ty)
    fx, fy = ax, ay
    dx, dy = x - rx, y - ry
    rho_g = math.hypot(dx, dy)
    for j in range(main):
        new_sides[j] = 0.0
    for j in range(k):
        d = dist[j]
        gx = (x - qx[j]) / d if d > 0.0 else 0.0
        gy = (y - qy[j]) / d if d > 0.0 else 0.0
        rho = d - radius
        wj = weight[j]
        if not improved:
            m = wj * _classic_magnitude(rho, eta, rho0)
            fx += m * gx
            fy += m * gy
            continue
        m1, m2 = _improved_magnitudes(rho, rho_g, eta, rho0, n)
        kept = 0.0
        if j < main:
            i = ids[j]
            kept = sides[i, SIDE]
            if kept != 0.0:
                moved = math.hypot(x - sides[i, AT_X], y - sides[i, AT_Y])
                jumped = math.hypot(qx[j] - sides[i, NEAR_X], qy[j] - sides[i, NEAR_Y])
                if jumped > moved + JUMP_SLACK:
                    kept = 0.0
        r1x, r1y, s = _turn(m1 * gx, m1 * gy, gx, gy, ax, ay, kept, ramp)
        if j < main:
            new_sides[j] = s if rho <= rho0 else 0.0
        fx += wj * r1x
        fy += wj * r1y
        if rho_g != 0.0:
            fx += -wj * m2 * (dx / rho_g)
            fy += -wj * m2 * (dy / rho_g)
    if improved and remember:
        for j in range(memory[0]):
            sides[memory[1 + j], SIDE] = 0.0
        count = 0
        for j in range(main):
            if new_sides[j] != 0.0:
                i = ids[j]
                sides[i, SIDE] = new_sides[j]
                sides[i, NEAR_X] = qx[j]
                sides[i, NEAR_Y] = qy[j]
                sides[i, AT_X] = x
                sides[i, AT_Y] = y
                memory[1 + count] = i
                count += 1
        memory[0] = count
    return fx, fy
