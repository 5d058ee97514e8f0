"""One planning problem: a world, a start, a goal, a robot and parameter overrides."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from .checks import require
from .errors import ScenarioError
from .field.config import Robot
from .world.protocol import World

__all__ = ["Scenario"]


def _point(name: str, value: Any) -> tuple[float, float]:
    try:
        raw = np.asarray(value)
        # numbers only: asarray would read True as 1.0 and "3" as 3.0
        if raw.dtype.kind not in "iuf" or any(isinstance(v, bool) for v in _items(value)):
            raise TypeError
        arr = raw.astype(np.float64).reshape(-1)
    except (TypeError, ValueError, OverflowError):
        raise ScenarioError(f"{name} must be [x, y], two numbers, got {_shown(value)}") from None
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ScenarioError(f"{name} must be two finite numbers [x, y], got {_shown(value)}")
    return (float(arr[0]), float(arr[1]))


def _items(value: Any) -> list[Any]:
    return list(value) if isinstance(value, list | tuple) else []


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


@dataclass(frozen=True, eq=False)
class Scenario:
    """A planning problem.

    Attributes
    ----------
    name : str
    world : World
        A :class:`~iapf.world.shapes.ShapeWorld` or :class:`~iapf.world.gridworld.GridWorld`.
    start, goal : (float, float)
        World points, metres; they must lie on the floor.
    robot : Robot
    planner : mapping
        Overrides of the method parameters (``xi``, ``eta``, ``rho0``, ...).
    description : str

    Examples
    --------
    >>> from iapf.world.shapes import ShapeWorld
    >>> sc = Scenario("box", ShapeWorld((10.0, 10.0), rectangles=[(4, 4, 6, 6)]), (1, 5), (9, 5))
    >>> sc.start, sc.goal, sc.robot.step
    ((1.0, 5.0), (9.0, 5.0), 0.3)
    """

    name: str
    world: World
    start: tuple[float, float]
    goal: tuple[float, float]
    robot: Robot = field(default_factory=Robot)
    planner: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""

    def __post_init__(self) -> None:
        require("name", self.name, str, "a string", ScenarioError)
        require("world", self.world, World, "a World (iapf.ShapeWorld or iapf.GridWorld)")
        require("robot", self.robot, Robot, "a Robot (iapf.Robot(radius=..., step=...))")
        require("planner", self.planner, Mapping, "a mapping of parameter overrides")
        start = _point("start", self.start)
        goal = _point("goal", self.goal)
        x0, y0, x1, y1 = self.world.bounds
        for label, p in (("start", start), ("goal", goal)):
            if not (x0 <= p[0] <= x1 and y0 <= p[1] <= y1):
                raise ScenarioError(
                    f"{label} ({p[0]}, {p[1]}) lies outside the map [{x0}, {x1}] x [{y0}, {y1}]"
                )
        if start == goal:
            raise ScenarioError(f"start and goal are the same point ({start[0]}, {start[1]})")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "goal", goal)
        object.__setattr__(self, "planner", MappingProxyType(dict(self.planner)))
