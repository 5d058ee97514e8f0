"""Stepping a robot through a potential field: fixed steps, collisions, traps, targets.

One loop serves both methods: the classic APF (attraction to the goal, Khatib
repulsion, stop when trapped) and the improved APF (eq. 1-3, tangential redirection with
side memory, intermediate targets, a new A* search when trapped).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from .config import APFConfig, IAPFConfig, Robot
from .fields import resultant
from .packed import Packed, packed_near
from .status import Status
from .targets import PlanningGrids, astar_targets
from .world import World

__all__ = ["Trajectory", "TrapEvent", "run_field", "resultant_force", "FieldState"]

Vec = NDArray[np.float64]


@dataclass(frozen=True)
class TrapEvent:
    """A local minimum detected at ``iteration`` with the robot at ``xy``."""

    iteration: int
    xy: tuple[float, float]


class FieldState:
    """What the improved field remembers between steps: the tangent side per obstacle.

    ``sides[id]`` is +1, -1 or 0; ``memory[0]`` counts the obstacles with a side and
    ``memory[1:]`` lists them (see :func:`iapf.fields.resultant`).
    """

    def __init__(self, obstacles: int) -> None:
        self.sides = np.zeros(max(obstacles, 1))
        self.memory = np.zeros(max(obstacles, 1) + 1, dtype=np.int64)

    def clear(self) -> None:
        """Forget every side (the target changed)."""
        self.sides[self.memory[1 : 1 + self.memory[0]]] = 0.0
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


def resultant_force(
    world: World,
    x: Vec,
    target: Vec,
    goal: Vec,
    robot: Robot,
    cfg: APFConfig,
    state: FieldState | None,
    *,
    remember: bool = True,
) -> Vec:
    """Resultant force at ``x``: attraction to ``target`` plus repulsion of near obstacles.

    With an :class:`IAPFConfig` the improved repulsion with tangential redirection is
    used (its side memory in ``state``, updated unless ``remember`` is False), else
    Khatib's. See :func:`iapf.fields.resultant`.
    """
    improved = isinstance(cfg, IAPFConfig)
    ref = goal if isinstance(cfg, IAPFConfig) and cfg.rho_g_reference == "goal" else target
    n = cfg.n if isinstance(cfg, IAPFConfig) else 0.0
    if state is None:
        state = FieldState(world.obstacle_count)
        remember = False
    fx, fy = _packed_force(
        world.arrays,
        float(x[0]),
        float(x[1]),
        float(target[0]),
        float(target[1]),
        float(ref[0]),
        float(ref[1]),
        improved,
        cfg.xi,
        cfg.eta,
        cfg.rho0,
        n,
        robot.radius,
        state.sides,
        state.memory,
        remember,
    )
    return np.array([fx, fy])


@numba.njit(cache=True)
def _packed_force(
    w: Packed,
    x: float,
    y: float,
    tx: float,
    ty: float,
    rx: float,
    ry: float,
    improved: bool,
    xi: float,
    eta: float,
    rho0: float,
    n: float,
    radius: float,
    sides: Vec,
    memory: NDArray[np.int64],
    remember: bool,
) -> tuple[float, float]:
    """The resultant force: one compiled query of the near obstacles, one evaluation."""
    m = max(w.obstacles, 1)
    ids = np.empty(m, dtype=np.int64)
    dist, qx, qy = np.empty(m), np.empty(m), np.empty(m)
    k = packed_near(w, x, y, rho0 + radius, ids, dist, qx, qy)
    return resultant(
        x,
        y,
        tx,
        ty,
        rx,
        ry,
        improved,
        xi,
        eta,
        rho0,
        n,
        radius,
        ids,
        dist,
        qx,
        qy,
        k,
        sides,
        memory,
        remember,
    )


_SETTLE_EVALS = 8


def _settle(
    world: World,
    x: Vec,
    x_new: Vec,
    f: Vec,
    target: Vec,
    goal: Vec,
    robot: Robot,
    cfg: APFConfig,
    state: FieldState | None,
) -> Vec:
    """Stop a fixed step from overshooting the field's equilibrium across the way.

    Across the direction to the target, a stiff field (a narrow corridor, where the
    improved repulsion is scaled by ``rho_g**n``) makes a fixed step jump past the line
    where the sideways force vanishes, so the robot zig-zags. When the sideways force
    at the end of the step has the opposite sign to the one at its start, the sideways
    part of the step is cut to the secant estimate of that line, and the step keeps its
    length by going further towards the target.
    """
    u = target - x
    dist = float(np.hypot(u[0], u[1]))
    if dist <= 0.0:
        return x_new
    u = u / dist
    nrm = np.array([-u[1], u[0]])
    d = x_new - x
    step = float(np.hypot(d[0], d[1]))
    lat_full = float(d @ nrm)
    forward = 1.0 if float(d @ u) >= 0.0 else -1.0

    def moved(lateral: float) -> Vec:
        along = float(np.sqrt(max(step * step - lateral * lateral, 0.0)))
        return x + lateral * nrm + forward * along * u

    def sideways(p: Vec) -> float:
        f_p = resultant_force(world, p, target, goal, robot, cfg, state, remember=False)
        return float(f_p @ nrm)

    lo, f_lo = 0.0, float(f @ nrm)
    hi, f_hi = lat_full, sideways(x_new)
    if f_lo * f_hi >= 0.0:
        return x_new
    # Illinois-modified regula falsi on the sideways offset, a few evaluations at most:
    # the bracket [lo, hi] always holds the sign change
    kept_lo = False
    for _ in range(_SETTLE_EVALS):
        mid = hi - f_hi * (hi - lo) / (f_hi - f_lo)
        f_mid = sideways(moved(mid))
        if f_mid * f_hi < 0.0:
            lo, f_lo = hi, f_hi
            kept_lo = False
        else:
            if kept_lo:
                f_lo *= 0.5  # the Illinois step: stop the same end being kept for ever
            kept_lo = True
        hi, f_hi = mid, f_mid
        if f_mid == 0.0:
            break
    return moved(hi)


def _passes_within(a: Vec, b: Vec, p: Vec, tol: float) -> bool:
    ab = b - a
    t = min(max(float((p - a) @ ab) / float(ab @ ab), 0.0), 1.0)
    q = a + t * ab - p
    return float(np.hypot(q[0], q[1])) <= tol


class _Run:
    """The mutable state of one run; :func:`run_field` drives it step by step."""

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
        self.x = np.array(start, dtype=np.float64)
        self.path: list[Vec] = [self.x.copy()]
        self.forces: list[Vec] = []
        self.traps: list[TrapEvent] = []
        self.all_targets: list[Vec] = []
        self.reference: Vec | None = None
        self.queue: list[Vec] = [self.goal]
        self.reached = 0
        self.replans = 0
        self.state = FieldState(world.obstacle_count) if self.improved else None
        self.switch = self.improved.switching(robot.step) if self.improved else 0.0
        self.tolerance = cfg.tolerance(robot.step)

    @property
    def uses_targets(self) -> bool:
        return self.improved is not None and self.improved.targets != "none"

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
        self.queue = list(targets)
        self.all_targets.extend(self.queue)
        self._forget_sides()
        return True

    def _forget_sides(self) -> None:
        # a side was chosen to reach the old target; the new one may lie the other way
        if self.state is not None:
            self.state.clear()

    def advance_targets(self) -> None:
        while len(self.queue) > 1 and float(np.hypot(*(self.x - self.queue[0]))) <= self.switch:
            self.queue.pop(0)
            self.reached += 1
            self._forget_sides()

    def step(self) -> Status | None:
        """One fixed step along the resultant force; a status when the run ends here.

        Returns ``Status.TRAPPED`` (without ending the run) when the force vanishes.
        """
        x, target = self.x, self.queue[0]
        f = resultant_force(self.world, x, target, self.goal, self.robot, self.cfg, self.state)
        norm = float(np.hypot(f[0], f[1]))
        if not np.isfinite(norm) or norm <= 1e-12:
            return Status.TRAPPED
        x_new = x + self.robot.step * f / norm
        if self.improved is not None and self.improved.settle_lateral:
            x_new = _settle(
                self.world, x, x_new, f, target, self.goal, self.robot, self.cfg, self.state
            )
        self.forces.append(f)
        if self.world.segment_clearance(x, x_new) <= self.robot.radius:
            self.path.append(x_new)
            return Status.COLLIDED
        if _passes_within(x, x_new, self.goal, self.tolerance):
            # the robot stops at the goal on its way through the tolerance disc
            self.x = self.goal.copy()
            self.path.append(self.x)
            return Status.REACHED
        self.x = x_new
        self.path.append(x_new)
        return None

    def result(self, status: Status) -> Trajectory:
        return Trajectory(
            status,
            np.array(self.path),
            np.array(self.all_targets) if self.all_targets else np.empty((0, 2)),
            self.reached,
            tuple(self.traps),
            self.reference,
            np.array(self.forces) if self.forces else np.empty((0, 2)),
        )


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
    interval, trap_radius = cfg.trap_test(robot.step)
    if run.uses_targets and run.improved is not None and run.improved.targets == "global":
        if not run.retarget():
            return run.result(Status.NO_PATH)
    check_from = 0  # the trap test looks back `interval` steps, never past a new plan
    for k in range(1, cfg.max_iterations + 1):
        run.advance_targets()
        status = run.step()
        if status is Status.COLLIDED or status is Status.REACHED:
            return run.result(status)
        due = (k - check_from) % interval == 0 and k - check_from >= interval
        if status is None and not (
            due and float(np.hypot(*(run.path[-1] - run.path[-1 - interval]))) < trap_radius
        ):
            continue
        run.traps.append(TrapEvent(k, (float(run.x[0]), float(run.x[1]))))
        if not run.uses_targets or run.replans >= run.improved.max_replans:  # type: ignore[union-attr]
            return run.result(Status.TRAPPED)
        run.replans += 1
        check_from = k
        if not run.retarget():
            return run.result(Status.TRAPPED)
    return run.result(Status.ITERATION_LIMIT)
