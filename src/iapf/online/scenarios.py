"""Online scenarios: a truth, what the robot knows of it, people, a robot and a laser.

The four built-in ones: ``indoor-box`` (the paper's indoor map with a box
that is not on the robot's map half across the corridor: the first plan runs into it),
``indoor-door`` (the corridor wall has two doors, further along than the paper's one; the
near one is shut in the truth but open on the map, beyond the laser's reach at the start),
``corridor-people`` (a 3 m corridor with three people walking towards
the robot) and ``lab-crowd`` (ten people crossing the indoor map's laboratory).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from .core_world import (
    GridWorld,
    ParameterError,
    Scenario,
    ScenarioError,
    ShapeWorld,
    World,
    builtin,
)
from .laser import Laser
from .pedestrians import AREA_PER_PERSON, Pedestrian
from .ranges import DRIVE_RANGES, MAX_PEDESTRIANS, check_value
from .robot import RobotModel

__all__ = [
    "OnlineScenario",
    "ONLINE",
    "online_names",
    "online_builtin",
    "with_obstacles",
    "KNOWN",
    "PERCEPTION",
]

KNOWN = ("map", "none")
PERCEPTION = ("laser", "oracle")
"""How the controller learns of the people: the laser tracker's tracks (the default) or
the true people (for reference only)."""
Rect = tuple[float, float, float, float]


def with_obstacles(world: World, rectangles: Sequence[Sequence[float]]) -> World:
    """``world`` with extra rectangles (painted into a grid world's cells).

    Examples
    --------
    >>> w = with_obstacles(ShapeWorld((4.0, 4.0)), [(1.0, 1.0, 2.0, 2.0)])
    >>> w.user_obstacle_count
    1
    """
    if not rectangles:
        return world
    if isinstance(world, ShapeWorld):
        return ShapeWorld(
            world.size,
            tuple(world.rectangles) + tuple(tuple(r) for r in rectangles),
            world.polygons,
        )
    if isinstance(world, GridWorld):
        g = world.grid
        occ = g.occupied.copy()
        centres = g.rc_to_xy(np.stack(list(np.indices(occ.shape)), axis=-1))
        for x0, y0, x1, y1 in rectangles:
            occ |= (
                (centres[..., 0] >= x0)
                & (centres[..., 0] <= x1)
                & (centres[..., 1] >= y0)
                & (centres[..., 1] <= y1)
            )
        return GridWorld(type(g)(occ, g.resolution, g.origin))
    raise ScenarioError(f"cannot add obstacles to a {type(world).__name__}")


@dataclass(frozen=True, eq=False)
class OnlineScenario:
    """One online problem.

    Attributes
    ----------
    name : str
    truth : World
        The true static world: it decides sensing and collisions.
    known_map : World
        The map the robot is given with ``known = "map"`` (it may differ from the truth).
    start : (x, y, yaw)
    goal : (x, y)
    known : {"map", "none"}
        What the robot knows at the start: its map, or nothing (it still knows the map's
        extent).
    people : tuple of Pedestrian
    random_people : int
        Extra social pedestrians drawn from the run's seed.
    robot : RobotModel
    laser : Laser
    time_limit : float
        Seconds before the run ends with ``timeout``.
    description : str
    perception : {"laser", "oracle"}
        How the controller learns of the people: from the robot's laser tracker, or the
        true people (for reference only; :func:`iapf.online.drive`).
    """

    name: str
    truth: World
    known_map: World
    start: tuple[float, float, float]
    goal: tuple[float, float]
    known: str = "map"
    people: tuple[Pedestrian, ...] = ()
    random_people: int = 0
    robot: RobotModel = field(default_factory=RobotModel)
    laser: Laser = field(default_factory=Laser)
    time_limit: float = 120.0
    description: str = ""
    perception: str = "laser"

    def __post_init__(self) -> None:
        for name, cls in (("truth", World), ("known_map", World)):
            if not isinstance(getattr(self, name), cls):
                _wrong_type(name, "a World (ShapeWorld or GridWorld)", getattr(self, name))
        for name, cls in (("robot", RobotModel), ("laser", Laser)):  # type: ignore[assignment]
            if not isinstance(getattr(self, name), cls):
                _wrong_type(name, f"a {cls.__name__}", getattr(self, name))
        if isinstance(self.people, str | bytes) or not isinstance(self.people, Sequence):
            _wrong_type("people", "a sequence of Pedestrian", self.people)
        for i, person in enumerate(self.people):
            if not isinstance(person, Pedestrian):
                _wrong_type(f"people[{i}]", "a Pedestrian", person)
        if self.known not in KNOWN:
            raise ScenarioError(f"known must be one of {KNOWN}, got {self.known!r}")
        if self.perception not in PERCEPTION:
            raise ScenarioError(
                f"perception must be one of {PERCEPTION}, got {self.perception!r}"[:200]
            )
        if len(self.start) != 3 or not all(math.isfinite(v) for v in self.start):
            raise ScenarioError(f"start must be [x, y, yaw], got {list(self.start)}")
        object.__setattr__(self, "start", tuple(float(v) for v in self.start))
        base = Scenario(self.name, self.truth, self.start[:2], self.goal)  # bounds, distinct
        object.__setattr__(self, "goal", base.goal)
        r = self.robot.radius
        for label, p in (("start", self.start[:2]), ("goal", base.goal)):
            if self.truth.clearance(np.array(p)) < r:
                raise ScenarioError(
                    f"{label} ({p[0]}, {p[1]}) lies inside an obstacle or within the robot "
                    f"radius {r} of one"
                )
        for name in ("time_limit", "random_people"):
            key = "pedestrians" if name == "random_people" else name
            try:
                v = check_value(key, getattr(self, name), DRIVE_RANGES[key])
            except ParameterError as exc:
                raise ScenarioError(str(exc)) from None
            object.__setattr__(self, name, v)
        object.__setattr__(self, "people", tuple(self.people))
        _check_people(self)

    @classmethod
    def from_scenario(
        cls,
        sc: Scenario,
        *,
        yaw: float | None = None,
        truth_only: Sequence[Rect] = (),
        map_only: Sequence[Rect] = (),
        **kwargs: object,
    ) -> OnlineScenario:
        """An online scenario on an offline one's world (facing the goal unless ``yaw``);
        ``truth_only`` and ``map_only`` rectangles make the map differ from the truth. The
        robot is ``robot`` if given, else one of the offline robot's radius.

        Examples
        --------
        >>> from iapf import builtin
        >>> OnlineScenario.from_scenario(builtin("u-trap")).robot.radius
        0.0
        """
        kwargs.setdefault("robot", RobotModel(radius=float(sc.robot.radius)))
        if yaw is None:
            yaw = math.atan2(sc.goal[1] - sc.start[1], sc.goal[0] - sc.start[0])
        kwargs.setdefault("description", sc.description)
        return cls(
            sc.name,
            with_obstacles(sc.world, truth_only),
            with_obstacles(sc.world, map_only),
            (*sc.start, float(yaw)),
            sc.goal,
            **kwargs,  # type: ignore[arg-type]
        )


def _wrong_type(name: str, expected: str, value: object) -> None:
    raise ScenarioError(f"{name} must be {expected}, got {type(value).__name__} {value!r}"[:240])


def _check_people(sc: OnlineScenario) -> None:
    """Each person inside the map, clear of the walls (but a scripted one) and of the
    robot's start, its walk on the map; no more people than one per ``AREA_PER_PERSON``
    of the map (and at most ``MAX_PEDESTRIANS``), as random ones are."""
    x0, y0, x1, y1 = sc.truth.bounds
    most = min(MAX_PEDESTRIANS, int((x1 - x0) * (y1 - y0) / AREA_PER_PERSON))
    if len(sc.people) > most:
        raise ScenarioError(
            f"pedestrians: at most {most} people on a map of {x1 - x0:g} x {y1 - y0:g} m (one "
            f"per {AREA_PER_PERSON:g} m^2, at most {MAX_PEDESTRIANS}), got {len(sc.people)}"
        )
    box = f"[{x0:g}, {x1:g}] x [{y0:g}, {y1:g}]"
    start = sc.start[:2]
    for i, p in enumerate(sc.people):
        for key, q in (("start", p.start), *(("waypoints", w) for w in p.waypoints)):
            if not (x0 <= q[0] <= x1 and y0 <= q[1] <= y1):
                raise ScenarioError(
                    f"pedestrians[{i}].{key} must lie inside the map {box}, got "
                    f"({q[0]:g}, {q[1]:g})"
                )
        # a script goes where it is told, through walls too (as Gazebo's animated models)
        clear = math.inf if p.kind == "scripted" else float(sc.truth.clearance(np.array(p.start)))
        if clear < p.radius:
            raise ScenarioError(
                f"pedestrians[{i}].start ({p.start[0]:g}, {p.start[1]:g}) lies inside an "
                f"obstacle or within its radius {p.radius:g} m of one (clearance {clear:.3g} m)"
            )
        apart = p.radius + sc.robot.radius
        gap = math.hypot(p.start[0] - start[0], p.start[1] - start[1])
        if gap < apart:
            raise ScenarioError(
                f"pedestrians[{i}].start ({p.start[0]:g}, {p.start[1]:g}) overlaps the robot "
                f"at its start ({start[0]:g}, {start[1]:g}): {gap:.3g} m apart, at least "
                f"{apart:g} m (the two radii)"
            )


def _indoor_box() -> OnlineScenario:
    sc = replace(builtin("indoor"), name="indoor-box")
    return OnlineScenario.from_scenario(
        sc,
        yaw=0.0,
        truth_only=[(4.5, 27.0, 6.0, 28.6)],
        robot=RobotModel(),
        description="The indoor map; a box the map lacks stands half across the corridor, "
        "where the first plan runs: the robot must see it and replan past it.",
    )


def _indoor_door() -> OnlineScenario:
    sc = builtin("indoor")
    assert isinstance(sc.world, ShapeWorld)
    rects = [r for r in sc.world.rectangles if r[1] != 26.6]  # the corridor wall ...
    rects += [(0.0, 26.6, 16.0, 27.0), (17.8, 26.6, 26.0, 27.0), (27.8, 26.6, 30.0, 27.0)]
    world = ShapeWorld(sc.world.size, rects)  # ... with doors at x 16.0-17.8 and 26.0-27.8
    return OnlineScenario(
        "indoor-door",
        with_obstacles(world, [(16.0, 26.6, 17.8, 27.0)]),
        world,
        (1.5, 28.3, 0.0),
        sc.goal,
        description="The indoor map with two doors into the laboratory; the near one is "
        "shut, but open on the robot's map: it must find out and take the far one.",
    )


def _corridor_people() -> OnlineScenario:
    lanes = ((12.0, 1.0, 0.9), (16.0, 2.1, 1.1), (20.0, 1.5, 1.0))
    people = tuple(
        Pedestrian("social", (x, y), waypoints=((0.8, y), (23.2, y)), speed=s) for x, y, s in lanes
    )
    return OnlineScenario(
        "corridor-people",
        ShapeWorld((24.0, 3.0)),
        ShapeWorld((24.0, 3.0)),
        (1.5, 1.5, 0.0),
        (22.5, 1.5),
        people=people,
        description="A corridor 3 m wide and 24 m long; three people walk towards the "
        "robot (social force), and back.",
    )


def _lab_crowd() -> OnlineScenario:
    sc = builtin("indoor")
    lanes = [  # (start, far end, speed): east-west along y 16.5, 24.5, 7.5; north-south
        ((6.0, 16.5), (29.0, 16.5), 1.1),
        ((15.0, 16.5), (1.0, 16.5), 1.2),
        ((24.0, 16.5), (1.0, 16.5), 0.9),
        ((10.0, 24.5), (29.0, 24.5), 1.0),
        ((22.0, 24.5), (1.0, 24.5), 1.3),
        ((6.0, 7.5), (29.0, 7.5), 1.0),
        ((20.0, 7.5), (1.0, 7.5), 1.2),
        ((7.6, 12.0), (7.6, 25.0), 1.0),
        ((11.5, 20.0), (11.5, 2.0), 1.1),
        ((28.6, 10.0), (28.6, 25.0), 0.9),
    ]
    people = tuple(Pedestrian("social", a, waypoints=(b, a), speed=s) for a, b, s in lanes)
    return OnlineScenario(
        "lab-crowd",
        sc.world,
        sc.world,
        (1.5, 2.0, 0.0),
        (27.5, 24.0),
        people=people,
        description="The indoor map's laboratory with ten people crossing it along "
        "lanes (social force); the robot crosses the room diagonally.",
    )


ONLINE: dict[str, Callable[[], OnlineScenario]] = {
    "indoor-box": _indoor_box,
    "indoor-door": _indoor_door,
    "corridor-people": _corridor_people,
    "lab-crowd": _lab_crowd,
}


def online_names() -> tuple[str, ...]:
    """Names of the built-in online scenarios."""
    return tuple(ONLINE)


def online_builtin(name: str) -> OnlineScenario:
    """A built-in online scenario by name.

    Examples
    --------
    >>> online_builtin("corridor-people").goal
    (22.5, 1.5)
    """
    if not isinstance(name, str) or name not in ONLINE:
        raise ScenarioError(
            f"unknown online scenario {name!r}; choose one of {', '.join(ONLINE)}"[:300]
        )
    return ONLINE[name]()
