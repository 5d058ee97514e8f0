"""The safety layer every controller shares: a collision monitor on time to collision.

In the spirit of Nav2's collision monitor (``nav2_collision_monitor``, README in
github.com/ros-navigation/navigation2; tutorial "Using Collision Monitor",
docs.nav2.org): the last stage between the controller and the motors, reading the sensor
data directly and changing the command when a collision is near, by zones: *stop*,
*slowdown* (Nav2's tutorial: the speed to 30 % while points are in the box) and
*approach* (``CollisionMonitorState``: "keep constant time interval before collision";
the robot's motion at the command is projected ``time_before_collision`` seconds ahead in
steps of ``simulation_time_step``, and the speed is cut so that a collision, if any, lies
at least that far ahead).

Here each control step the command is rolled out (:func:`~iapf.online.controllers.people.rollouts`:
the robot's velocity moving towards it within its limits) against two kinds of points:

- the laser's static hits (those not on a tracked person): the time to touch one must be
  at least the time to brake from the command's speed plus one control period (so the
  robot can always still stop: ``v / (2 a_max) + dt``);
- the tracked people, each walking on at its estimated velocity, its disc grown by
  ``sigmas`` of its uncertainty: the time to touch one must be at least
  ``time_before_collision``.

When the command fails, the largest fraction of its speed that passes is driven
(*approach*; none but zero: *stop*). Unlike a monitor that only watches walls, stopping
does not help against a person who walks on: when even a stop meets someone within the
horizon, the layer takes the way out (backwards if the unicycle may, sideways for the
holonomic robot, turning away) that meets nothing and lies nearest the command
(*evade*), else the one that meets it latest (*brace*). A person within
``slowdown_distance`` of the robot's boundary caps the speed at ``slowdown_ratio`` of
``v_max`` (*slowdown*) when the slower command is still clear. The loop records every
change of action as a ``safety`` event (:class:`~iapf.online.navigator.Navigator`).
``enabled = False`` passes every command through.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from .controllers.base import check_params
from .controllers.give_way_kernels import least_gap
from .controllers.people import give_way, people_rows, scan_field, static_hits
from .core_robot import ParameterError
from .messages import Scan, Tracks, Twist
from .ranges import Range
from .robot import RobotModel

__all__ = ["SafetyParams", "SafetyLayer", "SAFETY_ACTIONS"]

Vec = NDArray[np.float64]
SAFETY_ACTIONS = ("slowdown", "approach", "stop", "evade", "brace")
"""What the layer may do to a command (``""``: nothing)."""


@dataclass(frozen=True)
class SafetyParams:
    """The safety layer's settings (docs: "Driving online", the safety layer).

    Examples
    --------
    >>> SafetyParams().time_before_collision, SafetyParams(enabled=False).enabled
    (2.0, False)
    """

    enabled: bool = True
    time_before_collision: float = 2.0
    simulation_time_step: float = 0.1
    people_margin: float = 0.05
    static_margin: float = 0.0
    slowdown_distance: float = 0.3
    slowdown_ratio: float = 0.5
    sigmas: float = 1.0

    RANGES: ClassVar[dict[str, Range]] = {
        "time_before_collision": Range(0.0, 10.0, unit="s"),
        "simulation_time_step": Range(0.005, 1.0, unit="s"),
        "people_margin": Range(0.0, 2.0, unit="m"),
        "static_margin": Range(0.0, 1.0, unit="m"),
        "slowdown_distance": Range(0.0, 5.0, unit="m"),
        "slowdown_ratio": Range(0.0, 1.0),
        "sigmas": Range(0.0, 5.0),
    }

    def __post_init__(self) -> None:
        if not isinstance(self.enabled, bool | np.bool_):
            raise ParameterError(f"safety.enabled must be true or false, got {self.enabled!r}")
        check_params(self, "safety.")


class SafetyLayer:
    """The collision monitor of the module docstring for one robot and control period.

    Examples
    --------
    >>> layer = SafetyLayer(RobotModel(), 0.05)
    >>> scan = Scan(0.0, 0.0, 1.0, 0.05, 10.0, np.array([0.5]))  # a wall 0.5 m ahead
    >>> twist, action = layer.filter(np.zeros(3), Twist(0.5), Twist(1.0), scan, None)
    >>> action, twist.linear_x < 1.0
    ('approach', True)
    """

    def __init__(self, robot: RobotModel, dt: float, params: SafetyParams | None = None) -> None:
        self.robot, self.dt = robot, float(dt)
        self.params = SafetyParams() if params is None else params

    def filter(
        self, pose: Vec, velocity: Twist, command: Twist, scan: Scan, tracks: Tracks | None
    ) -> tuple[Twist, str]:
        """The command to drive and the action taken (``""``: ``command`` unchanged)."""
        p, m = self.params, self.robot
        if not p.enabled:
            return command, ""
        pose = np.asarray(pose, dtype=np.float64)
        people = people_rows(tracks, scan.time)
        reach = max(p.time_before_collision, m.v_max / (2 * m.a_max) + self.dt)
        slow = self._slowdown(float(pose[0]), float(pose[1]), people[0], people[3], command)
        twist, action = give_way(
            m,
            self.dt,
            pose,
            velocity,
            command,
            static_hits(scan, pose, people, m.v_max * 2 * reach + 2 * m.circumscribed_radius + 0.5),
            people,
            p.time_before_collision,
            h=p.simulation_time_step,
            people_margin=p.people_margin,
            static_margin=p.static_margin,
            sigmas=p.sigmas,
            first=slow,
            seen=scan_field(scan),
        )
        if action in ("evade", "brace"):
            # a way out from people never leads into a wall, nor where the laser cannot see
            hits = static_hits(scan, pose, people, margin=0.2)  # the people's are theirs
            walls = _meets_walls(pose, twist, hits, m.circumscribed_radius + p.static_margin, reach)
            if walls or not _seen_way(twist, scan):
                return Twist(), "stop"
        return twist, "slowdown" if action == "first" else action

    def _slowdown(self, x: float, y: float, pos: Vec, rad: Vec, command: Twist) -> Vec | None:
        """The command capped at the slowdown speed, if a person is in the zone and the
        command is faster (else None)."""
        p, m = self.params, self.robot
        if len(pos) == 0 or p.slowdown_distance <= 0:
            return None
        c = command.as_array()
        speed = math.hypot(c[0], c[1])
        top = p.slowdown_ratio * m.v_max
        if speed <= top:  # slow enough: the people's gaps do not matter
            return None
        if least_gap(pos, rad, x, y, m.circumscribed_radius) > p.slowdown_distance:
            return None
        out = c.copy()
        out[:2] *= top / speed
        return out


def _seen_way(twist: Twist, scan: Scan) -> bool:
    """Whether ``twist`` moves the robot towards a part of the world its laser sees: the
    direction of its motion in the robot's frame within the scan's field of view (a turn
    on the spot is always seen). The static hits are the scan's, so a way out behind a
    270-degree laser would be checked against nothing."""
    speed = math.hypot(twist.linear_x, twist.linear_y)
    if speed == 0.0:
        return True
    if scan.angle_max - scan.angle_min + scan.angle_increment >= 2 * math.pi - 1e-9:
        return True  # a laser all round
    heading = math.atan2(twist.linear_y, twist.linear_x)
    return scan.angle_min <= heading <= scan.angle_max


def _meets_walls(pose: Vec, twist: Twist, hits: Vec, radius: float, horizon: float) -> bool:
    """Whether holding ``twist`` for ``horizon`` seconds from ``pose`` brings the robot's
    disc within ``radius`` of a static hit (sampled every 0.05 s)."""
    if len(hits) == 0:
        return False
    x, y, yaw = (float(v) for v in pose[:3])
    steps = max(1, math.ceil(horizon / 0.05))
    for _ in range(steps):
        c, s = math.cos(yaw), math.sin(yaw)
        x += 0.05 * (c * twist.linear_x - s * twist.linear_y)
        y += 0.05 * (s * twist.linear_x + c * twist.linear_y)
        yaw += 0.05 * twist.angular_z
        if float(np.min(np.hypot(hits[:, 0] - x, hits[:, 1] - y))) < radius:
            return True
    return False
