"""Potential-field forces and potentials: small kernels over plain arrays.

Notation (SPEC §1): robot position ``x``, attraction point ``g`` (the goal or the current
target), ``rho_g = |x - g|``; per obstacle ``i`` near the robot, ``rho[i]`` is the distance
from the robot's boundary to the obstacle and ``grad[i]`` the unit vector from the
obstacle's nearest point to the robot. Only obstacles with ``rho <= rho0`` contribute.

- attraction: ``F_att = -xi (x - g)``
- classic repulsion: ``eta (1/rho - 1/rho0) / rho**2 * grad``
- improved repulsion, eq. 2: ``F_rep1 = eta (1/rho - 1/rho0) / rho**2 * rho_g**n * grad``
- improved repulsion, eq. 3: ``F_rep2 = -(n/2) eta (1/rho - 1/rho0)**2 rho_g**(n-1) (x-g)/rho_g``
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "attraction",
    "classic_repulsion",
    "improved_repulsion",
    "redirect_tangential",
    "attractive_potential",
    "classic_repulsive_potential",
    "improved_repulsive_potential",
    "RHO_FLOOR",
]

Vec = NDArray[np.float64]

RHO_FLOOR = 1e-9
"""Distances below this are clamped so that a robot touching an obstacle gets a finite force."""


def attraction(x: Vec, g: Vec, xi: float) -> Vec:
    """``F_att = -xi (x - g)``.

    Examples
    --------
    >>> attraction(np.array([1.0, 2.0]), np.array([4.0, 6.0]), 25.0).tolist()
    [75.0, 100.0]
    """
    return -xi * (x - g)


def _active(rho: Vec, rho0: float) -> tuple[Vec, NDArray[np.bool_]]:
    r = np.maximum(rho, RHO_FLOOR)
    return r, rho <= rho0


def classic_repulsion(rho: Vec, grad: Vec, eta: float, rho0: float) -> Vec:
    """Khatib's repulsion of each obstacle, ``(K, 2)``; zero beyond ``rho0``.

    Examples
    --------
    >>> classic_repulsion(np.array([0.5, 2.0]), np.array([[1.0, 0.0], [0.0, 1.0]]),
    ...                   8.0, 1.0).tolist()
    [[32.0, 0.0], [0.0, 0.0]]
    """
    r, on = _active(rho, rho0)
    mag = np.where(on, eta * (1.0 / r - 1.0 / rho0) / (r * r), 0.0)
    return mag[:, None] * grad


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
    r, on = _active(rho, rho0)
    d = x - g
    rho_g = float(np.hypot(d[0], d[1]))
    k = np.where(on, 1.0 / r - 1.0 / rho0, 0.0)
    mag1 = eta * k / (r * r) * rho_g**n
    rep1 = mag1[:, None] * grad
    if rho_g == 0.0:
        return rep1, np.zeros_like(grad)
    mag2 = 0.5 * n * eta * k * k * rho_g ** (n - 1.0)
    rep2 = -mag2[:, None] * (d / rho_g)[None, :]
    return rep1, rep2


def redirect_tangential(rep1: Vec, grad: Vec, f_att: Vec, sides: Vec) -> tuple[Vec, Vec]:
    """Turn each ``F_rep1`` that opposes ``F_att`` (angle > 90 deg) to its tangent.

    The tangent keeps the magnitude and is perpendicular to ``grad``; its side is the one
    with a positive dot product with ``F_att``. ``sides`` (``(K,)``, +1 left of ``grad``,
    -1 right, 0 none yet) is the side already chosen for each obstacle: it is kept, so
    the robot does not chatter. A tie (``F_att`` parallel to ``grad``) takes the left
    side. Returns the new forces and the updated sides.

    Examples
    --------
    >>> f, s = redirect_tangential(np.array([[-10.0, 0.0]]), np.array([[-1.0, 0.0]]),
    ...                            np.array([5.0, 1.0]), np.zeros(1))
    >>> f.tolist(), s.tolist()  # left of (-1, 0) is (0, -1); the side towards F_att is +y
    ([[0.0, 10.0]], [-1.0])
    """
    left = np.stack([-grad[:, 1], grad[:, 0]], axis=1)
    opposed = rep1 @ f_att < 0.0
    dot_left = left @ f_att
    # |dot| tiny relative to |F_att| is the collinear tie of Fig. 1a
    tie = np.abs(dot_left) <= 1e-12 * float(np.hypot(f_att[0], f_att[1]))
    fresh = np.where(tie, 1.0, np.sign(dot_left))
    chosen = np.where(sides != 0.0, sides, fresh)
    new_sides = np.where(opposed, chosen, sides)
    mag = np.hypot(rep1[:, 0], rep1[:, 1])
    turned = (mag * chosen)[:, None] * left
    return np.where(opposed[:, None], turned, rep1), new_sides


def attractive_potential(x: Vec, g: Vec, xi: float) -> float:
    """``U_att = xi rho_g**2 / 2``."""
    d = x - g
    return 0.5 * xi * float(d @ d)


def classic_repulsive_potential(rho: Vec, eta: float, rho0: float) -> float:
    """Sum of ``eta (1/rho - 1/rho0)**2 / 2`` over obstacles within ``rho0``."""
    r, on = _active(rho, rho0)
    k = np.where(on, 1.0 / r - 1.0 / rho0, 0.0)
    return float(0.5 * eta * np.sum(k * k))


def improved_repulsive_potential(
    rho: Vec, x: Vec, g: Vec, eta: float, rho0: float, n: float
) -> float:
    """Eq. 1 summed: ``eta (1/rho - 1/rho0)**2 rho_g**n / 2``."""
    d = x - g
    return classic_repulsive_potential(rho, eta, rho0) * float(np.hypot(d[0], d[1])) ** n
