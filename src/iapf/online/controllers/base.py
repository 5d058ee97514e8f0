"""The controller contract (Nav2's ``nav2_core::Controller``), goal and progress checkers.

A controller turns (pose, velocity, scan, plan) into a command and nothing else: checking
the goal and progress, replanning and the clock belong to the loop around it
(:mod:`iapf.online.drive`). Every controller of :data:`CONTROLLERS` passes one contract
test (``tests/online/test_controllers.py``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields, replace
from typing import Any, ClassVar, Protocol, TypeVar, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from ..core_robot import ParameterError, did_you_mean
from ..messages import Command, ControllerProblem, Scan, Tracks, Twist
from ..ranges import Range, check_fields
from ..robot import RobotModel

__all__ = [
    "CONTRACT",
    "Controller",
    "GoalChecker",
    "ProgressChecker",
    "configure",
    "check_params",
]

Vec = NDArray[np.float64]
P = TypeVar("P")


@runtime_checkable
class Controller(Protocol):
    """What every controller offers (the shape of Nav2's controller plugins), and all that
    the loop (:func:`iapf.online.drive`) and the experiments read of one.

    ``name`` is its registered name; ``params`` a frozen dataclass of its parameters (its
    fields are the names ``params=``, ``--set`` and ``--grid`` take); ``target`` the point
    it steers to now, ``(2,)`` metres, or None (recorded in the trajectory each step).
    """

    name: str

    @property
    def params(self) -> Any:
        """Its parameters: a frozen dataclass (an empty one when it has none)."""
        ...

    @property
    def target(self) -> Vec | None:
        """The point it steers to now, or None without a plan."""
        ...

    def set_plan(self, path: Vec) -> None:
        """Take a new global path, ``(K, 2)`` metres, from the robot to the goal."""
        ...

    def compute_velocity_commands(
        self, pose: Vec, velocity: Twist, scan: Scan, tracks: Tracks | None = None
    ) -> Command:
        """The command for the robot at ``pose`` ``(x, y, yaw)`` moving at ``velocity``,
        given this step's ``scan`` and the people it follows, ``tracks`` (None or empty when
        no one is tracked)."""
        ...

    def reset(self) -> None:
        """Forget everything but the configuration (a new run)."""
        ...


CONTRACT = ("name", "params", "target", "set_plan", "compute_velocity_commands", "reset")
"""The attributes of a :class:`Controller`."""

Factory = Callable[[RobotModel, float, Mapping[str, Any]], Controller]
"""``factory(robot, dt, overrides)``: a configured controller for a control period ``dt``."""


def check_params(obj: object, prefix: str = "") -> None:
    """Every number field of a frozen parameter dataclass must lie in its range, the
    class's ``RANGES`` table (:mod:`iapf.online.ranges`; docs/reference/parameters.md).

    Examples
    --------
    >>> from iapf.online.controllers.rpp import RPPParams
    >>> check_params(RPPParams(), "rpp.")  # the defaults lie in range
    >>> RPPParams(min_lookahead=0.0)
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: min_lookahead must lie in [0.01, 20] m, got 0.0
    """
    check_fields(obj, type(obj).RANGES, prefix)  # type: ignore[attr-defined]


def configure(defaults: P, overrides: Mapping[str, Any], where: str) -> P:
    """``defaults`` with ``overrides`` applied; an unknown name says which are known.

    Examples
    --------
    >>> configure(GoalChecker(), {"xy_tolerance": 0.5}, "goal").xy_tolerance
    0.5
    >>> configure(GoalChecker(), {"speed": 0.5}, "goal")
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: unknown goal parameter 'speed' (known: xy_tolerance)
    """
    names = [f.name for f in fields(defaults)]  # type: ignore[arg-type]
    for key in overrides:
        if key not in names:
            hint = did_you_mean(key, names) or f" (known: {', '.join(names)})"
            raise ParameterError(f"unknown {where} parameter {key!r}{hint}")
    values = {
        k: float(v)
        if isinstance(getattr(defaults, k), float)
        and isinstance(v, int)
        and not isinstance(v, bool)
        else v
        for k, v in overrides.items()
    }
    return replace(defaults, **values)  # type: ignore[type-var]


@dataclass(frozen=True)
class GoalChecker:
    """Reached when the robot's centre is within ``xy_tolerance`` metres of the goal
    (Nav2's SimpleGoalChecker default 0.25; the heading is not checked).

    Examples
    --------
    >>> GoalChecker().is_reached(np.array([1.0, 1.2, 0.0]), (1.0, 1.0))
    True
    """

    xy_tolerance: float = 0.25

    RANGES: ClassVar[dict[str, Range]] = {"xy_tolerance": Range(0.0, 10.0, low_open=True, unit="m")}

    def __post_init__(self) -> None:
        check_params(self)

    def is_reached(self, pose: Vec, goal: tuple[float, float]) -> bool:
        """True when ``pose`` is within the tolerance of ``goal``."""
        return math.hypot(pose[0] - goal[0], pose[1] - goal[1]) <= self.xy_tolerance


class ProgressChecker:
    """Nav2's SimpleProgressChecker: the robot must move ``radius`` metres (0.5) from
    where it last did within ``allowance`` seconds (10).

    Examples
    --------
    >>> p = ProgressChecker()
    >>> p.check(np.zeros(3), 0.0), p.check(np.zeros(3), 9.9), p.check(np.zeros(3), 10.1)
    (True, True, False)
    >>> p.check(np.array([0.6, 0.0, 0.0]), 10.2)
    True
    """

    def __init__(self, radius: float = 0.5, allowance: float = 10.0) -> None:
        if not (radius > 0 and allowance > 0):
            raise ParameterError(
                f"progress radius and allowance must be > 0, got {radius}, {allowance}"
            )
        self.radius, self.allowance = float(radius), float(allowance)
        self.reset()

    def reset(self) -> None:
        """Start afresh at the next pose checked."""
        self._baseline: tuple[float, float, float] | None = None

    def check(self, pose: Vec, time: float) -> bool:
        """False when the robot has not made progress in time (then the baseline restarts)."""
        if (
            self._baseline is None
            or math.hypot(pose[0] - self._baseline[0], pose[1] - self._baseline[1]) > self.radius
        ):
            self._baseline = (float(pose[0]), float(pose[1]), float(time))
            return True
        if time - self._baseline[2] > self.allowance:
            self._baseline = (float(pose[0]), float(pose[1]), float(time))
            return False
        return True


def stop(problem: ControllerProblem | None = None) -> Command:
    """A command to stand still (reporting ``problem``, if any)."""
    return Command(Twist(0.0, 0.0, 0.0), problem)
