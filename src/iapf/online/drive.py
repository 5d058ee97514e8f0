"""``drive``: a robot driven closed loop through an online scenario.

Each control step: the truth senses (:func:`~iapf.online.sim.sense`), the robot's side
decides (:class:`~iapf.online.navigator.Navigator`, timed), the truth moves
(:func:`~iapf.online.sim.step`). The run ends when the goal is reached, the robot touches
something (static or moving), the time limit passes, the robot is stuck or has no path.

The robot's side sees people only as tracks: its laser tracker's
(:class:`~iapf.online.tracking.PeopleTracker`, perception ``laser``, the default), or,
for reference only, the true people handed over by this loop (perception ``oracle``:
their positions, velocities and radii, with zero covariance, as CrowdNav hands them to
its robot). Each step the tracks are scored against the people in view
(:mod:`iapf.online.track_quality`).
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .belief import BeliefMap
from .controllers import CONTROLLERS, GoalChecker, ProgressChecker, make_controller
from .core_world import GridWorld, ParameterError, Scenario, ShapeWorld, World
from .laser import Laser
from .messages import Tracks, Twist
from .navigator import Navigator
from .pedestrians import Crowd, Pedestrian, check_substep, random_pedestrians
from .planning import PlanningConfig
from .ranges import DRIVE_RANGES, MAX_RECORD_BYTES, MAX_STEPS, check_value
from .result import DriveEvent, DriveResult, DriveStatus, DriveTrajectory, MapHistory, measure
from .robot import RobotModel, RobotOverride
from .safety import SafetyLayer, SafetyParams
from .scenarios import KNOWN, PERCEPTION, OnlineScenario
from .sim import SimState, Truth, initial_state, sense, step
from .sources import resolve_scenario
from .track_quality import TrackTally, people_in_view

__all__ = [
    "drive",
    "resolve_scenario",
    "belief_geometry",
    "compile_controllers",
    "oracle_tracks",
    "BELIEF_RESOLUTION",
    "record_bytes",
    "oracle_tracks",
]

Vec = NDArray[np.float64]
BELIEF_RESOLUTION = 0.1
"""Cell side of the robot's map over a shape world, metres (a grid world's own otherwise)."""


CLEAR_RANGE = 4.0  # metres the beams clear in a still world (the belief map's default)
MOVING_MARK_RANGE = 8.0
"""Metres within which hits mark among moving obstacles: further, neighbouring beams lie
more than a cell apart and could not clear a mark left between them."""


def _prior(world: World, res: float) -> Any:
    if isinstance(world, GridWorld):
        return world.grid
    return world.occupancy(res, 0.0)


def belief_geometry(sc: OnlineScenario) -> tuple[float, tuple[float, float]]:
    """Resolution and origin of the robot's map for ``sc``."""
    res = sc.truth.grid.resolution if isinstance(sc.truth, GridWorld) else BELIEF_RESOLUTION
    grid = _prior(sc.known_map, res)
    return grid.resolution, grid.origin


def _belief(sc: OnlineScenario, known: str, laser: Laser) -> BeliefMap:
    res = sc.truth.grid.resolution if isinstance(sc.truth, GridWorld) else BELIEF_RESOLUTION
    grid = _prior(sc.known_map, res)
    prior = grid if known == "map" else None
    # among moving obstacles the beams clear as far as the laser reads: a mark a person or
    # cylinder left beyond the default 4 m would stay behind it, and such trails close
    # every way (Nav2's advice: the raytrace range at least the obstacle range)
    moving = bool(sc.people) or bool(sc.random_people)
    clear = max(CLEAR_RANGE, laser.range_max) if moving else CLEAR_RANGE
    mark = MOVING_MARK_RANGE if moving else math.inf
    # five standard deviations: a range is that far off once in 1.7 million readings
    return BeliefMap(
        grid.shape, grid.resolution, grid.origin, prior, mark_range=mark, clear_range=clear,
        range_error=5 * laser.noise,
    )  # fmt: skip


def _people(sc: OnlineScenario, pedestrians: int | None, seed: int) -> Crowd:
    extra = sc.random_people if pedestrians is None else pedestrians
    people = list(sc.people if pedestrians is None else ())
    if extra:
        away = [sc.start[:2], sc.goal]
        people += random_pedestrians(sc.truth.arrays, sc.truth.bounds, int(extra), seed, away)
    return Crowd(tuple(people))


class _Recorder:
    """Rows of the trajectory as the run goes (the scans in an array made for all the
    steps, the robot's maps as changes: :class:`~iapf.online.result.MapHistory`)."""

    def __init__(self, record: bool, map_every: int, steps: int = 0, beams: int = 0) -> None:
        self.rows: dict[str, list[Any]] = {
            k: []
            for k in (
                "time",
                "pose",
                "velocity",
                "command",
                "step_ms",
                "step_cpu_ms",
                "target",
                "people",
                "people_velocity",
                "clearance_static",
                "clearance_moving",
            )
        }
        self.record, self.map_every = record, map_every
        self.scans = np.empty((steps + 1, beams) if record else (0, 0))
        self.maps: MapHistory | None = None
        self.tracks: list[Tracks] = []

    def add(
        self,
        state: Any,
        cmd: Twist,
        ms: tuple[float, float],
        target: Vec | None,
        after: Any,
        scan: Any,
        belief: BeliefMap,
        tracks: Tracks,
    ) -> None:
        r = self.rows
        r["time"].append(state.time)
        r["pose"].append(state.pose)
        r["velocity"].append(state.velocity)
        r["command"].append(cmd.as_array())
        r["step_ms"].append(ms[0])
        r["step_cpu_ms"].append(ms[1])
        r["target"].append(target if target is not None else np.full(2, np.nan))
        r["people"].append(state.people_pos)
        r["people_velocity"].append(state.people_vel)
        r["clearance_static"].append(after.clearance_static)
        r["clearance_moving"].append(after.clearance_moving)
        if self.record:
            self.scans[len(r["time"]) - 1] = scan.ranges
            self.tracks.append(tracks)
            if (len(r["time"]) - 1) % self.map_every == 0:
                if self.maps is None:
                    self.maps = MapHistory(belief.cells)
                else:
                    self.maps.append(belief.cells)

    def trajectory(self, crowd: Crowd, laser: Laser) -> DriveTrajectory:
        r = self.rows
        n, p = len(r["time"]), len(crowd)

        def arr(key: str, shape: tuple[int, ...]) -> Vec:
            return np.array(r[key], dtype=np.float64).reshape(shape)

        return DriveTrajectory(
            arr("time", (n,)),
            arr("pose", (n, 3)),
            arr("velocity", (n, 3)),
            arr("command", (n, 3)),
            arr("step_ms", (n,)),
            arr("step_cpu_ms", (n,)),
            arr("target", (n, 2)),
            arr("people", (n, p, 2)),
            arr("people_velocity", (n, p, 2)),
            crowd.radius.copy(),
            arr("clearance_static", (n,)),
            arr("clearance_moving", (n,)),
            self.scans[:n] if self.record else None,
            laser.angles() if self.record else None,
            self.maps if self.record else None,
            self.map_every if self.record else 0,
            (laser.range_min, laser.range_max),
            tuple(self.tracks) if self.record and self.tracks else None,
        )


def oracle_tracks(state: SimState, crowd: Crowd) -> Tracks:
    """The true people at ``state`` as tracks (the ``oracle`` perception): id ``k`` for
    person ``k``, their true positions, velocities and radii, zero covariance.

    Examples
    --------
    >>> from iapf.world.shapes import ShapeWorld
    >>> crowd = Crowd((Pedestrian("loop", (1.0, 1.0), waypoints=((3.0, 1.0),)),))
    >>> t = oracle_tracks(initial_state(Truth(ShapeWorld((4.0, 2.0)), crowd), (0.5, 0.5, 0)),
    ...                   crowd)
    >>> t.ids.tolist(), t.position.tolist(), t.radius.tolist(), float(abs(t.covariance).max())
    ([0], [[1.0, 1.0]], [0.25], 0.0)
    """
    n = len(crowd)
    return Tracks(
        np.arange(n, dtype=np.int64),
        state.people_pos,
        state.people_vel,
        np.zeros((n, 4, 4)),
        crowd.radius,
        time=state.time,
    )


def record_bytes(
    steps: int, beams: int, shape: tuple[int, int], resolution: float, reach: float, every: int
) -> int:
    """Bytes at most that a recorded drive keeps: every scan (``steps + 1`` of ``beams``
    ranges, 8 bytes each) and the robot's map every ``every`` steps as changes
    (:class:`~iapf.online.result.MapHistory`). Between two maps a scan marks at most its
    beams and clears only cells within ``reach`` metres of where the robot was at the
    first of them (the clearing range plus the way it can drive in ``every`` steps); the
    clear-map recovery undoes at most what scans did, so twice those cells bound the
    changes.

    Examples
    --------
    >>> record_bytes(100, 10, (50, 50), 0.1, 1.0, 10)  # 101 scans, 11 maps of 2,500 cells
    75980
    """
    side = 2 * reach / resolution + 3  # a square of cells holding the disc of ``reach``
    changes = 2 * (min(side * side, shape[0] * shape[1]) + every * beams)
    snapshots = -(-(steps + 1) // every)
    cells = shape[0] * shape[1]
    return 8 * (steps + 1) * beams + MapHistory.bound(cells, snapshots, int(changes))


def _check_record(steps: int, beams: int, belief: BeliefMap, every: int, step: float) -> None:
    reach = belief.clear_range + every * step
    need = record_bytes(steps, beams, belief.cells.shape, belief.resolution, reach, every)
    if need > MAX_RECORD_BYTES:
        rows, cols = belief.cells.shape
        raise ParameterError(
            f"a recorded drive (animation, bag) keeps every scan and the robot's map: "
            f"{steps} steps * {beams} beams and a map of {rows} x {cols} cells every {every} "
            f"steps take up to {need / 2**20:.0f} MiB, over the limit of "
            f"{MAX_RECORD_BYTES / 2**20:.0f} MiB: lower drive.time_limit, drive.rate or "
            "laser.beams"
        )


def compile_controllers(
    controllers: Sequence[str] | None = None, kinds: Sequence[str] | None = None
) -> None:
    """Compile (or load from the cache) the kernels of ``controllers`` (default: every
    registered one) for the robot ``kinds`` (default: both), with the laser's, the people's
    and the simulator's: short drives of each in a small room, with a person and without,
    with a disc and a polygon footprint (``iapf compile``; the experiment workers, before
    they time an episode).

    :func:`drive` never does this itself: the first drive of a process loads the kernels
    in its first control steps, which its ``step_ms`` then shows.

    >>> compile_controllers(["iapf"], ["unicycle"])
    """
    from .robot import KINDS

    room = ShapeWorld((4.0, 3.0), rectangles=[(2.5, 0.0, 3.0, 1.2)])
    people = (Pedestrian("social", (3.5, 2.5), waypoints=((0.5, 2.5),)),)
    box = ((0.25, 0.2), (-0.25, 0.2), (-0.25, -0.2), (0.25, -0.2))  # a polygon footprint
    for kind in KINDS if kinds is None else kinds:
        for name in CONTROLLERS if controllers is None else controllers:
            for crowd, footprint in ((people, ()), ((), ()), (people, box), ((), box)):
                tiny = OnlineScenario(
                    "warm-up",
                    room,
                    room,
                    (0.5, 0.5, 0.0),
                    (3.5, 0.5),
                    people=crowd,
                    robot=RobotModel(kind=kind, footprint=footprint),
                )
                # a second with the person: the tracker confirms them, and the controller's
                # kernels for people compile too; no one: the simulator's step without the
                # people's; a polygon: its certified sweep
                drive(tiny, name, time_limit=1.0 if crowd else 0.2, record=True)


def _safety(safety: SafetyParams | Mapping[str, Any] | bool | None) -> SafetyParams:
    """The safety layer's settings from ``drive``'s argument: None or True (the defaults),
    False (off), a mapping of some of its fields, or the settings themselves."""
    if safety is None or safety is True:
        return SafetyParams()
    if safety is False:
        return SafetyParams(enabled=False)
    if isinstance(safety, SafetyParams):
        return safety
    if isinstance(safety, Mapping):
        from .controllers.base import configure

        return configure(SafetyParams(), safety, "safety")
    raise ParameterError(
        f"drive: safety must be True, False, a mapping or SafetyParams, got {safety!r}"[:200]
    )


def _check_types(
    laser: object, planning: object, params: object, record: object, controller: object
) -> None:
    """Refuse an argument of the wrong type by name (not an AttributeError deep inside)."""
    for name, value, cls in (("laser", laser, Laser), ("planning", planning, PlanningConfig)):
        if value is not None and not isinstance(value, cls):
            raise ParameterError(
                f"drive: {name} must be a {cls.__name__} or None, got "
                f"{type(value).__name__} {value!r}"[:200]
            )
    if params is not None and not isinstance(params, Mapping):
        raise ParameterError(
            f"drive: params must be a mapping of parameter names to values, got "
            f"{type(params).__name__} {params!r}"[:200]
        )
    if not isinstance(record, bool | np.bool_):
        raise ParameterError(f"drive: record must be True or False, got {record!r}"[:200])
    if not isinstance(controller, str):
        raise ParameterError(
            f"controller must be one of {tuple(CONTROLLERS)}, got {controller!r}"[:200]
        )


def drive(
    scenario: OnlineScenario | Scenario | str | Path,
    controller: str = "iapf",
    *,
    known: str | None = None,
    pedestrians: int | None = None,
    seed: int = 0,
    robot: RobotOverride = None,
    laser: Laser | None = None,
    params: Mapping[str, Any] | None = None,
    planning: PlanningConfig | None = None,
    goal_tolerance: float = 0.25,
    time_limit: float | None = None,
    rate: float = 20.0,
    record: bool = False,
    map_every: int = 10,
    safety: SafetyParams | Mapping[str, Any] | bool | None = None,
    perception: str | None = None,
) -> DriveResult:
    """Drive a simulated robot through ``scenario`` with ``controller``.

    Parameters
    ----------
    scenario : OnlineScenario, Scenario, str or Path
        An online scenario, a built-in one's name (``indoor-box``, ``indoor-door``,
        ``corridor-people``, ``lab-crowd``), an offline scenario or a built-in offline
        one's name (``u-trap``, ``indoor``, ...), or a TOML file.
    controller : str
        A registered controller (:data:`~iapf.online.controllers.CONTROLLERS`).
    known : {"map", "none"}, optional
        What the robot knows at the start (default: the scenario's).
    pedestrians : int, optional
        Replace the scenario's people with this many seeded random social pedestrians.
    seed : int
        Seeds the laser noise and random pedestrians: a run replays bit for bit.
    robot : RobotModel or mapping, optional
        Replaces the scenario's robot (a mapping: some of its fields, ``{"radius": 0.2}``);
        the start and goal are checked against this robot. Without it the scenario's
        robot drives (an offline scenario's radius), else the default
        :class:`RobotModel`; ``DriveResult.robot_radius`` says which radius drove.
    laser : Laser, optional
        Replaces the scenario's laser.
    params : mapping, optional
        Overrides of the controller's parameters (unknown names are errors).
    planning : PlanningConfig, optional
    goal_tolerance : float
        The goal checker's xy tolerance, metres.
    time_limit : float, optional
        Seconds (default: the scenario's).
    rate : float
        Control rate, Hz.
    record : bool
        Keep every scan and the robot's map every ``map_every`` steps (for figures, bags).
    map_every : int
        In [1, 100000]. Numbers may be numpy scalars; an argument of the wrong type is an
        :class:`~iapf.errors.ParameterError` naming it.
    safety : SafetyParams, mapping or bool, optional
        The safety layer after the controller (:mod:`iapf.online.safety`): on with its
        defaults (None, True), off (False), or these settings.
    perception : {"laser", "oracle"}, optional
        How the controller learns of the people (default: the scenario's, ``laser``): the
        robot's laser tracker, or the true people (for reference only; see above).

    Examples
    --------
    >>> from iapf.world.shapes import ShapeWorld
    >>> sc = OnlineScenario("room", ShapeWorld((6.0, 4.0)), ShapeWorld((6.0, 4.0)),
    ...                     (1.0, 2.0, 0.0), (5.0, 2.0))
    >>> res = drive(sc, "iapf")
    >>> bool(res), res.status.value, res.measures.time_s < 8.0
    (True, 'reached', True)
    """
    _check_types(laser, planning, params, record, controller)
    map_every = int(check_value("map_every", map_every, DRIVE_RANGES["map_every"], "drive."))
    sc = resolve_scenario(scenario, robot)  # the start and goal checked for this robot
    known = sc.known if known is None else known
    if known not in KNOWN:
        raise ParameterError(f"known must be one of {KNOWN}, got {known!r}")
    perception = sc.perception if perception is None else perception
    if perception not in PERCEPTION:
        raise ParameterError(f"perception must be one of {PERCEPTION}, got {perception!r}"[:200])
    seed = int(check_value("seed", seed, DRIVE_RANGES["seed"]))
    if pedestrians is not None:
        pedestrians = int(check_value("pedestrians", pedestrians, DRIVE_RANGES["pedestrians"]))
    rate = check_value("rate", rate, DRIVE_RANGES["rate"], "drive.")
    goal_tolerance = check_value(
        "goal_tolerance", goal_tolerance, DRIVE_RANGES["goal_tolerance"], "drive."
    )
    limit = sc.time_limit if time_limit is None else time_limit
    limit = check_value("time_limit", limit, DRIVE_RANGES["time_limit"], "drive.")
    steps = int(math.ceil(limit * rate))
    if steps > MAX_STEPS:
        raise ParameterError(
            f"drive.time_limit * drive.rate must be <= {MAX_STEPS} control steps, "
            f"got {limit:g} s * {rate:g} Hz = {steps}"
        )
    laser = sc.laser if laser is None else laser
    beams = laser.beams
    model = sc.robot
    belief = _belief(sc, known, laser)
    if record:
        _check_record(steps, beams, belief, map_every, model.v_max / rate)
    ctrl = make_controller(controller, model, 1.0 / rate, params)  # refuses before the work
    settings = _safety(safety)
    layer = SafetyLayer(model, 1.0 / rate, settings) if settings.enabled else None
    crowd = _people(sc, pedestrians, seed)
    truth = Truth(sc.truth, crowd, model, laser, rate, seed=seed)
    check_substep(crowd, truth.dt, truth.substeps)
    nav = Navigator(
        belief,
        ctrl,
        sc.goal,
        model.radius,
        planning or PlanningConfig(),
        GoalChecker(goal_tolerance),
        ProgressChecker(),
        layer,
        outer=model.circumscribed_radius if model.polygon else None,
    )
    state = initial_state(truth, sc.start)
    rec = _Recorder(bool(record), map_every, steps, beams)
    tally = TrackTally()
    oracle = perception == "oracle"
    status, hit = DriveStatus.TIMEOUT, ""
    for _ in range(steps):
        scan = sense(truth, state)
        given = oracle_tracks(state, crowd) if oracle else None  # the truth, handed over
        t0, c0 = _time.perf_counter(), _time.thread_time()
        cmd, end = nav.tick(state.pose, Twist(*state.velocity), scan, state.time, given)
        ms = ((_time.perf_counter() - t0) * 1e3, (_time.thread_time() - c0) * 1e3)
        if len(crowd):
            seen = people_in_view(scan, state.pose, state.people_pos, crowd.radius)
            tally.add(nav.tracks, state.people_pos, state.people_vel, seen)
        if end is not None:
            status = end
            break
        after = step(truth, state, cmd.twist)
        rec.add(state, cmd.twist, ms, ctrl.target, after, scan, nav.belief, nav.tracks)
        state = after
        if state.contact:
            status, hit = DriveStatus.COLLIDED, state.contact
            break
    events = nav.events + [DriveEvent(state.time, status.value, "", 0.0, hit)]
    rec.add(
        state,
        Twist(),
        (0.0, 0.0),
        None,
        state,
        sense(truth, state),
        nav.belief,
        nav.tracks,
    )
    tr = rec.trajectory(crowd, truth.laser)
    return DriveResult(
        status,
        hit,
        sc.name,
        ctrl.name,
        sc.goal,
        tr,
        tuple(events),
        tuple(nav.plans),
        replace(measure(tr, state.time, nav.replans, nav.plan_ms), **asdict(tally.quality())),
        model.radius,
        perception,
    )
