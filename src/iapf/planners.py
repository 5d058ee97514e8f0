"""The planner registry and :func:`plan`, the one entry point of the Python API.

A planner is a function ``(scenario, config, grids) -> Trajectory`` registered with its
config class: adding one is that function and one call of :func:`register_planner` (or an
entry point of the group ``iapf.planners`` in another package: :mod:`iapf.plugins`). Then
:func:`plan`, ``iapf plan --method``, ``iapf bench run --methods``, the experiment workers
(which warm every registered planner), ``iapf compile`` and the figures (label, colour)
take it, and the contract test (tests/test_registries.py) runs it on built-in scenarios.

Examples
--------
>>> sorted(PLANNERS)
['apf', 'astar', 'iapf']
>>> PLANNERS["iapf"].label
'IAPF'
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .checks import require, shown
from .errors import ParameterError
from .field.config import APFConfig, IAPFConfig
from .field.simulate import Trajectory, run_field
from .field.targets import PlanningGrids, grid_route, planning_grids, string_pulled
from .metrics import Metrics, min_clearance, path_length, path_measures
from .plugins import Registry
from .result import PlanResult
from .scenario import Scenario
from .status import Status
from .world.grid import OccupancyGrid
from .world.protocol import World

__all__ = [
    "plan",
    "PLANNERS",
    "Planner",
    "default_config",
    "default_methods",
    "register_planner",
    "unregister_planner",
    "shortest_length",
]

Vec = NDArray[np.float64]


@dataclass(frozen=True)
class Planner:
    """A registered method: its config class and the function that runs it.

    Attributes
    ----------
    name, label, description : str
        The name of ``--method``; the name in tables and figures; one line for ``--help``.
    config_type : type
        Its config class (:class:`~iapf.field.config.APFConfig` or a subclass).
    run : callable
        ``(scenario, config, grids) -> Trajectory``.
    parameters : tuple of str, optional
        The config fields it uses (None: all of them).
    robot_parameters : tuple of str
        The fields of the robot (:class:`~iapf.field.config.Robot`) it uses.
    grid_path : bool
        Its path steps from cell to cell, not in robot steps, and has no forces (figures,
        animations).
    color : str, optional
        Its colour in figures (None: one derived from the name, the same in every figure).
    by_default : bool
        One of the methods ``iapf bench run`` takes without ``--methods``.
    """

    name: str
    label: str
    config_type: type[APFConfig]
    run: Callable[..., Trajectory]
    description: str
    parameters: tuple[str, ...] | None = None
    grid_path: bool = False
    robot_parameters: tuple[str, ...] = ("radius", "step")
    color: str | None = None
    by_default: bool = True

    def uses(self, name: str) -> bool:
        """Whether the parameter ``name`` can change this method's result."""
        if self.parameters is not None:
            return name in self.parameters
        return name in self.config_type.field_names()


def _run_apf(sc: Scenario, cfg: APFConfig, grids: PlanningGrids | None = None) -> Trajectory:
    return run_field(sc.world, np.array(sc.start), np.array(sc.goal), sc.robot, cfg)


def _run_iapf(sc: Scenario, cfg: IAPFConfig, grids: PlanningGrids | None = None) -> Trajectory:
    if grids is None and cfg.targets != "none":
        grids = planning_grids(sc.world, sc.robot.radius, cfg)
    return run_field(sc.world, np.array(sc.start), np.array(sc.goal), sc.robot, cfg, grids)


def _run_astar(sc: Scenario, cfg: IAPFConfig, grids: PlanningGrids | None = None) -> Trajectory:
    start, goal = np.array(sc.start), np.array(sc.goal)
    if grids is None:
        grids = planning_grids(sc.world, sc.robot.radius, cfg)
    route, grid, _ = grid_route(sc.world, grids, start, goal, cfg)
    if not route:
        return Trajectory(
            Status.NO_PATH, start[None], np.empty((0, 2)), 0, (), None, np.empty((0, 2))
        )
    pts = grid.rc_to_xy(route.cells)
    path = np.vstack([start, pts[1:-1], goal]) if len(pts) > 1 else np.vstack([start, goal])
    return Trajectory(Status.REACHED, path, np.empty((0, 2)), 0, (), pts, np.empty((0, 2)))


_PLANNERS: Registry[Planner] = Registry("iapf.planners", "planner")
PLANNERS: Mapping[str, Planner] = _PLANNERS
"""The registered planners by name, in the order of registration (read-only: add one with
:func:`register_planner`, or from another package with an ``iapf.planners`` entry point)."""


def register_planner(planner: Planner) -> Planner:
    """Make ``planner`` a method of :func:`plan`, the command line and the experiments.

    Examples
    --------
    >>> register_planner(PLANNERS["apf"]) is PLANNERS["apf"]
    True
    """
    if not isinstance(planner, Planner):
        raise ParameterError(f"register_planner takes a Planner, got {type(planner).__name__}")
    _PLANNERS.add(planner.name, planner)
    return planner


def unregister_planner(name: str) -> None:
    """Remove the planner ``name`` (for tests that register one of their own)."""
    _PLANNERS.remove(name)


def default_methods() -> tuple[str, ...]:
    """The methods ``iapf bench run`` takes without ``--methods``.

    Examples
    --------
    >>> default_methods()
    ('apf', 'iapf')
    """
    return tuple(name for name, p in PLANNERS.items() if p.by_default)


_PLANNERS.accepts = lambda obj: isinstance(obj, Planner)
_PLANNERS.register = register_planner


register_planner(
    Planner(
        "apf",
        "Classic APF",
        APFConfig,
        _run_apf,
        "classic artificial potential field (Khatib)",
        color="#d62728",
    )
)
register_planner(
    Planner(
        "iapf",
        "IAPF",
        IAPFConfig,
        _run_iapf,
        "improved APF with A* intermediate targets",
        color="#1f5fb4",
    )
)
register_planner(
    Planner(
        "astar",
        "A*",
        IAPFConfig,
        _run_astar,
        "A* alone on the inflated grid",
        ("grid_resolution", "clearance_margin", "heuristic", "global_planner"),
        grid_path=True,
        robot_parameters=("radius",),
        color="#6a3d9a",
        by_default=False,
    )
)


_PLAIN = (bool, int, float, str, type(None))
_CONFIGS: dict[tuple[Planner, tuple[tuple[str, type, str], ...]], APFConfig] = {}
CONFIGS_KEPT = 64
"""Configs :func:`default_config` keeps, by planner and overrides: a plan builds its config
from the scenario's overrides every time, and checking every field cost a tenth of a small
floor's plan. Configs are immutable, so one serves every plan that asks for it."""


def default_config(method: str, overrides: dict[str, Any] | None = None) -> APFConfig:
    """The method's config with ``overrides`` applied (unknown keys are errors)."""
    if method not in PLANNERS:
        raise ParameterError(f"method must be one of {tuple(PLANNERS)}, got {method!r}")
    planner = PLANNERS[method]
    items = tuple((overrides or {}).items())
    if not all(type(v) in _PLAIN for _, v in items):
        return _build_config(planner, overrides)
    # the type and the repr tell 1 from True and from 1.0, and 0.0 from -0.0
    key = (planner, tuple((k, type(v), repr(v)) for k, v in items))
    cfg = _CONFIGS.get(key)
    if cfg is None:
        cfg = _build_config(planner, overrides)
        if len(_CONFIGS) >= CONFIGS_KEPT:
            _CONFIGS.clear()
        _CONFIGS[key] = cfg
    return cfg


def _build_config(planner: Planner, overrides: dict[str, Any] | None) -> APFConfig:
    cfg = planner.config_type()
    if not overrides:
        return cfg
    ignored = _iapf_only_keys(planner)
    if ignored is not None:
        # scenario files may carry iapf keys that this method's config lacks (the classic
        # method has no targets); it ignores those, but their values must be valid all the
        # same (global_planner = "bogus" is an error)
        IAPFConfig().with_overrides(overrides)
        overrides = {k: v for k, v in overrides.items() if k not in ignored}
    return cfg.with_overrides(overrides)


@functools.cache
def _iapf_only_keys(planner: Planner) -> frozenset[str] | None:
    """The keys of :class:`IAPFConfig` that the planner's config lacks, when its keys are a
    part of IAPFConfig's (the classic config); None otherwise."""
    own, full = set(planner.config_type.field_names()), set(IAPFConfig.field_names())
    return frozenset(full - own) if own < full else None


@functools.lru_cache(maxsize=16)
def _shortest_config(resolution: float) -> IAPFConfig:
    """The config of :func:`shortest_length`'s search (built and checked once a resolution)."""
    return IAPFConfig(
        grid_resolution=resolution, clearance_margin=0.0, global_planner="astar", heuristic="octile"
    )


def shortest_length(
    world: World,
    start: Vec,
    goal: Vec,
    radius: float,
    resolution: float,
    tight: OccupancyGrid | None = None,
) -> float:
    """Length of a near-shortest collision-free path: A* on the radius-inflated grid
    (``tight`` when given), then string-pulled by exact line of sight. ``inf`` when there
    is none."""
    # any optimal search gives the same length; A* (octile) rather than JPS so that a plain
    # `iapf plan` never compiles the JPS kernels (about 15 s of a cold start)
    cfg = _shortest_config(resolution)
    if tight is None:
        tight = planning_grids(world, radius, cfg).tight
    grids = PlanningGrids(tight, tight, radius, 0.0)
    route, grid, _ = grid_route(world, grids, start, goal, cfg)
    if not route:
        return float("inf")
    return path_length(string_pulled(world, grid, route, start, goal, radius + 1e-9))


def plan(
    scenario: Scenario,
    method: str = "iapf",
    *,
    config: APFConfig | None = None,
    **overrides: Any,
) -> PlanResult:
    """Plan on ``scenario`` with ``method``, a name of :data:`PLANNERS`.

    The config is the method's default, then the scenario's ``planner`` overrides, then
    ``overrides`` (or ``config`` as given, with ``overrides`` on top).

    Examples
    --------
    >>> from iapf.scenarios.builtin import builtin
    >>> res = plan(builtin("u-trap"), "iapf")
    >>> res.status, res.metrics.min_clearance > 0
    (<Status.REACHED: 'reached'>, True)
    >>> plan(builtin("u-trap"), "apf").status
    <Status.TRAPPED: 'trapped'>
    """
    require("scenario", scenario, Scenario, "a Scenario (iapf.load_scenario or iapf.Scenario)")
    if not isinstance(method, str) or method not in PLANNERS:
        raise ParameterError(f"method must be one of {tuple(PLANNERS)}, got {shown(method)}")
    planner = PLANNERS[method]
    if config is None:
        config = default_config(method, dict(scenario.planner))
    elif not isinstance(config, planner.config_type):
        raise ParameterError(
            f"method {method!r} takes a {planner.config_type.__name__}, got {type(config).__name__}"
        )
    if overrides:
        config = config.with_overrides(overrides)
    start, goal = np.array(scenario.start), np.array(scenario.goal)
    radius = scenario.robot.radius
    _check_step_moves(scenario)
    resolution = config.grid_resolution if isinstance(config, IAPFConfig) else 0.1
    _check_grid_resolution(scenario.world, resolution)
    status = None
    shortest = float("inf")
    grids = None
    if scenario.world.clearance(start) <= radius:
        status = Status.INVALID_START
    elif scenario.world.clearance(goal) <= radius:
        status = Status.INVALID_GOAL
    else:
        # checked before planning, for every method: is the goal reachable at all? (on the
        # radius-inflated grid that the planner falls back to, rasterised once for both)
        if isinstance(config, IAPFConfig):
            grids = planning_grids(scenario.world, radius, config)
        tight = grids.tight if grids is not None else None
        shortest = shortest_length(scenario.world, start, goal, radius, resolution, tight)
        if not np.isfinite(shortest):
            status = Status.NO_PATH
    t0 = time.perf_counter()
    if status is not None:
        empty = np.empty((0, 2))
        traj = Trajectory(status, start[None], empty, 0, (), None, empty)
    else:
        traj = planner.run(scenario, config, grids)
    elapsed = time.perf_counter() - t0
    return PlanResult(
        status=traj.status,
        method=method,
        path=traj.path,
        targets=traj.targets,
        trap_events=traj.trap_events,
        metrics=_measure(scenario, traj, shortest, elapsed),
        config=config,
        reference_path=traj.reference_path,
        forces=traj.forces,
        target_index=traj.target_index,
        attraction=traj.attraction,
    )


def _measure(sc: Scenario, traj: Trajectory, shortest: float, elapsed: float) -> Metrics:
    path = traj.path
    radius = sc.robot.radius
    length, s_sum, s_max, wiggles = path_measures(path)
    return Metrics(
        steps=len(path) - 1,
        path_length=length,
        shortest_length=shortest,
        length_ratio=length / shortest if np.isfinite(shortest) and shortest > 0 else float("nan"),
        smoothness_sum=s_sum,
        smoothness_max=s_max,
        jitter=wiggles,
        min_clearance=min_clearance(sc.world, path, radius),
        trap_count=len(traj.trap_events),
        targets_used=traj.targets_reached + (1 if traj.status is Status.REACHED else 0),
        planning_time=elapsed,
    )


def _check_grid_resolution(world: World, resolution: float) -> None:
    """The planning grids of a shape world fit the cell limit: checked before any is made."""
    from . import limits
    from .errors import MapError
    from .world.shapes import ShapeWorld

    if isinstance(world, ShapeWorld):
        w, h = world.size
        try:
            limits.check_grid_size(w, h, resolution, f"grid_resolution {resolution:g}")
        except MapError as exc:
            raise ParameterError(f"{exc}; use a coarser grid_resolution") from None


STEP_PRECISION = 1e-12
"""A step must exceed this fraction of the map's farthest coordinate: the rounding of a
position there is about 2e-16 of it, so every step then moves the robot."""


def _check_step_moves(scenario: Scenario) -> None:
    """Refuse a step too short to change the robot's coordinates on this map (a map far from
    the origin, UTM coordinates say): every step would be a zero move."""
    reach = max(1.0, *(abs(v) for v in scenario.world.bounds))
    if scenario.robot.step < STEP_PRECISION * reach:
        raise ParameterError(
            f"step {scenario.robot.step:g} m is too short to move a robot on a map that reaches "
            f"{reach:g} m from the origin: at least {STEP_PRECISION * reach:g} m"
        )
