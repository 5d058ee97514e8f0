"""The speed profile to the targets ahead, with the targets' own part computed once.

:func:`~iapf.online.controllers.speed_profile.speed_ahead` of
:func:`~iapf.online.controllers.speed_profile.corner_speeds` over the robot's position and
the targets ahead is asked every control step, and all of it but the first segment (robot
to the next target) and the corner at that target depends on the targets alone: the
headings, the segment lengths and the corner limits of the rest are kept until the targets
or the index into them change. The answer is the same number, bit for bit, as the two
functions give (the same numpy functions on the same values; the path length ahead summed
in the same order as ``numpy.cumsum``).

Robot side only: the targets come from the plan.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from .speed_profile import corner_speeds

__all__ = ["SpeedAhead"]

Vec = NDArray[np.float64]


@numba.njit(cache=True)
def _least(seg0: float, seg: Vec, lim: Vec, c: float) -> float:
    """The least of ``sqrt(v_k^2 + c s_k)``, ``s_k`` the length from the robot to vertex
    ``k`` (``seg0``, then ``seg``), ``v_k`` the vertex limits ``lim`` (the robot's first)."""
    best = math.sqrt(lim[0] * lim[0])
    s = seg0
    v = lim[1]
    best = min(best, math.sqrt(v * v + c * s))
    for k in range(len(seg)):
        s = s + seg[k]
        v = lim[k + 2]
        best = min(best, math.sqrt(v * v + c * s))
    return best


class SpeedAhead:
    """``speed_ahead(pts, corner_speeds(pts, ...), decel)`` for ``pts`` the robot's
    position followed by ``targets[index:]``, the targets' part kept between calls.

    Examples
    --------
    >>> from iapf.online.controllers.speed_profile import speed_ahead
    >>> targets = np.array([[4.0, 0.0], [4.0, 4.0], [8.0, 4.0]])
    >>> pts = np.vstack([[0.0, 0.0], targets])
    >>> old = speed_ahead(pts, corner_speeds(pts, 2.0, 4.0, 1.0, 0.6), 1.0)
    >>> SpeedAhead().speed(0.0, 0.0, targets, 0, 2.0, 4.0, 1.0, 0.6) == old
    True
    """

    def __init__(self) -> None:
        self._targets: Vec | None = None
        self._key: tuple[float, ...] = ()
        self._seg: Vec = np.empty(0)  # lengths of the segments between the targets ahead
        self._h1 = 0.0  # the heading from the first target ahead to the second
        self._lim: Vec = np.empty(0)  # limits at robot, first target, then the rest

    def _prepare(
        self, targets: Vec, index: int, v_max: float, omega_max: float, a_lat: float, length: float
    ) -> None:
        ahead = np.ascontiguousarray(targets[index:], dtype=np.float64).reshape(-1, 2)
        m = len(ahead)
        # the limits of the targets after the first: those of corner_speeds over the
        # targets alone (a corner needs its two segments, both between targets)
        lim = np.full(m + 1, float(v_max))
        if m >= 1:
            lim[-1] = 0.0
        if m >= 3:
            rest = corner_speeds(ahead, v_max, omega_max, a_lat, length)
            lim[2:-1] = rest[1:-1]
        if m >= 2:
            d = np.diff(ahead, axis=0)
            self._seg = np.ascontiguousarray(np.hypot(*d.T))
            self._h1 = float(np.arctan2(d[0, 1], d[0, 0]))
        else:
            self._seg = np.empty(0)
        self._lim = lim
        self._targets = targets
        self._key = (float(index), float(v_max), float(omega_max), float(a_lat), float(length))

    def speed(
        self,
        x: float,
        y: float,
        targets: Vec,
        index: int,
        v_max: float,
        omega_max: float,
        a_lat: float,
        corner_length: float,
    ) -> float:
        """The speed at ``(x, y)`` from which the robot brakes at ``a_lat`` to every
        target's corner limit ahead (``a_lat`` also bounds the corners' sideways
        acceleration, as ``_twist`` asks)."""
        key = (float(index), float(v_max), float(omega_max), float(a_lat), float(corner_length))
        if targets is not self._targets or key != self._key:
            self._prepare(targets, index, v_max, omega_max, a_lat, corner_length)
        m = len(self._lim) - 1
        if m == 0:  # the robot alone: the goal is reached at rest, where it stands
            return 0.0
        tx, ty = float(targets[index, 0]), float(targets[index, 1])
        dx, dy = tx - x, ty - y
        seg0 = float(np.hypot(dx, dy))
        lim = self._lim
        if m >= 2:  # the corner at the first target, as corner_speeds turns it
            h0 = float(np.arctan2(dy, dx))
            theta = abs((self._h1 - h0 + math.pi) % (2 * math.pi) - math.pi)
            if theta > 1e-9:
                turn = omega_max * corner_length / theta
                side = float(np.sqrt(a_lat * corner_length / theta))
                lim[1] = min(float(v_max), min(turn, side))
            else:
                lim[1] = float(v_max)
        return float(_least(seg0, self._seg, lim, 2.0 * a_lat))
