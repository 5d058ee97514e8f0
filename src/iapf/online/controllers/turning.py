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

__all__ = ["turn_in_place", "CREEP_SPEEDS"]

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
