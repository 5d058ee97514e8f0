"""DynaBARN: the BARN challenge's 60 worlds of moving cylinders, as online scenarios.

The data (``iapf/data/dynabarn``, converted from the challenge's world files and Gazebo
plugins by ``tools/dynabarn.py``; its README says how) holds, per world, the cylinders
(radius 0.5 m) and each one's looping Gazebo pose animation: timed key frames. Gazebo
(``gazebo::common::PoseAnimation``) moves a model between key frames on a Catmull-Rom
spline over the key frames' *index*: tangents ``(p[i+1] - p[i-1]) / 2`` (at the ends of an
open curve, the one neighbour's difference halved; a closed curve, first point equal to the
last, wraps), cubic Hermite in ``s = (t - t_i) / (t_{i+1} - t_i)``; at the animation's length
the time wraps and the model jumps to its first key frame. :func:`gazebo_samples`
rebuilds that motion as dense key frames, linear between them within 1 mm of the spline,
which ``scripted`` obstacles drive (:class:`~iapf.online.pedestrians.Pedestrian`).

The challenge's protocol (its ``run.py``, world indexes 300-359): the robot starts at
(11, 0) facing -x (yaw 3.14), outside the arena's open side, and drives to (-9, 0); success
within 1 m of the goal, no collision, in under 100 s. The arena's three walls are static
boxes; the robot has no prior map. Differences, stated: the obstacles' clock and the
robot's start together at t = 0, or the cylinders ``delay`` seconds ahead (in Gazebo the
animations start when the world loads, some seconds before the robot may move, and
``run.py`` starts its timer when the robot has moved 0.1 m; a quarter of the cylinders
start on the open side, x = 10, in the robot's way); the robot is a disc of radius 0.25 m
(the BARN folder's; the Clearpath Jackal is 0.508 x 0.430 m).
"""

from __future__ import annotations

import csv
import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .core_world import GridWorld, OccupancyGrid, ScenarioError
from .pedestrians import Pedestrian
from .robot import RobotModel
from .scenarios import OnlineScenario

__all__ = [
    "DYNABARN_WORLDS",
    "DYNABARN_START",
    "DYNABARN_GOAL",
    "DYNABARN_TIME_LIMIT",
    "DYNABARN_LENGTH",
    "DYNABARN_BOUNDS",
    "DYNABARN_ROBOT_RADIUS",
    "Animation",
    "DynaBarnData",
    "dynabarn_data",
    "gazebo_position",
    "gazebo_samples",
    "dynabarn_scenario",
    "delayed",
    "start_hit_time",
]

Vec = NDArray[np.float64]
DYNABARN_WORLDS = 60
DYNABARN_START = (11.0, 0.0, 3.14)  # run.py: INIT_POSITION = [11, 0, 3.14]
DYNABARN_GOAL = (-9.0, 0.0)  # run.py: GOAL_POSITION = [-20, 0], relative to the start
DYNABARN_TIME_LIMIT = 100.0
DYNABARN_LENGTH = 20.0
"""The straight line from the start to the goal, metres: the score's path length (``run.py``
takes ``GOAL_POSITION[0] - INIT_POSITION[0]`` = -31 m here, a negative length)."""
DYNABARN_BOUNDS = (-12.0, -12.0, 13.0, 12.0)
"""The map, ``xmin, ymin, xmax, ymax``: the arena, the start, and every cylinder's path
(Gazebo's spline overshoots the key frames, to 11.2 m from the centre)."""
DYNABARN_ROBOT_RADIUS = 0.25  # the BARN folder's disc robot
RESOLUTION = 0.05
SAMPLE_STEP = 0.05  # seconds between samples of the spline, at most
SAMPLE_TOLERANCE = 1e-3  # metres between the spline and its samples' chords, at most
_HERMITE = np.array([[2.0, -2.0, 1.0, 1.0], [-3.0, 3.0, -2.0, -1.0], [0, 0, 1, 0], [1, 0, 0, 0]])


@dataclass(frozen=True, eq=False)
class Animation:
    """A looping Gazebo pose animation: key frame ``times`` ``(K,)``, ``points`` ``(K, 2)``,
    its ``length`` (the loop period) and whether it loops."""

    times: Vec
    points: Vec
    length: float
    loop: bool


@dataclass(frozen=True, eq=False)
class DynaBarnData:
    """The converted worlds: each world's cylinders ``(plugin, radius)``, each plugin's
    animation, and each world's walls ``(xmin, ymin, xmax, ymax)``."""

    worlds: dict[int, tuple[tuple[str, float], ...]]
    animations: dict[str, Animation]
    walls: dict[int, tuple[tuple[float, float, float, float], ...]]


def _rows(folder: Path, name: str, header: tuple[str, ...]) -> list[dict[str, str]]:
    path = folder / name
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read the DynaBARN data: {exc.strerror}") from None
    if not rows or tuple(rows[0]) != header:
        raise ScenarioError(f"{path}: the header must be {','.join(header)}")
    return rows


@functools.lru_cache(maxsize=2)
def dynabarn_data(folder: str | None = None) -> DynaBarnData:
    """The DynaBARN data shipped with the package (or read from ``folder``).

    Examples
    --------
    >>> d = dynabarn_data()
    >>> len(d.worlds), len(d.worlds[0]), d.worlds[0][0], d.animations["easylibobs_0"].length
    (60, 11, ('easylibobs_51', 0.5), 39.73)
    """
    base = Path(folder) if folder else Path(str(resources.files("iapf") / "data" / "dynabarn"))
    worlds: dict[int, list[tuple[str, float]]] = {}
    for r in _rows(base, "worlds.csv", ("world", "obstacle", "plugin", "radius_m")):
        worlds.setdefault(int(r["world"]), []).append((r["plugin"], float(r["radius_m"])))
    frames: dict[str, list[dict[str, str]]] = {}
    for r in _rows(base, "keyframes.csv", ("plugin", "length_s", "loop", "time_s", "x", "y")):
        frames.setdefault(r["plugin"], []).append(r)
    animations = {
        name: Animation(
            np.array([float(r["time_s"]) for r in rows]),
            np.array([(float(r["x"]), float(r["y"])) for r in rows]),
            float(rows[0]["length_s"]),
            rows[0]["loop"] == "1",
        )
        for name, rows in frames.items()
    }
    walls: dict[int, list[tuple[float, float, float, float]]] = {}
    for r in _rows(base, "walls.csv", ("world", "name", "xmin", "ymin", "xmax", "ymax")):
        box = (float(r["xmin"]), float(r["ymin"]), float(r["xmax"]), float(r["ymax"]))
        walls.setdefault(int(r["world"]), []).append(box)
    return DynaBarnData(
        {k: tuple(v) for k, v in worlds.items()},
        animations,
        {k: tuple(v) for k, v in walls.items()},
    )


def _tangents(points: Vec) -> Vec:
    """Catmull-Rom tangents per key frame, as Gazebo's ``Spline::RecalcTangents`` (tension 0)."""
    n = len(points)
    tan = np.zeros_like(points)
    if n < 2:
        return tan
    tan[1:-1] = 0.5 * (points[2:] - points[:-2])
    if np.array_equal(points[0], points[-1]):  # a closed curve wraps round
        tan[0] = 0.5 * (points[1] - points[-2]) if n > 2 else 0.0
        tan[-1] = tan[0]
    else:
        tan[0] = 0.5 * (points[1] - points[0])
        tan[-1] = 0.5 * (points[-1] - points[-2])
    return tan


def _hermite(anim: Animation, seg: NDArray[np.int64], s: Vec) -> Vec:
    """Points at parameters ``s`` of segments ``seg`` (from key frame seg to seg + 1)."""
    tan = _tangents(anim.points)
    powers = np.stack([s**3, s**2, s, np.ones_like(s)], axis=-1) @ _HERMITE  # (n, 4)
    p0, p1 = anim.points[seg], anim.points[seg + 1]
    m0, m1 = tan[seg], tan[seg + 1]
    return powers[:, :1] * p0 + powers[:, 1:2] * p1 + powers[:, 2:3] * m0 + powers[:, 3:] * m1


def gazebo_position(anim: Animation, t: float | Sequence[float] | Vec) -> Vec:
    """Where Gazebo puts the model at times ``t`` (the animation's time wraps at its length
    when it loops): ``(n, 2)``.

    Examples
    --------
    >>> a = Animation(np.array([0.0, 1.0, 3.0]), np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]),
    ...               3.0, True)
    >>> gazebo_position(a, [0.0, 1.0, 2.0, 3.0]).tolist()  # a key frame, the spline, a wrap
    [[0.0, 0.0], [1.0, 0.0], [1.0625, 1.0], [0.0, 0.0]]
    """
    t = np.atleast_1d(np.asarray(t, dtype=np.float64))
    tau = np.mod(t, anim.length) if anim.loop else np.clip(t, 0.0, anim.length)
    k = len(anim.times)
    j = np.searchsorted(anim.times, tau, side="right")  # key frames at or before tau
    out = np.empty((len(t), 2))
    held = (j == 0) | (j == k)
    out[j == 0] = anim.points[0]
    out[j == k] = anim.points[-1]
    seg = j[~held] - 1
    s = (tau[~held] - anim.times[seg]) / (anim.times[seg + 1] - anim.times[seg])
    out[~held] = _hermite(anim, seg, s)
    return out


def gazebo_samples(anim: Animation) -> tuple[Vec, Vec]:
    """Dense key frames ``(times (n,), points (n, 2))`` of Gazebo's motion over one period:
    each key frame and, between two, enough samples (at most ``SAMPLE_STEP`` apart) that
    their chords stay within ``SAMPLE_TOLERANCE`` of the spline; a ``scripted`` obstacle
    with ``period = length`` drives it, wrap included.

    Examples
    --------
    >>> a = dynabarn_data().animations["easylibobs_0"]
    >>> t, p = gazebo_samples(a)
    >>> float(t[0]), float(t[-1]), p[-1].tolist() == a.points[-1].tolist(), len(t) > 790
    (0.0, 39.73, True, True)
    """
    times, points = [anim.times[:1]], [anim.points[:1]]
    for i in range(len(anim.times) - 1):
        t0, t1 = anim.times[i], anim.times[i + 1]
        n = max(1, math.ceil((t1 - t0) / SAMPLE_STEP - 1e-9))
        while True:
            s = np.arange(1, n + 1) / n
            mid = (np.arange(n) + 0.5) / n
            seg = np.full(n, i)
            ends = np.vstack([anim.points[i : i + 1], _hermite(anim, seg, s)])
            halfway = _hermite(anim, seg, mid)
            err = np.hypot(*(halfway - 0.5 * (ends[:-1] + ends[1:])).T).max()
            if err <= SAMPLE_TOLERANCE or n >= 4096:
                break
            n *= 2
        times.append(t0 + s * (t1 - t0))
        points.append(ends[1:])
    return np.concatenate(times), np.vstack(points)


@functools.lru_cache(maxsize=4)
def _walls(boxes: tuple[tuple[float, float, float, float], ...]) -> GridWorld:
    x0, y0, x1, y1 = DYNABARN_BOUNDS
    cols, rows = round((x1 - x0) / RESOLUTION), round((y1 - y0) / RESOLUTION)
    frame = OccupancyGrid(np.zeros((rows, cols), dtype=bool), RESOLUTION, (x0, y0))
    centres = frame.rc_to_xy(np.stack(list(np.indices(frame.shape)), axis=-1))
    occ = np.zeros((rows, cols), dtype=bool)
    for bx0, by0, bx1, by1 in boxes:
        occ |= (
            (centres[..., 0] > bx0)
            & (centres[..., 0] < bx1)
            & (centres[..., 1] > by0)
            & (centres[..., 1] < by1)
        )
    return GridWorld(OccupancyGrid(occ, RESOLUTION, (x0, y0)))


def delayed(times: Vec, points: Vec, period: float, delay: float) -> tuple[Vec, Vec]:
    """The key frames of a script that repeats every ``period`` seconds (its first key frame
    at 0 s, its last at ``period``), started ``delay`` seconds late: the same motion, ahead by
    ``delay``, its jump back to the first key frame moved to ``period - delay`` (two key
    frames at one time).

    Examples
    --------
    >>> t, p = delayed(np.array([0.0, 2.0, 4.0]), np.array([[0, 0], [2, 0], [2, 2]]), 4.0, 1.0)
    >>> t.tolist(), p.tolist()
    ([0.0, 1.0, 3.0, 3.0, 4.0], [[1.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 0.0], [1.0, 0.0]])
    """
    s = math.fmod(delay, period)
    if s == 0.0:
        return times, points
    at = np.array([np.interp(s, times, points[:, 0]), np.interp(s, times, points[:, 1])])
    after, before = times > s, times < s
    new_t = np.concatenate(
        [[0.0], times[after] - s, [period - s], times[before][1:] + period - s, [period]]
    )
    new_p = np.vstack([at, points[after], points[:1], points[before][1:], at])
    return new_t, new_p


@functools.lru_cache(maxsize=8)
def _people(world: int, delay: float = 0.0) -> tuple[Pedestrian, ...]:
    data = dynabarn_data()
    people = []
    for plugin, radius in data.worlds[world]:
        anim = data.animations[plugin]
        t, p = gazebo_samples(anim)
        if anim.loop:
            t, p = delayed(t, p, anim.length, delay)
        wps = tuple((float(x), float(y)) for x, y in p)
        people.append(
            Pedestrian(
                "scripted",
                wps[0],
                waypoints=wps,
                times=tuple(t.tolist()),
                period=anim.length if anim.loop else 0.0,
                radius=radius,
            )
        )
    return tuple(people)


def check_world(world: object) -> int:
    """``world`` as a DynaBARN world index, 0 to 59."""
    if isinstance(world, bool) or not isinstance(world, int | np.integer):
        raise ScenarioError(f"a DynaBARN world is an integer 0 to 59, got {world!r}")
    if not 0 <= world < DYNABARN_WORLDS:
        raise ScenarioError(f"DynaBARN has worlds 0 to {DYNABARN_WORLDS - 1}, got {world}")
    return int(world)


def check_delay(delay: object) -> float:
    """``delay`` as seconds, finite and >= 0."""
    if (
        isinstance(delay, bool)
        or not isinstance(delay, int | float)
        or not (math.isfinite(delay) and 0.0 <= delay <= DYNABARN_TIME_LIMIT * 10)
    ):
        raise ScenarioError(
            f"the DynaBARN delay is seconds in [0, {DYNABARN_TIME_LIMIT * 10:g}], got {delay!r}"
        )
    return float(delay)


def dynabarn_scenario(
    world: int, *, robot: RobotModel | None = None, delay: float = 0.0
) -> OnlineScenario:
    """DynaBARN world ``world`` (0-59, the challenge's 300-359) under the challenge's
    start, goal and time limit, with no prior map; the cylinders ``delay`` seconds into
    their motion when the robot starts.

    Examples
    --------
    >>> sc = dynabarn_scenario(5)
    >>> sc.name, sc.start, sc.goal, len(sc.people), sc.people[0].kind, sc.known
    ('dynabarn-5', (11.0, 0.0, 3.14), (-9.0, 0.0), 5, 'scripted', 'none')
    """
    world = check_world(world)
    return OnlineScenario(
        f"dynabarn-{world}",
        _walls(dynabarn_data().walls[world]),
        _walls(dynabarn_data().walls[world]),
        DYNABARN_START,
        DYNABARN_GOAL,
        known="none",
        people=_people(world, check_delay(delay)),
        robot=robot if robot is not None else RobotModel(radius=DYNABARN_ROBOT_RADIUS),
        time_limit=DYNABARN_TIME_LIMIT,
        description=f"DynaBARN world {world} (the challenge's {300 + world}): "
        f"{len(dynabarn_data().worlds[world])} moving cylinders, no prior map, 1 m, 100 s",
    )


def start_hit_time(
    world: int, radius: float = DYNABARN_ROBOT_RADIUS, horizon: float = 10.0, delay: float = 0.0
) -> float:
    """The first time (s) a cylinder of ``world`` touches a robot of ``radius`` standing at
    the start, within ``horizon`` seconds (``inf`` if none): a world where it is early is one
    no controller can pass unless it leaves at once.

    Examples
    --------
    >>> start_hit_time(5)
    inf
    """
    world = check_world(world)
    data = dynabarn_data()
    t = np.arange(0.0, horizon, 0.01)
    first = math.inf
    for plugin, r in data.worlds[world]:
        xy = gazebo_position(data.animations[plugin], t + check_delay(delay))
        gap = np.hypot(xy[:, 0] - DYNABARN_START[0], xy[:, 1] - DYNABARN_START[1])
        hit = np.nonzero(gap < radius + r)[0]
        if len(hit):
            first = min(first, float(t[hit[0]]))
    return first
