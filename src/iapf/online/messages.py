"""What passes between the world and the robot, shaped like the ROS messages (docs/guide/online.md).

:class:`Twist` is a velocity or a command (``geometry_msgs/Twist`` in the robot's frame),
:class:`Scan` a laser scan (``sensor_msgs/LaserScan``), :class:`Tracks` the moving obstacles
the robot follows (shaped like a ``people_msgs/People`` message with covariances). Poses
are ``(x, y, yaw)``: metres, and radians counter-clockwise from +x (REP 103).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from .core_robot import ParameterError

__all__ = [
    "Twist",
    "Scan",
    "Tracks",
    "Command",
    "ControllerProblem",
    "scan_points",
    "sensor_pose",
    "wrap_angle",
    "beam_units",
]

Vec = NDArray[np.float64]


class ControllerProblem(StrEnum):
    """What a controller may report with a command (Nav2's controller exceptions, as a
    value); the loop may answer it by replanning, and its value is the replan's reason.

    Examples
    --------
    >>> ControllerProblem("blocked")
    <ControllerProblem.BLOCKED: 'blocked'>
    """

    TRAPPED = "trapped"  # a local minimum
    BLOCKED = "blocked"  # no safe motion towards the plan


def wrap_angle(a: float) -> float:
    """``a`` in ``(-pi, pi]``.

    Examples
    --------
    >>> round(wrap_angle(3 * math.pi / 2), 6)
    -1.570796
    """
    return math.pi - (math.pi - a) % (2.0 * math.pi)


@dataclass(frozen=True)
class Twist:
    """A velocity in the robot's frame: forward ``linear_x`` and sideways ``linear_y``
    (m/s; a unicycle has ``linear_y = 0``) and ``angular_z`` (rad/s, counter-clockwise).

    Examples
    --------
    >>> Twist(0.5, 0.0, -0.2).as_array().tolist()
    [0.5, 0.0, -0.2]
    """

    linear_x: float = 0.0
    linear_y: float = 0.0
    angular_z: float = 0.0

    def __post_init__(self) -> None:
        for name in ("linear_x", "linear_y", "angular_z"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ParameterError(f"{name} must be a finite number, got {v!r}")
            object.__setattr__(self, name, float(v))

    def as_array(self) -> Vec:
        """``[linear_x, linear_y, angular_z]``."""
        return np.array([self.linear_x, self.linear_y, self.angular_z])


@dataclass(frozen=True)
class Command:
    """What a controller answers: the twist to drive, and a problem it met (None, or a
    :class:`ControllerProblem`), which the loop may answer by replanning.

    Examples
    --------
    >>> Command(Twist(), ControllerProblem.TRAPPED).problem.value
    'trapped'
    >>> Command(Twist(), "trapped")
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: problem must be None or a ControllerProblem, got 'trapped'
    """

    twist: Twist
    problem: ControllerProblem | None = None

    def __post_init__(self) -> None:
        if self.problem is not None and not isinstance(self.problem, ControllerProblem):
            raise ParameterError(
                f"problem must be None or a ControllerProblem, got {self.problem!r}"
            )


@dataclass(frozen=True, eq=False)
class Scan:
    """One laser scan, as ``sensor_msgs/LaserScan``: beam ``i`` points at
    ``angle_min + i * angle_increment`` in the scanner's frame; ``ranges`` is ``(B,)``
    metres, ``inf`` where nothing is hit within ``range_max``. ``origin`` is the scanner's
    pose ``(x, y, yaw)`` in the robot's frame (the transform from ``base_link``; zero: the
    robot's centre and heading); :func:`sensor_pose` places it in the world.

    Examples
    --------
    >>> s = Scan(-0.5, 0.5, 0.5, 0.05, 10.0, np.array([1.0, np.inf, 2.0]))
    >>> s.angles().tolist()
    [-0.5, 0.0, 0.5]
    """

    angle_min: float
    angle_max: float
    angle_increment: float
    range_min: float
    range_max: float
    ranges: Vec
    time: float = 0.0
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        r = np.asarray(self.ranges, dtype=np.float64)
        if r.ndim != 1 or len(r) < 1:
            raise ParameterError(f"ranges must be a non-empty 1-D array, got shape {r.shape}")
        expected = int(round((self.angle_max - self.angle_min) / self.angle_increment)) + 1
        if len(r) != expected:
            raise ParameterError(
                f"ranges must hold {expected} beams for angles {self.angle_min} .. "
                f"{self.angle_max} by {self.angle_increment}, got {len(r)}"
            )
        r.setflags(write=False)
        object.__setattr__(self, "ranges", r)

    @functools.cached_property
    def _angles(self) -> Vec:
        a = np.asarray(
            self.angle_min + self.angle_increment * np.arange(len(self.ranges)), np.float64
        )
        a.setflags(write=False)
        return a

    def angles(self) -> Vec:
        """The angle of every beam in the robot's frame, ``(B,)`` radians (read-only)."""
        return self._angles

    def units(self) -> tuple[Vec, Vec]:
        """``cos`` and ``sin`` of every beam's angle in the robot's frame (read-only, shared
        by the scans of one laser): a beam's direction at heading ``yaw`` is their rotation
        by ``yaw``, two products instead of two trigonometric calls per beam."""
        return beam_units(self.angle_min, self.angle_increment, len(self.ranges))

    @classmethod
    def unchecked(
        cls,
        angle_min: float,
        angle_max: float,
        angle_increment: float,
        range_min: float,
        range_max: float,
        ranges: Vec,
        time: float,
        origin: tuple[float, float, float],
    ) -> Scan:
        """A scan made without the constructor's checks, for a sensor that guarantees them
        (``ranges`` a fresh 1-D float array of as many beams as the angles say, which it
        hands over): the simulator's laser, where the checks cost more than a scan's cast.

        Examples
        --------
        >>> s = Scan.unchecked(-0.5, 0.5, 0.5, 0.05, 10.0, np.ones(3), 0.0, (0.0, 0.0, 0.0))
        >>> s.angles().tolist(), s.ranges.flags.writeable
        ([-0.5, 0.0, 0.5], False)
        """
        ranges.setflags(write=False)
        s = object.__new__(cls)
        s.__dict__.update(
            angle_min=angle_min,
            angle_max=angle_max,
            angle_increment=angle_increment,
            range_min=range_min,
            range_max=range_max,
            ranges=ranges,
            time=time,
            origin=origin,
        )
        return s


@dataclass(frozen=True, eq=False)
class Tracks:
    """The moving obstacles (people) the robot follows at time ``time``, in the world frame.

    Row ``i`` is one track: ``ids[i]`` stays the same while the track is kept,
    ``position[i]`` and ``velocity[i]`` are its estimated centre (m) and velocity (m/s),
    ``covariance[i]`` the ``(4, 4)`` covariance of the state ``(x, y, vx, vy)``, and
    ``radius[i]`` the radius of its disc (m). Every controller receives one each control
    step (:meth:`~iapf.online.controllers.base.Controller.compute_velocity_commands`);
    :meth:`empty` when nothing moves in view.

    Examples
    --------
    >>> t = Tracks.empty()
    >>> len(t), t.position.shape, t.covariance.shape
    (0, (0, 2), (0, 4, 4))
    >>> one = Tracks(np.array([7]), np.array([[1.0, 2.0]]), np.array([[0.5, 0.0]]),
    ...              np.zeros((1, 4, 4)), np.array([0.3]), time=1.5)
    >>> one.predict(3.5).tolist()
    [[2.0, 2.0]]
    """

    ids: NDArray[np.int64]
    position: Vec
    velocity: Vec
    covariance: Vec
    radius: Vec
    time: float = 0.0

    def __post_init__(self) -> None:
        n = len(np.asarray(self.ids))
        shapes = {
            "ids": ((n,), np.int64),
            "position": ((n, 2), np.float64),
            "velocity": ((n, 2), np.float64),
            "covariance": ((n, 4, 4), np.float64),
            "radius": ((n,), np.float64),
        }
        for name, (shape, dtype) in shapes.items():
            a = np.asarray(getattr(self, name), dtype=dtype)
            if a.shape != shape:
                raise ParameterError(f"tracks: {name} must have shape {shape}, got {a.shape}")
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    def __len__(self) -> int:
        return len(self.ids)

    @classmethod
    def empty(cls, time: float = 0.0) -> Tracks:
        """No track."""
        return cls(
            np.empty(0, np.int64),
            np.empty((0, 2)),
            np.empty((0, 2)),
            np.empty((0, 4, 4)),
            np.empty(0),
            time,
        )

    def predict(self, t: float) -> Vec:
        """Every track's centre at time ``t`` at constant velocity, ``(N, 2)``."""
        return self.position + (t - self.time) * self.velocity


@functools.lru_cache(maxsize=16)
def beam_units(angle_min: float, increment: float, beams: int) -> tuple[Vec, Vec]:
    """``cos`` and ``sin`` of ``angle_min + increment * arange(beams)``, read-only."""
    a = angle_min + increment * np.arange(beams, dtype=np.float64)
    c, s = np.cos(a), np.sin(a)
    c.setflags(write=False)
    s.setflags(write=False)
    return c, s


def sensor_pose(scan: Scan, pose: Vec) -> Vec:
    """The scanner's pose ``(3,)`` in the world for a robot at ``pose`` (``scan.origin``
    composed with it).

    Examples
    --------
    >>> s = Scan(0.0, 0.0, 1.0, 0.05, 10.0, np.array([1.0]), origin=(0.055, 0.0, 0.0))
    >>> sensor_pose(s, np.array([1.0, 2.0, math.pi / 2])).round(9).tolist()
    [1.0, 2.055, 1.570796327]
    """
    ox, oy, oyaw = scan.origin
    if ox == 0.0 and oy == 0.0 and oyaw == 0.0:
        return np.asarray(pose, dtype=np.float64)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.array([pose[0] + c * ox - s * oy, pose[1] + s * ox + c * oy, pose[2] + oyaw])


def scan_points(scan: Scan, pose: Vec) -> Vec:
    """World points ``(M, 2)`` of the beams that hit something, for a robot at ``pose``.

    Examples
    --------
    >>> s = Scan(0.0, math.pi / 2, math.pi / 2, 0.05, 10.0, np.array([2.0, np.inf]))
    >>> scan_points(s, np.array([1.0, 1.0, 0.0])).tolist()
    [[3.0, 1.0]]
    """
    key = (float(pose[0]), float(pose[1]), float(pose[2]))
    last = _LAST_POINTS
    if last and last[0] is scan and last[1] == key:  # a step asks for it several times
        return last[2]
    ca, sa = scan.units()
    pose = sensor_pose(scan, pose)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    out = _points(np.ascontiguousarray(scan.ranges), ca, sa, float(pose[0]), float(pose[1]), c, s)
    out.setflags(write=False)
    _LAST_POINTS[:] = [scan, key, out]  # holds the scan: its id cannot be taken by another
    return out


@numba.njit(cache=True)
def _points(ranges: Vec, ca: Vec, sa: Vec, x: float, y: float, c: float, s: float) -> Vec:
    """The finite beams' world points: ``x + r (c ca - s sa)``, ``y + r (s ca + c sa)``."""
    m = 0
    for i in range(len(ranges)):
        m += math.isfinite(ranges[i])
    out = np.empty((m, 2))
    k = 0
    for i in range(len(ranges)):
        r = ranges[i]
        if math.isfinite(r):
            out[k, 0] = x + r * (c * ca[i] - s * sa[i])
            out[k, 1] = y + r * (s * ca[i] + c * sa[i])
            k += 1
    return out


_LAST_POINTS: list[Any] = []
"""The last :func:`scan_points` call's scan, pose and (read-only) answer."""
