"""``rpp``: Regulated Pure Pursuit (S. Macenski, S. Singh, F. Martin, J. Gines,
"Regulated pure pursuit for robot path tracking", Autonomous Robots 47, 2023), the family
of Nav2's default controller, with Nav2's default parameters where they apply.

The carrot is the plan's point ``lookahead`` metres ahead (velocity-scaled:
``lookahead_time * v`` clamped to ``[min_lookahead, max_lookahead]``); the curvature
towards it is ``2 y / L^2`` in the robot's frame. Regulation: below the turning radius
``min_radius`` the speed scales with the radius; within ``cost_scaling_dist`` of an
obstacle (the nearest laser hit, from the footprint) it scales with the distance, both
not below ``min_regulated_speed``; within ``approach_dist`` of the goal it scales with
the remaining path, not below ``min_approach_speed``. A carrot more than
``rotate_min_angle`` off the heading is first turned to in place. The collision check
projects the command ``max_collision_time`` seconds ahead (never past the carrot): a
footprint that meets a laser point stops the robot, which reports ``blocked``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numba
import numpy as np
from numpy.typing import NDArray

from ..footprint import footprint_gap
from ..messages import Command, ControllerProblem, Scan, Tracks, Twist
from ..ranges import Range
from ..robot import RobotModel, integrate
from .base import check_params, configure, stop
from .common import PathFollower
from .dwa import local_points

__all__ = ["RPPParams", "RPPController", "make_rpp"]

Vec = NDArray[np.float64]


@dataclass(frozen=True)
class RPPParams:
    """Parameters of ``rpp`` (Nav2's defaults but ``max_lookahead``, raised from 0.9 m for
    a 1 m/s robot, and ``cost_scaling_dist``, 0.4 m instead of 0.6: chosen on 50 BARN
    worlds (0, 6, ..., 294) among 0.2, 0.4 and 0.6 m as the largest mean score without a
    collision).

    Examples
    --------
    >>> p = RPPParams()
    >>> p.lookahead_time, p.max_lookahead, p.cost_scaling_dist
    (1.5, 1.2, 0.4)
    """

    lookahead_time: float = 1.5
    min_lookahead: float = 0.3
    max_lookahead: float = 1.2
    rotate_min_angle: float = 0.785
    rotate_speed: float = 1.8
    min_radius: float = 0.9
    min_regulated_speed: float = 0.25
    cost_scaling_dist: float = 0.4
    cost_scaling_gain: float = 1.0
    approach_dist: float = 0.6
    min_approach_speed: float = 0.05
    max_collision_time: float = 1.0

    RANGES: ClassVar[dict[str, Range]] = {
        "lookahead_time": Range(0.0, 10.0, unit="s"),
        "min_lookahead": Range(0.01, 20.0, unit="m"),
        "max_lookahead": Range(0.01, 20.0, unit="m"),
        "rotate_min_angle": Range(0.0, math.pi, unit="rad"),
        "rotate_speed": Range(0.0, 20.0, low_open=True, unit="rad/s"),
        "min_radius": Range(0.0, 100.0, unit="m"),
        "min_regulated_speed": Range(0.0, 10.0, unit="m/s"),
        "cost_scaling_dist": Range(0.01, 10.0, unit="m"),
        "cost_scaling_gain": Range(0.0, 100.0),
        "approach_dist": Range(0.01, 100.0, unit="m"),
        "min_approach_speed": Range(0.0, 10.0, unit="m/s"),
        "max_collision_time": Range(0.0, 10.0, unit="s"),
    }

    def __post_init__(self) -> None:
        check_params(self)


@numba.njit(cache=True)
def _collides(
    points: Vec,
    radius: float,
    pose: Vec,
    v: float,
    vy: float,
    w: float,
    horizon: float,
    spacing: float,
    fp: Vec,
) -> bool:
    """True when the footprint meets a point along the arc of (v, vy, w) over ``horizon``
    seconds, checked every ``spacing`` metres (and every 0.1 rad of turning): the disc of
    ``radius``, or the footprint polygon ``fp`` (``radius`` its circumscribed radius)."""
    speed = math.hypot(v, vy)
    n = max(1, int(math.ceil(max(speed * horizon / spacing, abs(w) * horizon / 0.1))))
    x, y, yaw = pose[0], pose[1], pose[2]
    for _ in range(n):
        x, y, yaw = integrate(x, y, yaw, v, vy, w, horizon / n)
        if len(fp):
            if footprint_gap(fp, points, x, y, yaw, radius, 1.0) == 0.0:
                return True
            continue
        for i in range(len(points)):
            if math.hypot(points[i, 0] - x, points[i, 1] - y) < radius:
                return True
    return False


class RPPController:
    """Regulated Pure Pursuit with a collision-checked look ahead."""

    def __init__(self, robot: RobotModel, dt: float, params: RPPParams) -> None:
        self.name = "rpp"
        self.robot, self.dt, self.params = robot, float(dt), params
        self.follower = PathFollower()
        self.target: Vec | None = None

    def reset(self) -> None:
        self.follower.set_path(np.empty((0, 2)))
        self.target = None

    def set_plan(self, path: Vec) -> None:
        self.follower.set_path(path)

    def _speed(self, curvature: float, gap: float, remaining: float) -> float:
        p, v = self.params, self.robot.v_max
        if curvature != 0.0 and 1.0 / abs(curvature) < p.min_radius:
            v *= (1.0 / abs(curvature)) / p.min_radius
        if gap < p.cost_scaling_dist:
            v *= p.cost_scaling_gain * max(gap, 0.0) / p.cost_scaling_dist
        v = max(v, min(p.min_regulated_speed, self.robot.v_max))
        if remaining < p.approach_dist:
            v = max(v * remaining / p.approach_dist, p.min_approach_speed)
        return min(v, self.robot.v_max)

    def compute_velocity_commands(
        self, pose: Vec, velocity: Twist, scan: Scan, tracks: Tracks | None = None
    ) -> Command:
        if self.follower.empty:
            return stop()
        p, m = self.params, self.robot
        pose = np.asarray(pose, dtype=np.float64)
        self.follower.advance(pose[:2])
        look = min(max(p.lookahead_time * abs(velocity.linear_x), p.min_lookahead), p.max_lookahead)
        carrot = self.follower.carrot(pose[:2], look)
        self.target = carrot
        c, s = math.cos(pose[2]), math.sin(pose[2])
        dx, dy = carrot[0] - pose[0], carrot[1] - pose[1]
        lx, ly = c * dx + s * dy, -s * dx + c * dy  # the carrot in the robot's frame
        dist2 = max(lx * lx + ly * ly, 1e-9)
        outer, fp = m.circumscribed_radius, np.ascontiguousarray(m.vertices)
        points = local_points(scan, pose, m.v_max * p.max_collision_time + outer + 1.0, 0.05)
        if m.polygon:  # the distance from the footprint polygon
            gap = footprint_gap(fp, points, pose[0], pose[1], pose[2], outer, math.inf)
        else:
            gap = (
                float(np.min(np.hypot(points[:, 0] - pose[0], points[:, 1] - pose[1]))) - m.radius
                if len(points)
                else math.inf
            )
        remaining = self.follower.remaining(pose[:2])
        if m.holonomic:
            speed = self._speed(0.0, gap, remaining)
            n = math.sqrt(dist2)
            twist = Twist(speed * lx / n, speed * ly / n, 0.0)
        elif abs(math.atan2(ly, lx)) > p.rotate_min_angle:
            twist = Twist(0.0, 0.0, math.copysign(min(p.rotate_speed, m.omega_max), ly))
        else:
            curvature = 2.0 * ly / dist2
            v = self._speed(curvature, gap, remaining)
            w = min(max(v * curvature, -m.omega_max), m.omega_max)
            twist = Twist(v if w == v * curvature else w / curvature, 0.0, w)
        horizon = min(
            p.max_collision_time,
            math.sqrt(dist2) / max(math.hypot(twist.linear_x, twist.linear_y), 1e-6),
        )
        if _collides(
            points,
            outer,
            pose,
            twist.linear_x,
            twist.linear_y,
            twist.angular_z,
            horizon,
            0.05,
            fp,
        ):
            return stop(ControllerProblem.BLOCKED)
        return Command(twist)


def make_rpp(robot: RobotModel, dt: float, overrides: Mapping[str, Any]) -> RPPController:
    """The ``rpp`` controller.

    Examples
    --------
    >>> make_rpp(RobotModel(), 0.05, {}).params.lookahead_time
    1.5
    """
    return RPPController(robot, dt, configure(RPPParams(), overrides, "rpp"))
