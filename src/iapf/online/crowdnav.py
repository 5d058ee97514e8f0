"""CrowdNav's crossing protocols: circle crossing and square crossing, case for case.

C. Chen, Y. Liu, S. Kreiss and A. Alahi, "Crowd-Robot Interaction: Crowd-aware Robot
Navigation with Attention-based Deep Reinforcement Learning", ICRA 2019, and its code
(github.com/vita-epfl/CrowdNav, MIT licence: ``crowd_sim/envs/crowd_sim.py`` and
``crowd_nav/configs/env.config``). The robot (radius 0.3 m, preferred speed 1 m/s) crosses
from (0, -4) to (0, 4), facing its goal; each person (radius 0.3 m, preferred speed 1 m/s)
walks from a start to a goal and stays there:

- **circle crossing** (``generate_circle_crossing_human``): the start is
  ``4 (cos a, sin a)`` with ``a`` uniform in [0, 2 pi) plus a uniform noise of +-0.5 m
  (``v_pref`` / 2) on each axis, the goal its mirror through the centre; a start within
  0.8 m (the two radii and the discomfort distance 0.2 m) of the robot's or an earlier
  person's start or goal is drawn again;
- **square crossing** (``generate_square_crossing_human``): a side is chosen with
  probability 1/2, the start is uniform over that half of a 10 m square, the goal over
  the other half; a start within 0.8 m of another start, a goal within 0.8 m of another
  goal, is drawn again.

Test case ``i`` of CrowdNav seeds numpy's generator with ``1000 + i`` (its ``test``
phase's offset, the 1,000 validation cases before it) and draws the people one by one;
:func:`crossing_people` makes the same calls in the same order on
``numpy.random.RandomState(seed)``, so seed ``1000 + i`` gives CrowdNav's own test case
``i``, to the last bit. CrowdNav's 500 test cases are seeds 1000-1499.

CrowdNav's loop (``CrowdSim.step``) declares a timeout at the first step that begins at
``global_time >= time_limit - 1`` (24 s of its 25 s), before it looks at collisions or the
goal: a robot at its goal by 24.0 s succeeds, one that is not times out. Success is the
robot's centre within its radius (0.3 m) of the goal; a collision is any overlap of the
robot and a person during a step; a step is *in discomfort* when a person comes closer
than 0.2 m to the robot (edge to edge, :data:`DISCOMFORT_DISTANCE`).

The worlds here have no walls in reach: CrowdNav's plane is the middle of a
:data:`WORLD_SIZE` square floor (its origin at :data:`CENTRE`), whose border lies beyond
the laser's 10 m from every start and goal.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .core_world import ParameterError, ShapeWorld
from .laser import Laser
from .pedestrians import Pedestrian
from .robot import RobotModel
from .scenarios import OnlineScenario

__all__ = [
    "LAYOUTS",
    "CIRCLE_RADIUS",
    "SQUARE_WIDTH",
    "PERSON_RADIUS",
    "PERSON_SPEED",
    "ROBOT_RADIUS",
    "DISCOMFORT_DISTANCE",
    "CROWDNAV_TIME_LIMIT",
    "TEST_SEED_OFFSET",
    "TEST_CASES",
    "WORLD_SIZE",
    "CENTRE",
    "MAX_PEOPLE",
    "crossing_people",
    "crossing_world",
    "crossing_scenario",
    "PEOPLE_KIND",
    "robot_start_goal",
    "time_limit",
    "to_world",
    "FOVS",
]

Vec = NDArray[np.float64]
LAYOUTS = ("circle", "square")
CIRCLE_RADIUS = 4.0  # env.config [sim] circle_radius, metres
SQUARE_WIDTH = 10.0  # env.config [sim] square_width, metres
PERSON_RADIUS = 0.3  # env.config [humans] radius
PERSON_SPEED = 1.0  # env.config [humans] v_pref, m/s
ROBOT_RADIUS = 0.3  # env.config [robot] radius
ROBOT_SPEED = 1.0  # env.config [robot] v_pref, m/s
DISCOMFORT_DISTANCE = 0.2  # env.config [reward] discomfort_dist, metres (edge to edge)
CROWDNAV_TIME_LIMIT = 25.0  # env.config [env] time_limit, seconds (applied as 24 s)
TEST_SEED_OFFSET = 1000  # the test phase's seeds follow the 1,000 validation cases
TEST_CASES = 500  # env.config [env] test_size
WORLD_SIZE = 30.0  # metres a side: the border 11 m from the robot's start and goal
CENTRE = (WORLD_SIZE / 2, WORLD_SIZE / 2)
MAX_PEOPLE = {"circle": 15, "square": 40}
"""People per case at most. CrowdNav itself draws until a person fits, with no limit; here
a person gets :data:`MAX_DRAWS` draws, and each of CrowdNav's 500 test cases found room for
18 people on the circle and 50 on the square within them."""
MAX_DRAWS = 10_000  # draws of one person before the case is refused
PEOPLE_KIND = "orca"
"""How CrowdNav's people walk: by ORCA (van den Berg et al. 2011) with RVO2's and CrowdNav's
parameters (:mod:`iapf.online.pedestrians`), seeing the robot or not."""
FOVS = {"270": 1.5 * math.pi, "360": 2.0 * math.pi}
"""The laser's field of view by option: 270 degrees (the default laser), or all around."""


def robot_start_goal() -> tuple[tuple[float, float], tuple[float, float]]:
    """The robot's start and goal in CrowdNav's frame: (0, -4) and (0, 4).

    Examples
    --------
    >>> robot_start_goal()
    ((0.0, -4.0), (0.0, 4.0))
    """
    return (0.0, -CIRCLE_RADIUS), (0.0, CIRCLE_RADIUS)


def crossing_people(layout: str, seed: int, people: int) -> tuple[Vec, Vec]:
    """The starts and goals ``(people, 2)`` of CrowdNav's case ``seed``, in its frame.

    The same draws as CrowdNav's ``generate_circle_crossing_human`` and
    ``generate_square_crossing_human`` (module docstring), from
    ``numpy.random.RandomState(seed)``.

    Examples
    --------
    >>> starts, goals = crossing_people("circle", 1000, 5)  # CrowdNav's test case 0
    >>> starts.shape, bool(np.all(goals == -starts))
    ((5, 2), True)
    >>> crossing_people("triangle", 1000, 5)
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: crowdnav layout must be one of ('circle', 'square'), got 'triangle'
    """
    if layout not in LAYOUTS:
        raise ParameterError(f"crowdnav layout must be one of {LAYOUTS}, got {layout!r}")
    if isinstance(people, bool) or not isinstance(people, int | np.integer):
        raise ParameterError(f"crowdnav people must be an integer, got {people!r}")
    if not 1 <= people <= MAX_PEOPLE[layout]:
        raise ParameterError(
            f"crowdnav people must lie in [1, {MAX_PEOPLE[layout]}] for {layout} crossing, "
            f"got {people}"
        )
    rng = np.random.RandomState(seed)
    start, goal = robot_start_goal()
    # every agent placed so far: (x, y, goal x, goal y, radius); the robot first
    agents: list[tuple[float, float, float, float, float]] = [(*start, *goal, ROBOT_RADIUS)]
    draw = _circle_person if layout == "circle" else _square_person
    for i in range(people):
        agents.append(draw(rng, agents, seed, i))
    rows = np.array([a[:4] for a in agents[1:]], dtype=np.float64)
    return rows[:, :2].copy(), rows[:, 2:].copy()


def _near(x: float, y: float, ax: float, ay: float, limit: float) -> bool:
    # numpy's norm, as CrowdNav measures: a rejection on the boundary goes the same way
    return bool(np.linalg.norm((x - ax, y - ay)) < limit)


def _refused(seed: int, i: int) -> ParameterError:
    return ParameterError(
        f"crowdnav case {seed}: no room found for person {i + 1} in {MAX_DRAWS} draws"
    )


def _circle_person(
    rng: np.random.RandomState,
    agents: list[tuple[float, float, float, float, float]],
    seed: int,
    i: int,
) -> tuple[float, float, float, float, float]:
    for _ in range(MAX_DRAWS):
        angle = rng.random_sample() * np.pi * 2
        px_noise = (rng.random_sample() - 0.5) * PERSON_SPEED
        py_noise = (rng.random_sample() - 0.5) * PERSON_SPEED
        px = CIRCLE_RADIUS * np.cos(angle) + px_noise
        py = CIRCLE_RADIUS * np.sin(angle) + py_noise
        collide = False
        for ax, ay, gx, gy, r in agents:
            min_dist = PERSON_RADIUS + r + DISCOMFORT_DISTANCE
            if _near(px, py, ax, ay, min_dist) or _near(px, py, gx, gy, min_dist):
                collide = True
                break
        if not collide:
            return float(px), float(py), float(-px), float(-py), PERSON_RADIUS
    raise _refused(seed, i)


def _square_person(
    rng: np.random.RandomState,
    agents: list[tuple[float, float, float, float, float]],
    seed: int,
    i: int,
) -> tuple[float, float, float, float, float]:
    sign = -1 if rng.random_sample() > 0.5 else 1
    for _ in range(MAX_DRAWS):
        px = rng.random_sample() * SQUARE_WIDTH * 0.5 * sign
        py = (rng.random_sample() - 0.5) * SQUARE_WIDTH
        if not any(
            _near(px, py, ax, ay, PERSON_RADIUS + r + DISCOMFORT_DISTANCE)
            for ax, ay, _, _, r in agents
        ):
            break
    else:
        raise _refused(seed, i)
    for _ in range(MAX_DRAWS):
        gx = rng.random_sample() * SQUARE_WIDTH * 0.5 * -sign
        gy = (rng.random_sample() - 0.5) * SQUARE_WIDTH
        if not any(
            _near(gx, gy, agx, agy, PERSON_RADIUS + r + DISCOMFORT_DISTANCE)
            for _, _, agx, agy, r in agents
        ):
            return float(px), float(py), float(gx), float(gy), PERSON_RADIUS
    raise _refused(seed, i)


def crossing_world() -> ShapeWorld:
    """The open floor the crossings happen on: :data:`WORLD_SIZE` a side, no obstacle.

    Examples
    --------
    >>> crossing_world().size, CENTRE
    ((30.0, 30.0), (15.0, 15.0))
    """
    return ShapeWorld((WORLD_SIZE, WORLD_SIZE))


def to_world(points: Vec) -> Vec:
    """Points ``(N, 2)`` of CrowdNav's frame in the floor's frame (shifted by :data:`CENTRE`).

    >>> to_world(np.array([[0.0, -4.0]])).tolist()
    [[15.0, 11.0]]
    """
    return np.asarray(points, dtype=np.float64) + np.array(CENTRE)


def time_limit(rate: float) -> float:
    """The drive's time limit that applies CrowdNav's 25 s as its code does: our loop looks
    at the goal at the start of each control step (``rate`` Hz), so the last look falls at
    24 s when the limit is half a period beyond it.

    >>> time_limit(20.0), math.ceil(time_limit(20.0) * 20.0)  # steps: the last starts at 24 s
    (24.025, 481)
    """
    return CROWDNAV_TIME_LIMIT - 1.0 + 0.5 / rate


def crossing_scenario(
    layout: str,
    seed: int,
    people: int = 5,
    *,
    visible: bool = False,
    robot: str = "holonomic",
    fov: str = "270",
    rate: float = 20.0,
) -> OnlineScenario:
    """CrowdNav's case ``seed`` of ``layout`` crossing as an online scenario: the robot
    (``robot`` kind, radius 0.3 m, 1 m/s) from (0, -4) facing its goal (0, 4), ``people``
    people who walk to their goals at 1 m/s and stay there, seen by the robot's laser
    (``fov`` "270" or "360" degrees); the people walk by ORCA and see the robot when
    ``visible``. The time
    limit applies CrowdNav's 25 s as its code does (:func:`time_limit`).

    Examples
    --------
    >>> sc = crossing_scenario("circle", 1000)
    >>> sc.name, sc.start[:2], sc.goal, len(sc.people), sc.robot.kind, sc.time_limit
    ('circle-1000', (15.0, 11.0), (15.0, 19.0), 5, 'holonomic', 24.025)
    """
    if fov not in FOVS:
        raise ParameterError(f"crowdnav laser must be one of {tuple(FOVS)}, got {fov!r}")
    starts, goals = crossing_people(layout, seed, people)
    start, goal = (to_world(np.array([p]))[0] for p in robot_start_goal())
    kind = PEOPLE_KIND
    walkers = tuple(
        Pedestrian(
            kind,
            (float(a[0]), float(a[1])),
            waypoints=((float(b[0]), float(b[1])),),
            speed=PERSON_SPEED,
            radius=PERSON_RADIUS,
            sees_robot=visible,
        )
        for a, b in zip(to_world(starts), to_world(goals), strict=True)
    )
    world = crossing_world()
    seen = "see" if visible else "do not see"
    return OnlineScenario(
        f"{layout}-{seed}",
        world,
        world,
        (float(start[0]), float(start[1]), math.pi / 2),
        (float(goal[0]), float(goal[1])),
        people=walkers,
        robot=RobotModel(kind=robot, radius=ROBOT_RADIUS, v_max=ROBOT_SPEED),
        laser=Laser(fov=FOVS[fov]),
        time_limit=time_limit(rate),
        description=f"CrowdNav's {layout} crossing, case {seed}: {people} people ({kind}) "
        f"who {seen} the robot; the robot crosses from (0, -4) to (0, 4) in CrowdNav's frame "
        f"(centred at {CENTRE[0]:g}, {CENTRE[1]:g} here).",
    )
