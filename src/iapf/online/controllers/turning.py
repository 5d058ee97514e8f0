"""A footprint polygon's way out when no command at its speed is safe.

A disc turns in place freely; a box does not: its corners sweep a circle of the
circumscribed radius. Stopped beside a post with the post in front of the middle of a
side, every turn brings the side nearer, and the strict rule of the speed regulation
("never nearer than it was, once within the stop margin") leaves only standing still —
for ever (the robot is then *stuck*). :func:`turn_in_place` keeps the regulation's
order but lets the polygon move while every point of its footprint stays more than
``turn_margin`` from every laser hit on the way: the commanded turn, then creeping
forward while turning that way, then turning the other way, then the same creeping, then
creeping straight on; it stands still only when none keeps that margin.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from ..messages import Twist
from ..robot import RobotModel

__all__ = ["turn_in_place", "CREEP_SPEEDS", "Retrace"]

CREEP_SPEEDS = (0.0, 0.1, 0.25)
"""Forward speeds (m/s) tried while turning, slowest first."""


def turn_in_place(
    twist: Twist,
    velocity: Twist,
    robot: RobotModel,
    check: Callable[[float, float], tuple[bool, float]],
    turn_margin: float,
    prefer: float = 0.0,
) -> Twist:
    """The first way out of ``twist`` that ``check(v, omega)`` finds safe, or keeps every
    footprint point more than ``turn_margin`` from the hits (``check``'s second value is
    the least distance plus ``robot.radius``), else standing still.

    The order: the commanded turn's direction at full turn rate and creeping speeds
    (:data:`CREEP_SPEEDS`), then the other direction; a command with no turn tries the
    side the robot is turning to first; ``prefer`` (the sign of the last way out, 0: none)
    goes first when given, so that a robot wedged between two posts keeps turning one way
    instead of rocking between the two.

    Examples
    --------
    >>> m = RobotModel(footprint=((-0.2, -0.1), (-0.2, 0.1), (0.2, 0.1), (0.2, -0.1)))
    >>> free = lambda v, w: (True, 1.0)
    >>> turn_in_place(Twist(0.0, 0.0, -1.0), Twist(), m, free, 0.01)
    Twist(linear_x=0.0, linear_y=0.0, angular_z=-1.0)
    >>> blocked_right = lambda v, w: (w > 0, 0.3 if w > 0 else 0.0)
    >>> turn_in_place(Twist(0.0, 0.0, -1.0), Twist(), m, blocked_right, 0.01)
    Twist(linear_x=0.0, linear_y=0.0, angular_z=1.0)
    >>> turn_in_place(Twist(0.0, 0.0, -1.0), Twist(), m, free, 0.01, prefer=1.0)
    Twist(linear_x=0.0, linear_y=0.0, angular_z=1.0)
    """
    w = twist.angular_z if twist.angular_z != 0.0 else velocity.angular_z
    side = 1.0 if w >= 0.0 else -1.0
    if prefer != 0.0:
        side = math.copysign(1.0, prefer)
    rates = (abs(w) if w != 0.0 else robot.omega_max, robot.omega_max)
    floor = robot.radius + turn_margin
    for sign in (side, -side):
        for rate in rates:
            for v in CREEP_SPEEDS:
                u = min(v, robot.v_max)
                ok, least = check(u, sign * rate)
                if ok or least > floor:
                    return Twist(u, 0.0, math.copysign(rate, sign))
    for v in CREEP_SPEEDS[1:]:  # wedged both ways: straight on, out of the wedge
        ok, least = check(v, 0.0)
        if ok or least > floor:
            return Twist(min(v, robot.v_max), 0.0, 0.0)
    return Twist(0.0, 0.0, 0.0)


class Retrace:
    """A footprint polygon's way back out of a wedge: reverse along the poses it drove.

    A box can drive into a place it can neither turn in nor leave forwards: between two
    posts on either side of its diagonal, or nose first into a corner whose posts its
    corners would sweep. Turning in place (:func:`turn_in_place`) cannot help there, and
    its laser sees nothing behind it. But the way it came is known free: its footprint
    swept those poses a moment ago. :class:`Retrace` keeps the trail of poses the robot
    drove (a point every ``spacing`` metres, at most ``keep`` of them) and, asked to
    back out, drives backwards along it at ``speed`` (pure pursuit of the trail point
    ``aim`` metres behind, turning at most ``omega_max``), for ``length`` metres or until
    the trail ends. It needs a robot that may reverse (``v_min < 0``).

    Examples
    --------
    >>> r = Retrace(length=0.5, speed=0.3)
    >>> for y in (0.0, 0.1, 0.2, 0.3, 0.4):   # drove up the y axis
    ...     r.record((0.0, y, math.pi / 2))
    >>> r.start((0.0, 0.4, math.pi / 2)), r.active
    (True, True)
    >>> t = r.command((0.0, 0.4, math.pi / 2), omega_max=4.0)
    >>> round(t.linear_x, 3), round(t.angular_z, 3)   # straight back down the trail
    (-0.3, 0.0)
    """

    def __init__(
        self,
        length: float = 0.6,
        speed: float = 0.3,
        aim: float = 0.25,
        spacing: float = 0.05,
        keep: int = 200,
    ) -> None:
        self.length, self.speed, self.aim = float(length), float(speed), float(aim)
        self.spacing, self.keep = float(spacing), int(keep)
        self.reset()

    def reset(self) -> None:
        """Forget the trail and stop backing."""
        self.trail: list[tuple[float, float, float]] = []
        self.left = 0.0
        self.last: tuple[float, float] | None = None

    @property
    def active(self) -> bool:
        """Whether the robot is backing out."""
        return self.left > 0.0

    def record(self, pose: tuple[float, float, float]) -> None:
        """Note the pose driven (not while backing: the trail is the way in)."""
        if self.active:
            return
        x, y = float(pose[0]), float(pose[1])
        if self.trail and math.hypot(x - self.trail[-1][0], y - self.trail[-1][1]) < self.spacing:
            return
        self.trail.append((x, y, float(pose[2])))
        if len(self.trail) > self.keep:
            del self.trail[: len(self.trail) - self.keep]

    def start(self, pose: tuple[float, float, float]) -> bool:
        """Begin backing out from ``pose``; False when there is no trail to back along."""
        if len(self.trail) < 2 or self.length <= 0:
            return False
        self.left, self.last = self.length, (float(pose[0]), float(pose[1]))
        return True

    def stop(self) -> None:
        """Stop backing (the trail behind stays)."""
        self.left = 0.0

    def command(self, pose: tuple[float, float, float], omega_max: float) -> Twist:
        """The reverse command at ``pose`` (a stop once the length is backed or the
        trail ends)."""
        x, y, yaw = float(pose[0]), float(pose[1]), float(pose[2])
        if self.last is not None:
            self.left -= math.hypot(x - self.last[0], y - self.last[1])
            self.last = (x, y)
        while self.trail and math.hypot(x - self.trail[-1][0], y - self.trail[-1][1]) < self.aim:
            if len(self.trail) == 1:
                break
            self.trail.pop()
        if self.left <= 0.0 or not self.trail:
            self.stop()
            return Twist(0.0, 0.0, 0.0)
        tx, ty, _ = self.trail[-1]
        if math.hypot(tx - x, ty - y) < 0.5 * self.aim:  # the trail's first pose: done
            self.stop()
            return Twist(0.0, 0.0, 0.0)
        back = yaw + math.pi  # the direction a reversing robot moves in
        err = (math.atan2(ty - y, tx - x) - back + math.pi) % (2 * math.pi) - math.pi
        omega = max(-omega_max, min(omega_max, 2.0 * err))
        v = -self.speed * max(math.cos(err), 0.0) ** 2
        return Twist(v, 0.0, omega)
