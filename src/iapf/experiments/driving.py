"""Online episodes: a problem of a suite driven closed loop by a controller.

An online episode is one :func:`iapf.online.drive.drive`: a problem of any suite, a registered
controller (:data:`iapf.online.CONTROLLERS`), the parameter values it takes from the grid, and a
seed (the laser's noise and the random people). What the robot is given depends on where
the problem comes from — its *protocol*:

- **BARN** (a folder with ``barn.csv``): BARN's own rules (the challenge's ``run.py``):
  the Clearpath Jackal as the challenge configures it (the ``jackal`` preset,
  :mod:`iapf.online.presets`: its footprint box, 2 m/s and the Hokuyo UST-10 0.055 m
  ahead; ``robot.preset=disc`` drives the folder's disc instead), the start pose facing +y
  (yaw 1.57), no prior map (``known = "none"``: only the map's outline), success within
  1 m of the goal with no collision in under 100 s of simulated time, the time counted from
  the moment the robot is 0.1 m from its start (as ``run.py`` starts its clock), and the
  score ``success * t_opt / clip(t, 2 t_opt, 8 t_opt)`` (:func:`barn_score`) with ``t_opt``
  from ``barn.csv``. :mod:`iapf.experiments.barn` averages as ``report_test.py`` does.
- **DynaBARN** (``dynabarn:...``, :mod:`iapf.online.dynabarn`): the challenge's start
  (11, 0) facing -x, goal (-9, 0), no prior map, success within 1 m with no collision in
  under 100 s, the moving cylinders as ``scripted`` obstacles, the Jackal as for BARN; the
  score is BARN's with ``t_opt`` = the straight 20 m at BARN's 2 m/s, 10 s (the challenge's
  ``run.py`` takes a path length of -31 m here, which makes every success score 0.125
  whatever its time).
- **Floors** (``floors:...``): the map of walls and doors is known, the furniture is not
  (the robot must see it and replan), and ``people=N`` seeded random social pedestrians
  walk the floor; the robot starts facing its goal; Nav2's goal tolerance (0.25 m) and a
  120 s limit.
- **CrowdNav** (``crowdnav:circle``, ``crowdnav:square``): CrowdNav's rules
  (:mod:`iapf.online.crowdnav`): its case's people, the robot (radius 0.3 m, 1 m/s) from
  (0, -4) facing (0, 4), success within 0.3 m (the robot's radius) by 24 s (its 25 s
  limit as its code applies it), the whole floor known (it is empty).
- **Anything else** (built-in cases, ``online`` scenarios, maps, TOML files): the
  scenario's own knowledge, people and limits; facing the goal; 0.25 m.

Grid keys: any controller's parameter (crossed only with the controllers that have it),
``robot.preset`` (a named robot of :mod:`iapf.online.presets`, with its laser, or ``disc``:
the problem's own disc robot; ``--robot`` on the command line), ``robot.KEY``
(:class:`~iapf.online.RobotModel`), ``laser.KEY`` (:class:`~iapf.online.Laser`),
``planning.KEY`` (:class:`~iapf.online.planning.PlanningConfig`), ``safety.KEY``
(:class:`~iapf.online.safety.SafetyParams`: ``safety.enabled=true,false`` measures the
safety layer on and off) and ``drive.perception`` (``laser``, the default, or ``oracle``:
the controller is handed the true people, for reference only).

>>> barn_score(True, 20.0, 6.0), barn_score(True, 5.0, 6.0), barn_score(False, 5.0, 6.0)
(0.3, 0.5, 0.0)
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from ..errors import IapfError, ParameterError
from ..online import CONTROLLERS, PERCEPTION, Laser, OnlineScenario, RobotModel, make_controller
from ..online.crowd_measures import discomfort_steps
from ..online.drive import drive
from ..online.planning import PlanningConfig
from ..online.result import DriveResult
from ..online.safety import SafetyParams
from .suites import Problem

__all__ = [
    "Protocol",
    "barn_score",
    "controller_parameters",
    "drive_applies",
    "drive_parameter_names",
    "split_drive_params",
    "check_drive_params",
    "online_problem",
    "run_drive_episode",
    "replay",
    "warm_up",
    "controller_label",
    "TABLES",
    "BARN_START_YAW",
    "BARN_TIME_LIMIT",
    "BARN_GOAL_TOLERANCE",
    "BARN_START_MOVE",
    "barn_start_time",
]

TABLES = ("robot", "laser", "planning", "safety", "drive")
"""Prefixes of the grid keys that are not the controller's: ``robot.v_max`` and so on."""
DRIVE_KEYS = ("perception",)
"""The ``drive.KEY`` grid keys: options of the loop rather than of its parts."""
BARN_START_YAW = 1.57  # BARN's start pose faces +y (run.py: INIT_POSITION yaw 1.57)
BARN_TIME_LIMIT = 100.0  # seconds of simulated time
BARN_GOAL_TOLERANCE = 1.0  # metres: success within 1 m of the goal
BARN_SPEED = 2.0  # m/s: BARN's optimal time is the reference length at 2 m/s (run.py)
BARN_START_MOVE = 0.1  # metres: run.py starts its clock once the robot is this far from start
BARN_ROBOT = "jackal"  # the robot BARN's worlds are driven by unless robot.preset says
DISC = "disc"  # robot.preset: the problem's own disc robot and the default laser
NAV_GOAL_TOLERANCE = 0.25  # Nav2's SimpleGoalChecker default
CROWDNAV_GOAL_TOLERANCE = 0.3  # CrowdNav: the robot's centre within its radius of the goal
FLOOR_TIME_LIMIT = 120.0


@dataclass(frozen=True)
class Protocol:
    """The rules of an episode: who made them, the goal tolerance, BARN's optimal time
    (``nan`` outside BARN: no score)."""

    name: str
    goal_tolerance: float
    t_opt: float = math.nan


def barn_score(reached: bool, time_s: float, t_opt: float) -> float:
    """BARN's score of one trial: ``success * t_opt / clip(t, 2 t_opt, 8 t_opt)``, at most
    0.5 (``nan`` without an optimal time).

    Examples
    --------
    >>> barn_score(True, 60.0, 6.0), barn_score(True, 12.0, 6.0), barn_score(True, 9.0, math.nan)
    (0.125, 0.5, nan)
    """
    if not math.isfinite(t_opt):
        return math.nan
    if not reached:
        return 0.0
    return t_opt / min(max(time_s, 2.0 * t_opt), 8.0 * t_opt)


def controller_label(name: str) -> str:
    """The name of controller ``name`` in tables and figures (its registered label; the
    name itself for one that is not registered, in old records).

    Examples
    --------
    >>> controller_label("dwa"), controller_label("teb")
    ('DWA', 'teb')
    """
    plugin = CONTROLLERS.get(name)
    return plugin.label if plugin is not None else name


@functools.cache
def controller_parameters(name: str) -> tuple[str, ...]:
    """The parameter names of controller ``name`` (the fields of its ``params``)."""
    return tuple(f.name for f in fields(make_controller(name, RobotModel(), 0.05).params))


def _table_fields() -> dict[str, tuple[str, ...]]:
    return {
        "robot": tuple(f.name for f in fields(RobotModel)),
        "laser": tuple(f.name for f in fields(Laser)),
        "planning": tuple(f.name for f in fields(PlanningConfig)),
        "safety": tuple(f.name for f in fields(SafetyParams)),
        "drive": DRIVE_KEYS,
    }


def drive_parameter_names() -> set[str]:
    """Every key ``--grid`` takes for online episodes.

    Examples
    --------
    >>> names = drive_parameter_names()
    >>> "robot.v_max" in names, "eta" in names, "w_obstacle" in names, "etta" in names
    (True, True, True, False)
    """
    names = {p for c in CONTROLLERS for p in controller_parameters(c)}
    names |= {f"{t}.{k}" for t, ks in _table_fields().items() for k in ks}
    return names | {"robot.preset"}


def drive_applies(method: str, key: str) -> bool:
    """Whether grid key ``key`` changes controller ``method``'s episodes.

    Examples
    --------
    >>> drive_applies("dwa", "w_obstacle"), drive_applies("rpp", "w_obstacle")
    (True, False)
    >>> drive_applies("rpp", "robot.v_max")
    True
    """
    table, dot, _ = key.partition(".")
    return bool(dot) and table in TABLES or key in controller_parameters(method)


def split_drive_params(params: Sequence[tuple[str, Any]]) -> dict[str, dict[str, Any]]:
    """``params`` by table: ``controller``, ``robot``, ``laser``, ``planning``.

    Examples
    --------
    >>> split_drive_params((("eta", 4), ("robot.v_max", 1.5)))["robot"]
    {'v_max': 1.5}
    """
    out: dict[str, dict[str, Any]] = {t: {} for t in ("controller", *TABLES)}
    for key, value in params:
        table, dot, name = key.partition(".")
        if dot and table in TABLES:
            out[table][name] = value
        else:
            out["controller"][key] = value
    return out


def _coerce(current: Any, values: Mapping[str, Any]) -> dict[str, Any]:
    """Grid integers where a float field is meant (``v_max=1``) become floats."""
    return {
        k: float(v)
        if isinstance(getattr(current, k, None), float)
        and isinstance(v, int)
        and not isinstance(v, bool)
        else v
        for k, v in values.items()
    }


def _robot(base: RobotModel, values: Mapping[str, Any]) -> RobotModel:
    return replace(base, **_coerce(base, values)) if values else base


def check_drive_params(method: str, params: Sequence[tuple[str, Any]]) -> None:
    """Raise :class:`ParameterError` naming the first value that the controller, the robot,
    the laser or the planner refuses."""
    parts = split_drive_params(params)
    for key, value in parts["drive"].items():
        if key not in DRIVE_KEYS:
            raise ParameterError(f"drive.{key}: unknown (known: {', '.join(DRIVE_KEYS)})")
        if value not in PERCEPTION:
            raise ParameterError(f"drive.perception must be one of {PERCEPTION}, got {value!r}")
    name = parts["robot"].pop("preset", None)
    if name is not None and name != DISC:
        from ..online.presets import preset

        preset(str(name))  # an unknown name is an error naming the known ones
    for table, cls in (
        ("robot", RobotModel),
        ("laser", Laser),
        ("planning", PlanningConfig),
        ("safety", SafetyParams),
    ):
        try:
            cls(**_coerce(cls(), parts[table]))
        except (TypeError, ValueError) as exc:
            text = str(exc)  # the tables' own messages name their keys in full
            raise ParameterError(
                text if text.startswith(f"{table}.") else f"{table}.{text}"
            ) from None
    make_controller(method, _robot(RobotModel(), parts["robot"]), 0.05, parts["controller"])


# --- the online problem of a suite's problem ---------------------------------------------


@functools.lru_cache(maxsize=8)
def _floor_walls(seed: int, radius: float, size: tuple[float, float], furniture: int) -> Any:
    """The walls and doors of a random floor without its furniture: what the robot knows."""
    from ..scenarios.generate import floor_plan

    return floor_plan(seed, size=size, robot_radius=radius, furniture=furniture).world(
        furniture=False
    )


def _facing(start: tuple[float, float], goal: tuple[float, float]) -> tuple[float, float, float]:
    return (start[0], start[1], math.atan2(goal[1] - start[1], goal[0] - start[0]))


def _preset(
    name: Any, disc: RobotModel, robot: Mapping[str, Any], laser: Mapping[str, Any]
) -> tuple[RobotModel, Laser]:
    """The robot and laser of preset ``name`` (``disc``: ``disc`` and the default laser),
    with the grid's ``robot`` and ``laser`` values."""
    if name is None or name == DISC:
        base, sensor = disc, Laser()
    else:
        from ..online.presets import preset

        p = preset(str(name))
        base, sensor = p.robot, p.laser
    return _robot(base, robot), replace(sensor, **_coerce(sensor, laser))


def online_problem(
    problem: Problem, robot: Mapping[str, Any], laser: Mapping[str, Any]
) -> tuple[OnlineScenario, Protocol]:
    """The online scenario of ``problem`` under its protocol (see the module docstring),
    with the grid's ``robot`` and ``laser`` values."""
    kind = problem.source[0]
    robot = dict(robot)
    name = robot.pop("preset", None)
    if kind == "barn":
        from ..online.core_world import GridWorld

        sc = problem.scenario()
        assert isinstance(sc.world, GridWorld)
        t_opt = float(problem.source[5])
        model, sensor = _preset(
            BARN_ROBOT if name is None else name, RobotModel(radius=sc.robot.radius), robot, laser
        )
        online = OnlineScenario(
            problem.name,
            sc.world,
            sc.world,
            (sc.start[0], sc.start[1], BARN_START_YAW),
            sc.goal,
            known="none",
            robot=model,
            laser=sensor,
            time_limit=BARN_TIME_LIMIT,
            description="BARN world: no prior map, 270-degree laser, 1 m, 100 s",
        )
        return online, Protocol("barn", BARN_GOAL_TOLERANCE, t_opt)
    if kind == "dynabarn":
        from ..online.dynabarn import DYNABARN_LENGTH, DYNABARN_ROBOT_RADIUS, dynabarn_scenario

        model, sensor = _preset(
            BARN_ROBOT if name is None else name,
            RobotModel(radius=DYNABARN_ROBOT_RADIUS),
            robot,
            laser,
        )
        db = dynabarn_scenario(problem.source[1], robot=model, delay=problem.source[2])
        db = replace(db, laser=sensor)
        return db, Protocol("dynabarn", BARN_GOAL_TOLERANCE, DYNABARN_LENGTH / BARN_SPEED)
    if kind == "floor":
        _, seed, _, _, radius, size, furniture, people = problem.source
        sc = problem.scenario()
        model, sensor = _preset(name, RobotModel(radius=sc.robot.radius), robot, laser)
        online = OnlineScenario(
            problem.name,
            sc.world,
            _floor_walls(seed, radius, size, furniture),
            _facing(sc.start, sc.goal),
            sc.goal,
            known="map",
            random_people=int(people),
            robot=model,
            laser=sensor,
            time_limit=FLOOR_TIME_LIMIT,
            description=sc.description + f" Walls known, furniture not; {people} random people.",
        )
        return online, Protocol("floor", NAV_GOAL_TOLERANCE)
    if kind == "crowdnav":
        from ..online.crowdnav import crossing_scenario

        _, layout, seed, people, visible, kind_of_robot, fov = problem.source
        case = crossing_scenario(
            layout, seed, people, visible=visible, robot=kind_of_robot, fov=fov
        )
        online = replace(
            case,
            robot=_robot(case.robot, robot),
            laser=replace(case.laser, **_coerce(case.laser, laser)),
        )
        return online, Protocol("crowdnav", CROWDNAV_GOAL_TOLERANCE)
    from ..online.drive import resolve_scenario

    # the grid's robot values replace the scenario's before its start and goal are checked
    changes: Any = _coerce(RobotModel(), robot) or None
    source = problem.source[1] if kind in ("online", "toml") else problem.scenario()
    sensor_base = None
    if name is not None and name != DISC:
        from ..online.presets import preset

        p = preset(str(name))
        changes, sensor_base = _robot(p.robot, robot), p.laser
    online = resolve_scenario(source, changes)
    sensor_base = online.laser if sensor_base is None else sensor_base
    online = replace(online, laser=replace(sensor_base, **_coerce(sensor_base, laser)))
    return online, Protocol("scenario", NAV_GOAL_TOLERANCE)


# --- running one -------------------------------------------------------------------------


def _drive(ep: Any, *, record: bool = False) -> tuple[OnlineScenario, Protocol, DriveResult]:
    parts = split_drive_params(ep.params)
    sc, protocol = online_problem(ep.problem, parts["robot"], parts["laser"])
    planning = PlanningConfig(**_coerce(PlanningConfig(), parts["planning"]))
    res = drive(
        sc,
        ep.method,
        seed=ep.seed,
        params=parts["controller"],
        planning=planning,
        goal_tolerance=protocol.goal_tolerance,
        record=record,
        safety=SafetyParams(**_coerce(SafetyParams(), parts["safety"])),
        perception=parts["drive"].get("perception"),
    )
    return sc, protocol, res


def barn_start_time(time: np.ndarray[Any, Any], pose: np.ndarray[Any, Any]) -> float:
    """When BARN's clock starts: the first time the robot is at least 0.1 m from where it
    started (``run.py`` waits for that before it notes the start time); 0 if it never is.

    Examples
    --------
    >>> t = np.array([0.0, 0.05, 0.1, 0.15])
    >>> p = np.array([[0.0, 0.0, 0.0], [0.04, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0]])
    >>> barn_start_time(t, p), barn_start_time(t, p[:2])
    (0.1, 0.0)
    """
    n = min(len(time), len(pose))
    if n == 0:
        return 0.0
    moved = np.hypot(pose[:n, 0] - pose[0, 0], pose[:n, 1] - pose[0, 1]) >= BARN_START_MOVE
    return float(time[:n][np.argmax(moved)]) if moved.any() else 0.0


def _row(sc: OnlineScenario, protocol: Protocol, res: DriveResult) -> dict[str, Any]:
    m, tr = res.measures, res.trajectory
    end = tr.pose[-1] if len(tr) else np.array([*sc.start])
    steps = max(len(tr) - 1, 0)
    close = discomfort_steps(tr.clearance_moving) if len(tr) else 0
    reached = bool(res)
    t = m.time_s
    if protocol.name == "barn":  # BARN's clock starts once the robot has moved 0.1 m
        t = m.time_s - barn_start_time(tr.time, tr.pose)
    return {
        "status": res.status.value,
        "error": None,
        "collided_with": res.collided_with or None,
        "time_s": t,
        "drive_time_s": m.time_s,
        "score": barn_score(reached, t, protocol.t_opt),
        "t_opt": protocol.t_opt,
        "length_m": m.length_m,
        "final_distance_m": float(math.hypot(end[0] - sc.goal[0], end[1] - sc.goal[1])),
        "min_clearance_static": m.min_clearance_static_m,
        "min_clearance_moving": m.min_clearance_moving_m,
        "discomfort_steps": close,
        "discomfort": close / steps if steps else 0.0,
        "replans": m.replans,
        "steps": steps,
        "mean_abs_accel": m.mean_abs_accel,
        "mean_abs_alpha": m.mean_abs_alpha,
        "people": int(tr.people.shape[1]),
        "known": sc.known,
        "protocol": protocol.name,
        "perception": res.perception,
        # empty (null), not nan, where no one was in view: the records compare equal
        **{
            k: v if math.isfinite(v) else None
            for k, v in (
                ("track_position_error", m.track_position_error_m),
                ("track_velocity_error", m.track_velocity_error_mps),
                ("track_recall", m.track_recall),
                ("track_false", m.track_false_per_step),
            )
        },
        "start_x": sc.start[0],
        "start_y": sc.start[1],
        "start_yaw": sc.start[2],
        "goal_x": sc.goal[0],
        "goal_y": sc.goal[1],
        "robot_radius": sc.robot.radius,
        "robot_circumscribed": sc.robot.circumscribed_radius,
        "footprint": str([list(p) for p in sc.robot.footprint]) if sc.robot.polygon else None,
        "footprint_padding": sc.robot.footprint_padding,
        "v_max": sc.robot.v_max,
        "step_ms_mean": m.step_ms_mean,
        "step_ms_p99": m.step_ms_p99,
        "step_cpu_ms_mean": float(np.mean(tr.step_cpu_ms[:-1])) if len(tr) > 1 else 0.0,
        "step_cpu_ms_p99": m.step_cpu_ms_p99,
        "replan_ms": m.replan_ms_total,
    }


def run_drive_episode(ep: Any) -> dict[str, Any]:
    """Drive one online episode; an exception becomes an ``error`` record naming it."""
    from ..errors import interruption
    from .rows import base_record, error_record

    t0 = time.perf_counter()
    try:
        sc, protocol, res = _drive(ep)
    except IapfError as exc:
        return error_record(ep, str(exc), time.perf_counter() - t0)
    except Exception as exc:  # a bug: record it and go on with the run
        stop = interruption(exc)  # Ctrl-C inside compiled code comes back as a SystemError
        if stop is not None:
            raise stop from None
        return error_record(ep, f"{type(exc).__name__}: {exc}", time.perf_counter() - t0)
    row = base_record(ep)
    row.update(_row(sc, protocol, res))
    row["episode_time"] = time.perf_counter() - t0
    return row


def replay(ep: Any) -> tuple[OnlineScenario, DriveResult]:
    """Drive ``ep`` again with every scan and map recorded (the figures of a failure): a
    drive is a pure function of its episode, so it replays the record bit for bit."""
    sc, _, res = _drive(ep, record=True)
    return sc, res


@functools.cache
def warm_up(method: str) -> None:
    """Load controller ``method``'s compiled kernels once per process (before an
    episode is timed)."""
    from ..online.drive import compile_controllers

    compile_controllers([method], [RobotModel().kind])
