"""Robots: a disc or polygon footprint, velocity and acceleration limits, exact motion.

Two kinds (docs/guide/online.md): ``unicycle`` (differential drive; commands ``(v, omega)``) and
``holonomic`` (the paper's point, moving in any direction; commands ``(vx, vy)`` in its
frame, and ``omega`` if it wants to turn). A command is first clipped to the speed limits,
then the velocity moves towards it by at most ``a_max * dt`` (``alpha_max * dt`` for
``omega``); within a physics sub-step the velocity is constant, and the pose follows the
exact arc that a constant velocity in the robot's frame draws.

The defaults are a Jackal-class indoor robot (Clearpath Jackal: 0.51 x 0.43 m, top speed
2.0 m/s): radius 0.3 m, v_max 1.0 m/s indoors, omega_max 2.0 rad/s, a_max 1.5 m/s^2,
alpha_max 3.0 rad/s^2, no reversing. A robot may instead have a footprint polygon
(:mod:`iapf.online.footprint`: Nav2's ``footprint`` and ``footprint_padding``); its radius is
then the polygon's inscribed radius. :mod:`iapf.online.presets` holds named robots
(``jackal``: the Clearpath Jackal as shipped and as BARN configures it).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from typing import Any, ClassVar

import numba
import numpy as np
from numpy.typing import NDArray

from .core_robot import ParameterError
from .footprint import check_footprint, footprint_radii, pad_footprint
from .messages import Twist
from .ranges import Range, check_fields

__all__ = [
    "RobotModel",
    "RobotOverride",
    "robot_with",
    "KINDS",
    "limit_velocity",
    "integrate",
    "HOLONOMIC",
]

Vec = NDArray[np.float64]
KINDS = ("unicycle", "holonomic")
V_MAX, V_MIN, OMEGA_MAX, A_MAX, ALPHA_MAX, HOLONOMIC = range(6)
"""Columns of :meth:`RobotModel.limits`, the array the kernels take."""


@dataclass(frozen=True)
class RobotModel:
    """A disc robot with velocity and acceleration limits.

    Attributes
    ----------
    kind : {"unicycle", "holonomic"}
    radius : float
        Footprint radius, metres.
    v_max : float
        Top linear speed, m/s (for a holonomic robot: of the speed vector).
    v_min : float
        Lowest forward speed of a unicycle, m/s (<= 0; 0: it never reverses).
    omega_max : float
        Top turn rate, rad/s.
    a_max, alpha_max : float
        Linear (m/s^2) and angular (rad/s^2) acceleration limits.
    footprint : tuple of (x, y)
        The footprint polygon in the robot's frame (x forward, y left), metres, as Nav2's
        ``footprint``; empty (the default) for a disc of ``radius``. With a polygon,
        ``radius`` is set to its inscribed radius.
    footprint_padding : float
        Nav2's ``footprint_padding``: each vertex moves this far from the axes along both
        (:func:`~iapf.online.footprint.pad_footprint`); only with a polygon.

    Examples
    --------
    >>> m = RobotModel()
    >>> t = m.limit(Twist(0.0, 0.0, 0.0), Twist(5.0, 1.0, 9.0), 0.1)  # a_max, alpha_max * dt
    >>> round(t.linear_x, 9), t.linear_y, round(t.angular_z, 9)
    (0.15, 0.0, 0.3)
    >>> RobotModel(v_max=-1.0)
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: robot.v_max must lie in (0, 10] m/s, got -1.0
    """

    kind: str = "unicycle"
    radius: float = 0.3
    v_max: float = 1.0
    v_min: float = 0.0
    omega_max: float = 2.0
    a_max: float = 1.5
    alpha_max: float = 3.0
    footprint: tuple[tuple[float, float], ...] = ()
    footprint_padding: float = 0.0

    RANGES: ClassVar[dict[str, Range]] = {
        "radius": Range(0.0, 5.0, unit="m"),
        "v_max": Range(0.0, 10.0, low_open=True, unit="m/s"),
        "v_min": Range(-10.0, 0.0, unit="m/s"),
        "omega_max": Range(0.0, 20.0, low_open=True, unit="rad/s"),
        "a_max": Range(1e-3, 100.0, unit="m/s^2"),
        "alpha_max": Range(1e-3, 100.0, unit="rad/s^2"),
        "footprint_padding": Range(0.0, 1.0, unit="m"),
    }

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ParameterError(f"robot.kind must be one of {KINDS}, got {self.kind!r}")
        check_fields(self, self.RANGES, "robot.")
        if isinstance(self.footprint, str) or not hasattr(self.footprint, "__len__"):
            raise ParameterError(
                f"robot.footprint must be a list of [x, y] points, got {self.footprint!r}"[:200]
            )
        if len(self.footprint):
            points = check_footprint(self.footprint, self.footprint_padding)
            object.__setattr__(self, "footprint", points)
            object.__setattr__(self, "radius", self.inscribed_radius)
        else:
            object.__setattr__(self, "footprint", ())
            if self.footprint_padding != 0.0:
                raise ParameterError(
                    "robot.footprint_padding pads a footprint polygon; a disc robot has none "
                    f"(its radius is its size), got {self.footprint_padding}"
                )
        if self.v_min < -self.v_max:
            raise ParameterError(
                f"robot.v_min must lie in [-v_max, 0] = [{-self.v_max}, 0], got {self.v_min}"
            )

    @property
    def vertices(self) -> Vec:
        """The padded footprint polygon ``(K, 2)`` in the robot's frame (``(0, 2)`` for a disc)."""
        return _vertices(self.footprint, self.footprint_padding)

    @property
    def polygon(self) -> bool:
        """True when the robot has a footprint polygon (not a disc)."""
        return bool(self.footprint)

    @property
    def inscribed_radius(self) -> float:
        """The largest disc about the centre inside the footprint (``radius`` for a disc)."""
        return footprint_radii(self.vertices)[0] if self.footprint else self.radius

    @property
    def circumscribed_radius(self) -> float:
        """The smallest disc about the centre holding the footprint (``radius`` for a disc)."""
        return footprint_radii(self.vertices)[1] if self.footprint else self.radius

    @property
    def holonomic(self) -> bool:
        """True for the holonomic point."""
        return self.kind == "holonomic"

    def limits(self) -> Vec:
        """The limits as the kernels take them: ``[v_max, v_min, omega_max, a_max,
        alpha_max, holonomic]``."""
        return np.array(
            [self.v_max, self.v_min, self.omega_max, self.a_max, self.alpha_max, self.holonomic],
            dtype=np.float64,
        )

    def limit(self, velocity: Twist, command: Twist, dt: float) -> Twist:
        """The velocity after ``dt`` seconds of driving ``command`` from ``velocity``."""
        out = limit_velocity(self.limits(), velocity.as_array(), command.as_array(), float(dt))
        return Twist(float(out[0]), float(out[1]), float(out[2]))


@functools.lru_cache(maxsize=32)
def _vertices(footprint: tuple[tuple[float, float], ...], padding: float) -> Vec:
    if not footprint:
        v = np.empty((0, 2))
        v.setflags(write=False)
        return v
    return pad_footprint(footprint, padding)


RobotOverride = RobotModel | Mapping[str, Any] | None
"""A whole robot model, or some of its fields (``{"radius": 0.2}``), or nothing."""


def robot_with(base: RobotModel, override: RobotOverride) -> RobotModel:
    """``override`` if it is a robot model, else ``base`` with the fields it names.

    Examples
    --------
    >>> robot_with(RobotModel(v_max=0.8), {"radius": 0.2})  # doctest: +NORMALIZE_WHITESPACE
    RobotModel(kind='unicycle', radius=0.2, v_max=0.8, v_min=0.0, omega_max=2.0, a_max=1.5,
               alpha_max=3.0, footprint=(), footprint_padding=0.0)
    >>> robot_with(RobotModel(), {"size": 1})
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: robot.size: unknown key (known: kind, radius, v_max, v_min, omega_max, a_max, alpha_max, footprint, footprint_padding)
    """  # noqa: E501
    if override is None:
        return base
    if isinstance(override, RobotModel):
        return override
    if not isinstance(override, Mapping):
        raise ParameterError(
            f"robot must be a RobotModel (or a mapping of its fields), got "
            f"{type(override).__name__} {override!r}"[:200]
        )
    names = [f.name for f in fields(RobotModel)]
    values: dict[str, Any] = {}
    for key, value in override.items():
        if key not in names:
            raise ParameterError(f"robot.{key}: unknown key (known: {', '.join(names)})")
        current = getattr(base, key)
        plain_int = isinstance(value, int) and not isinstance(value, bool)
        values[key] = float(value) if isinstance(current, float) and plain_int else value
    out = replace(base, **values)
    if out.footprint and "radius" in values and values["radius"] != out.radius:
        raise ParameterError(
            f"robot.radius: this robot has a footprint polygon, whose inscribed radius "
            f"{out.radius:g} m is its radius; set robot.footprint = [] for a disc of "
            f"{values['radius']}"
        )
    return out


@numba.njit(cache=True)
def limit_velocity(lim: Vec, velocity: Vec, command: Vec, dt: float) -> Vec:
    """``command`` clipped to the speed limits, reached from ``velocity`` within the
    acceleration limits over ``dt`` (``(3,)`` arrays in the robot's frame)."""
    out = np.empty(3)
    w = min(max(command[2], -lim[OMEGA_MAX]), lim[OMEGA_MAX])
    dw = min(max(w - velocity[2], -lim[ALPHA_MAX] * dt), lim[ALPHA_MAX] * dt)
    out[2] = min(max(velocity[2] + dw, -lim[OMEGA_MAX]), lim[OMEGA_MAX])
    if lim[HOLONOMIC] == 0.0:
        vx = min(max(command[0], lim[V_MIN]), lim[V_MAX])
        dv = min(max(vx - velocity[0], -lim[A_MAX] * dt), lim[A_MAX] * dt)
        out[0] = min(max(velocity[0] + dv, lim[V_MIN]), lim[V_MAX])
        out[1] = 0.0
        return out
    cx, cy = command[0], command[1]
    speed = math.hypot(cx, cy)
    if speed > lim[V_MAX]:
        cx, cy = cx * lim[V_MAX] / speed, cy * lim[V_MAX] / speed
    dx, dy = cx - velocity[0], cy - velocity[1]
    dn = math.hypot(dx, dy)
    reach = lim[A_MAX] * dt
    if dn > reach:
        dx, dy = dx * reach / dn, dy * reach / dn
    out[0], out[1] = velocity[0] + dx, velocity[1] + dy
    speed = math.hypot(out[0], out[1])
    if speed > lim[V_MAX]:  # only by round-off
        out[0], out[1] = out[0] * lim[V_MAX] / speed, out[1] * lim[V_MAX] / speed
    return out


@numba.njit(cache=True)
def integrate(
    x: float, y: float, yaw: float, vx: float, vy: float, w: float, dt: float
) -> tuple[float, float, float]:
    """The pose after ``dt`` seconds at the constant robot-frame velocity ``(vx, vy, w)``:
    the exact arc (a straight line when ``w`` is 0)."""
    th = yaw + w * dt
    if abs(w * dt) < 1e-9:  # the arc's series to second order: exact in floating point
        c, s = math.cos(yaw + 0.5 * w * dt), math.sin(yaw + 0.5 * w * dt)
        nx, ny = x + (vx * c - vy * s) * dt, y + (vx * s + vy * c) * dt
    else:
        ds, dc = math.sin(th) - math.sin(yaw), math.cos(th) - math.cos(yaw)
        nx = x + (vx * ds + vy * dc) / w
        ny = y + (-vx * dc + vy * ds) / w
    return nx, ny, math.pi - (math.pi - th) % (2.0 * math.pi)
