"""The built-in scenarios: the five problem cases of the docs and the paper's indoor map.

Each is small enough to read: rectangles are ``(xmin, ymin, xmax, ymax)`` in metres.
"""

from __future__ import annotations

from collections.abc import Callable

from ..errors import ScenarioError
from ..field.config import Robot
from ..scenario import Scenario
from ..world.shapes import ShapeWorld

__all__ = ["BUILTIN", "builtin", "builtin_names"]


def _gnron() -> Scenario:
    return Scenario(
        name="gnron",
        world=ShapeWorld((14.0, 8.0), rectangles=[(10.3, 3.0, 11.3, 5.0)]),
        start=(2.0, 4.0),
        goal=(10.0, 4.0),
        description="Goal 0.3 m in front of an obstacle, well inside its influence zone (GNRON).",
    )


def _single() -> Scenario:
    return Scenario(
        name="single-obstacle",
        world=ShapeWorld((16.0, 10.0), rectangles=[(7.0, 4.0, 9.0, 6.0)]),
        start=(2.0, 5.0),
        goal=(14.0, 5.0),
        description="One obstacle centred on the start-goal line (Fig. 1a): forces collinear.",
    )


def _wall() -> Scenario:
    pieces = [(9.0, y, 10.0, y + 2.0) for y in (2.0, 4.0, 6.0, 8.0, 10.0)]
    return Scenario(
        name="wall",
        world=ShapeWorld((20.0, 14.0), rectangles=pieces),
        start=(3.0, 7.0),
        goal=(17.0, 7.0),
        description="Five obstacles joined into a 10 m wall across the start-goal line (Fig. 1b).",
    )


def _u_trap() -> Scenario:
    u = [(11.0, 6.0, 12.0, 14.0), (7.0, 6.0, 11.0, 7.0), (7.0, 13.0, 11.0, 14.0)]
    return Scenario(
        name="u-trap",
        world=ShapeWorld((20.0, 20.0), rectangles=u),
        start=(3.0, 10.0),
        goal=(17.0, 10.0),
        description="A U-shaped wall open towards the start, the goal behind it (Fig. 1c).",
    )


def _corridor() -> Scenario:
    walls = [(6.0, 0.0, 14.0, 3.4), (6.0, 4.6, 14.0, 8.0)]
    return Scenario(
        name="corridor",
        world=ShapeWorld((20.0, 8.0), rectangles=walls),
        start=(2.0, 2.0),
        goal=(18.0, 5.5),
        description="A corridor 1.2 m wide, 8 m long: both walls within rho0 = 1.5 m.",
    )


def _indoor() -> Scenario:
    corridor_wall = [(0.0, 26.6, 9.8, 27.0), (11.6, 26.6, 30.0, 27.0)]  # door at x 9.8-11.6
    furniture = [
        (4.0, 19.0, 7.0, 22.0),
        (14.0, 21.0, 17.5, 23.0),
        (21.0, 17.0, 26.0, 18.5),
        (3.0, 9.0, 5.5, 13.0),
        (8.5, 3.0, 11.0, 5.0),
        (25.0, 3.0, 28.0, 7.0),
        (12.0, 14.0, 13.5, 16.0),
    ]
    u_shape = [(16.0, 9.0, 23.0, 9.6), (16.0, 9.6, 16.6, 14.0), (22.4, 9.6, 23.0, 14.0)]
    return Scenario(
        name="indoor",
        world=ShapeWorld((30.0, 30.0), rectangles=corridor_wall + furniture + u_shape),
        start=(1.5, 28.3),
        goal=(19.5, 6.5),
        robot=Robot(radius=0.0, step=0.3),
        planner={"max_iterations": 130},
        description=(
            "The paper's 30 x 30 m indoor map: a 3 m corridor along the top, a door into a "
            "laboratory with furniture of different sizes and a U-shaped obstacle open "
            "towards the door, the goal behind it."
        ),
    )


BUILTIN: dict[str, Callable[[], Scenario]] = {
    "gnron": _gnron,
    "single-obstacle": _single,
    "wall": _wall,
    "u-trap": _u_trap,
    "corridor": _corridor,
    "indoor": _indoor,
}


def builtin_names() -> tuple[str, ...]:
    """Names of the built-in scenarios, problem cases first.

    Examples
    --------
    >>> builtin_names()
    ('gnron', 'single-obstacle', 'wall', 'u-trap', 'corridor', 'indoor')
    """
    return tuple(BUILTIN)


def builtin(name: str) -> Scenario:
    """A built-in scenario by name.

    Examples
    --------
    >>> builtin("u-trap").goal
    (17.0, 10.0)
    """
    try:
        return BUILTIN[name]()
    except KeyError:
        raise ScenarioError(
            f"unknown built-in scenario {name!r}; choose one of {', '.join(BUILTIN)}"
        ) from None
