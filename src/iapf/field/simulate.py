"""Stepping a robot through a potential field: fixed steps, collisions, traps, targets.

One loop serves both methods: the classic APF (attraction to the goal, Khatib
repulsion, stop when trapped) and the improved APF (eq. 1-3, tangential redirection with
side memory, intermediate targets, a new A* search when trapped).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .. import limits
from ..status import Status
from ..world.protocol import World
from .chain import chain_lengths
from .config import APFConfig, IAPFConfig, Robot
from .forces import SIDE, SIDE_COLUMNS
from .targets import PlanningGrids, astar_targets
from .walk import (
    CHECK_FROM,
    COLLIDED,
    FORCES_LEN,
    LIMIT,
    MAX_STEPS,
    PATH_LEN,
    REACHED,
    STATE_SLOTS,
    STEP,
    TARGET_BASE,
    TARGETS_REACHED,
    TRAPPED,
    VERTEX,
    Motion,
    force_once,
    walk,
)

__all__ = ["Trajectory", "TrapEvent", "run_field", "resultant_force", "FieldState"]

Vec = NDArray[np.float64]


@dataclass(frozen=True)
class TrapEvent:
    """A local minimum detected at ``iteration`` with the robot at ``xy``.

    Examples
    --------
    >>> TrapEvent(42, (3.0, 4.5))
    TrapEvent(iteration=42, xy=(3.0, 4.5))
    """

    iteration: int
    xy: tuple[float, float]


class FieldState:
    """What the improved field remembers between steps: the tangent side per obstacle.

    ``sides[id, 0]`` is +1, -1 or 0, with the nearest point and the robot position when it
    was set; ``memory[0]`` counts the obstacles with a side and ``memory[1:]`` lists them
    (see :func:`iapf.field.forces.resultant`).
    """

    def __init__(self, obstacles: int) -> None:
        self.sides = np.zeros((max(obstacles, 1), SIDE_COLUMNS))
        self.memory = np.zeros(max(obstacles, 1) + 1, dtype=np.int64)

    def clear(self) -> None:
        """Forget every side (the target changed)."""
        self.sides[self.memory[1 : 1 + self.memory[0]], SIDE] = 0.0
        self.memory[0] = 0


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Raw outcome of :func:`run_field`, before measures are computed."""

    status: Status
    path: Vec  # (N, 2) positions, start first
    targets: Vec  # (K, 2) every target point the run set, in order
    targets_reached: int
    trap_events: tuple[TrapEvent, ...]
    reference_path: Vec | None  # (M, 2) first A* path in metres, when targets were used
    forces: Vec  # (N - 1, 2) resultant force at each step
    target_index: NDArray[np.int64] | None = None  # (N - 1,) into targets; -1: the goal
    attraction: Vec | None = None  # (N - 1, 2) the point each step was attracted to


def motion(cfg: APFConfig, robot: Robot) -> Motion:
    """The run parameters of ``cfg`` and ``robot`` as the compiled kernels take them."""
    interval, trap_radius = cfg.trap_test(robot.step)
    imp = cfg if isinstance(cfg, IAPFConfig) else None
    return Motion(
        imp is not None,
        cfg.xi,
        cfg.eta,
        cfg.rho0,
        imp.n if imp else 0.0,
        robot.radius,
        imp is not None and imp.rho_g_reference == "goal",
        robot.step,
        cfg.tolerance(robot.step),
        imp.lookahead if imp else 0.0,
        imp is not None and imp.settle_lateral,
        interval,
        trap_radius,
        imp is not None and imp.safe_steps,
        min(max(1, math.ceil(robot.step / imp.substep - 1e-9)), limits.MAX_SUBSTEPS) if imp else 1,
        imp.redirect_ramp if imp else 0.0,
    )


def resultant_force(
    world: World,
    x: Vec,
    target: Vec,
    goal: Vec,
    robot: Robot,
    cfg: APFConfig,
    state: FieldState | None = None,
    *,
    remember: bool = True,
) -> Vec:
    """Resultant force at ``x``: attraction to ``target`` plus repulsion of near obstacles.

    With an :class:`IAPFConfig` the improved repulsion with tangential redirection is
    used (its side memory in ``state``, updated unless ``remember`` is False), else
    Khatib's. The same compiled evaluation as every step of a run.

    Examples
    --------
    >>> from iapf.world.shapes import ShapeWorld
    >>> w = ShapeWorld((10.0, 10.0))
    >>> resultant_force(w, np.array([5.0, 5.0]), np.array([6.0, 6.0]), np.array([6.0, 6.0]),
    ...                 Robot(), APFConfig()).tolist()  # nothing within rho0: -xi (x - g)
    [25.0, 25.0]
    """
    if state is None:
        state = FieldState(world.obstacle_count)
        remember = False
    fx, fy = force_once(
        world.arrays,
        motion(cfg, robot),
        float(x[0]),
        float(x[1]),
        float(target[0]),
        float(target[1]),
        float(goal[0]),
        float(goal[1]),
        state.sides,
        state.memory,
        remember,
    )
    return np.array([fx, fy])


class _Run:
    """The state of one run between calls of the compiled :func:`~iapf.field.walk.walk`."""

    def __init__(
        self,
        world: World,
        start: Vec,
        goal: Vec,
        robot: Robot,
        cfg: APFConfig,
        grids: PlanningGrids | None,
    ) -> None:
        self.world, self.robot, self.cfg, self.grids = world, robot, cfg, grids
        self.improved = cfg if isinstance(cfg, IAPFConfig) else None
        self.goal = np.asarray(goal, dtype=np.float64)
        self.path = np.empty((cfg.max_iterations + 1, 2))
        self.path[0] = start
        self.forces = np.empty((cfg.max_iterations, 2))
        self.attraction = np.empty((cfg.max_iterations, 2))
        self.traps: list[TrapEvent] = []
        self.all_targets: list[Vec] = []
        self.reference: Vec | None = None
        self.chain = self.goal[None, :].copy()
        self.cum = np.zeros(1)
        self.progress = np.zeros(1)
        self.counters = np.zeros(STATE_SLOTS, dtype=np.int64)  # walk()'s state
        self.counters[MAX_STEPS] = cfg.max_iterations
        self.counters[PATH_LEN] = 1  # the start
        self.counters[TARGET_BASE] = -1  # no targets yet
        self.target_of = np.empty(cfg.max_iterations, dtype=np.int64)
        self.replans = 0
        self.state = FieldState(world.obstacle_count)
        self.motion = motion(cfg, robot)

    @property
    def uses_targets(self) -> bool:
        return self.improved is not None and self.improved.targets != "none"

    @property
    def x(self) -> Vec:
        return self.path[self.counters[PATH_LEN] - 1].copy()

    def retarget(self) -> bool:
        """Targets from A* between here and the goal; False when there is no path."""
        assert self.improved is not None and self.grids is not None
        found = astar_targets(
            self.world, self.grids, self.x, self.goal, self.robot.radius, self.improved
        )
        if found is None:
            return False
        targets, route = found
        if self.reference is None:
            self.reference = route
        self.chain = np.ascontiguousarray(np.vstack([self.x, targets]), dtype=np.float64)
        self.cum = chain_lengths(self.chain)
        self.progress[0] = 0.0
        self.counters[TARGET_BASE] = len(self.all_targets)
        self.all_targets.extend(targets)
        self.counters[VERTEX] = 0
        self.state.clear()
        return True

    def walk(self) -> int:
        return int(
            walk(
                self.world.arrays,
                self.motion,
                float(self.goal[0]),
                float(self.goal[1]),
                self.chain,
                self.cum,
                self.counters,
                self.progress,
                self.path,
                self.forces,
                self.attraction,
                self.target_of,
                self.state.sides,
                self.state.memory,
            )
        )

    def result(self, status: Status) -> Trajectory:
        n, nf = self.counters[PATH_LEN], self.counters[FORCES_LEN]
        return Trajectory(
            status,
            self.path[:n].copy(),
            np.array(self.all_targets) if self.all_targets else np.empty((0, 2)),
            int(self.counters[TARGETS_REACHED]),
            tuple(self.traps),
            self.reference,
            self.forces[:nf].copy(),
            self.target_of[:nf].copy(),
            self.attraction[:nf].copy(),
        )


_STATUS = {LIMIT: Status.ITERATION_LIMIT, REACHED: Status.REACHED, COLLIDED: Status.COLLIDED}


def run_field(
    world: World,
    start: Vec,
    goal: Vec,
    robot: Robot,
    cfg: APFConfig,
    grids: PlanningGrids | None = None,
) -> Trajectory:
    """Move the robot from ``start`` until it reaches ``goal``, collides, is trapped or runs out.

    ``cfg`` selects the method: :class:`APFConfig` (classic) or :class:`IAPFConfig`
    (improved; ``grids`` must be given unless ``cfg.targets == "none"``). The trap test
    [paper §2.3]: every ``t`` steps the position is compared with the one ``t`` steps
    earlier, and closer than ``R`` is a trap. The classic method stops there; the improved
    one asks A* for targets from where it stands (at most ``max_replans`` times).
    """
    run = _Run(world, start, goal, robot, cfg, grids)
    if run.uses_targets and run.improved is not None and run.improved.targets == "global":
        if not run.retarget():
            return run.result(Status.NO_PATH)
    while True:
        code = run.walk()
        if code != TRAPPED:
            return run.result(_STATUS[code])
        k = int(run.counters[STEP])
        x = run.x
        run.traps.append(TrapEvent(k, (float(x[0]), float(x[1]))))
        if not run.uses_targets or run.replans >= run.improved.max_replans:  # type: ignore[union-attr]
            return run.result(Status.TRAPPED)
        run.replans += 1
        run.counters[CHECK_FROM] = (
            k  # the trap test looks back `interval` steps, never past a new plan
        )
        if not run.retarget():
            return run.result(Status.TRAPPED)
