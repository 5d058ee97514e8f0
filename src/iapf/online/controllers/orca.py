"""``orca``: the robot as an ORCA agent (J. van den Berg, S. J. Guy, M. Lin, D. Manocha,
"Reciprocal n-body collision avoidance", ISRR 2009 / STAR 70, 2011), the ORCA baseline of
CrowdNav (C. Chen, Y. Liu, S. Kreiss, A. Alahi, "Crowd-robot interaction", ICRA 2019;
github:vita-epfl/CrowdNav, ``crowd_sim/envs/policy/orca.py``).

Each control step solves one agent's ORCA program (:func:`iapf.online.orca.orca_velocity`,
RVO2's linear programs): the people it is given (the ``tracks``) are agents that avoid
it in turn (half the avoidance each), the laser's hits that belong to no track (farther
than ``track_gate`` from each track's disc) are static discs of ``point_radius`` it
avoids alone (the hits ``point_spacing`` apart: a robot that kept off the hits alone
would touch a wall's corner between two beams), and the preferred velocity points at
the plan's point ``lookahead`` metres ahead, at ``v_max`` but within the last metres
(CrowdNav: the remaining way per second, so the robot slows into its goal). CrowdNav's parameters:
neighbours within 10 m, at most 10, time horizon 5 s, every disc 0.01 m (plus
``safety_space``, CrowdNav's 0) wider than its body. CrowdNav's rooms have no walls, so
its time horizon for obstacles does not matter there; ours is ``time_horizon_obst``
(2 s: with 5 s a wall 1 m ahead caps the speed towards it at 0.14 m/s).

A holonomic robot takes the velocity as it is (``vx``, ``vy`` in its frame). ORCA's
velocity is holonomic; CrowdNav's unicycle robot turns by at most pi/4 in a step of
0.25 s and then moves at its speed along the new heading. Ours turns towards the
velocity at the heading error per ``turn_time`` (0.25 s, CrowdNav's step; at most
``omega_max``) and moves at the velocity's component along its heading (never
backwards), so that it never drives at full speed across the velocity ORCA chose.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numba
import numpy as np
from numpy.typing import NDArray

from ..messages import Command, Scan, Tracks, Twist
from ..orca import orca_velocity
from ..ranges import Range
from ..robot import RobotModel
from .base import check_params, configure, stop
from .common import PathFollower
from .dwa import local_points

__all__ = ["ORCAParams", "ORCAController", "make_orca", "unicycle_command"]

Vec = NDArray[np.float64]
MARGIN = 0.01  # CrowdNav widens every disc by 0.01 m for ORCA


@dataclass(frozen=True)
class ORCAParams:
    """Parameters of ``orca`` (CrowdNav's ORCA but ``time_horizon_obst``).

    Examples
    --------
    >>> p = ORCAParams()
    >>> p.neighbor_dist, p.max_neighbors, p.time_horizon, p.time_horizon_obst
    (10.0, 10, 5.0, 2.0)
    """

    neighbor_dist: float = 10.0
    max_neighbors: int = 10
    time_horizon: float = 5.0
    time_horizon_obst: float = 2.0
    safety_space: float = 0.0
    lookahead: float = 1.0
    turn_time: float = 0.25
    point_spacing: float = 0.02
    point_radius: float = 0.05
    track_gate: float = 0.15

    RANGES: ClassVar[dict[str, Range]] = {
        "neighbor_dist": Range(0.0, 100.0, unit="m"),
        "max_neighbors": Range(0, 100, integer=True),
        "time_horizon": Range(0.01, 60.0, unit="s"),
        "time_horizon_obst": Range(0.01, 60.0, unit="s"),
        "safety_space": Range(0.0, 2.0, unit="m"),
        "lookahead": Range(0.01, 20.0, unit="m"),
        "turn_time": Range(0.01, 10.0, unit="s"),
        "point_spacing": Range(0.0, 10.0, unit="m"),
        "point_radius": Range(0.0, 1.0, unit="m"),
        "track_gate": Range(0.0, 2.0, unit="m"),
    }

    def __post_init__(self) -> None:
        check_params(self)


def unicycle_command(
    ux: float, uy: float, yaw: float, robot: RobotModel, turn_time: float
) -> Twist:
    """The unicycle command for the world-frame velocity ``(ux, uy)``: turn towards it at
    the heading error per ``turn_time`` (within ``omega_max``), move at its component
    along the heading (within ``[0, v_max]``).

    Examples
    --------
    >>> unicycle_command(0.0, 1.0, 0.0, RobotModel(), 0.25)  # a quarter turn to the left
    Twist(linear_x=0.0, linear_y=0.0, angular_z=2.0)
    >>> t = unicycle_command(1.0, 0.1, 0.0, RobotModel(), 0.25)
    >>> round(t.linear_x, 4), round(t.angular_z, 4)
    (1.0, 0.3987)
    """
    speed = math.hypot(ux, uy)
    if speed < 1e-9:
        return Twist(0.0, 0.0, 0.0)
    error = math.remainder(math.atan2(uy, ux) - yaw, math.tau)
    w = min(max(error / turn_time, -robot.omega_max), robot.omega_max)
    v = min(speed * math.cos(error), robot.v_max) if abs(error) < math.pi / 2 else 0.0
    return Twist(v, 0.0, w)


@numba.njit(cache=True)
def _untracked(points: Vec, centres: Vec, reach: Vec, radius: float) -> Vec:
    """The points farther than ``reach[j]`` from every track's centre ``j``, as static
    discs of ``radius`` (rows ``x, y, radius``)."""
    out = np.zeros((len(points), 3))
    k = 0
    for i in range(len(points)):
        keep = True
        for j in range(len(centres)):
            if math.hypot(points[i, 0] - centres[j, 0], points[i, 1] - centres[j, 1]) < reach[j]:
                keep = False
                break
        if keep:
            out[k, 0], out[k, 1], out[k, 2] = points[i, 0], points[i, 1], radius
            k += 1
    return out[:k].copy()


class ORCAController:
    """The robot as one ORCA agent among the tracks, round the laser's static points."""

    def __init__(self, robot: RobotModel, dt: float, params: ORCAParams) -> None:
        self.name = "orca"
        self.robot, self.dt, self.params = robot, float(dt), params
        self.follower = PathFollower()
        self.target: Vec | None = None

    def reset(self) -> None:
        self.follower.set_path(np.empty((0, 2)))
        self.target = None

    def set_plan(self, path: Vec) -> None:
        self.follower.set_path(path)

    def _neighbours(self, pose: Vec, scan: Scan, tracks: Tracks | None) -> tuple[Vec, Vec]:
        """The agents ``(K, 5)`` and static points ``(S, 3)`` of this step."""
        p, m = self.params, self.robot
        if tracks is None or len(tracks) == 0:
            agents = np.empty((0, 5))
        else:
            agents = np.column_stack(
                [tracks.position, tracks.velocity, tracks.radius + MARGIN + p.safety_space]
            )
        reach = (
            p.time_horizon_obst * m.v_max
            + m.circumscribed_radius
            + MARGIN
            + p.safety_space
            + p.point_radius
        )
        points = local_points(scan, pose, reach, p.point_spacing)
        statics = _untracked(
            points,
            np.ascontiguousarray(agents[:, :2]),
            np.ascontiguousarray(agents[:, 4] + p.track_gate),
            p.point_radius,
        )
        return agents, statics

    def compute_velocity_commands(
        self, pose: Vec, velocity: Twist, scan: Scan, tracks: Tracks | None = None
    ) -> Command:
        if self.follower.empty:
            return stop()
        p, m = self.params, self.robot
        pose = np.asarray(pose, dtype=np.float64)
        self.follower.advance(pose[:2])
        carrot = self.follower.carrot(pose[:2], p.lookahead)
        self.target = carrot
        dx, dy = carrot[0] - pose[0], carrot[1] - pose[1]
        d = math.hypot(dx, dy)
        # CrowdNav: the remaining way per second, at most the largest speed
        speed = min(m.v_max, self.follower.remaining(pose[:2]))
        prefx, prefy = (speed * dx / d, speed * dy / d) if d > 0.0 else (0.0, 0.0)
        c, s = math.cos(pose[2]), math.sin(pose[2])
        vx = c * velocity.linear_x - s * velocity.linear_y
        vy = s * velocity.linear_x + c * velocity.linear_y
        agents, statics = self._neighbours(pose, scan, tracks)
        ux, uy = orca_velocity(
            float(pose[0]),
            float(pose[1]),
            vx,
            vy,
            m.circumscribed_radius + MARGIN + p.safety_space,
            m.v_max,
            prefx,
            prefy,
            agents,
            -1,
            statics,
            p.neighbor_dist,
            p.max_neighbors,
            p.time_horizon,
            p.time_horizon_obst,
            self.dt,
        )
        if m.holonomic:
            return Command(Twist(c * ux + s * uy, -s * ux + c * uy, 0.0))
        return Command(unicycle_command(ux, uy, float(pose[2]), m, p.turn_time))


def make_orca(robot: RobotModel, dt: float, overrides: Mapping[str, Any]) -> ORCAController:
    """The ``orca`` controller.

    Examples
    --------
    >>> make_orca(RobotModel(), 0.05, {}).params.time_horizon
    5.0
    """
    return ORCAController(robot, dt, configure(ORCAParams(), overrides, "orca"))
