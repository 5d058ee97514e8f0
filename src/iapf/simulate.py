"""Stepping a robot through a potential field: fixed steps, collisions, traps, targets.

One loop serves both methods: the classic APF (attraction to the goal, Khatib
repulsion, stop when trapped) and the improved APF (eq. 1-3, tangential redirection with
side memory, intermediate targets, a new A* search when trapped).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .config import APFConfig, IAPFConfig, Robot
from .fields import attraction, classic_repulsion, improved_repulsion, redirect_tangential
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


@dataclass
class FieldState:
    """What the improved field remembers between steps: the tangent side per obstacle."""

    sides: dict[int, float] = field(default_factory=dict)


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
) -> Vec:
    """Resultant force at ``x``: attraction to ``target`` plus repulsion of near obstacles.

    With an :class:`IAPFConfig` (and a ``state`` for the side memory) the improved
    repulsion with tangential redirection is used, else Khatib's.
    """
    near = world.nearest(x, reach=cfg.rho0 + robot.radius)
    rho = near.distance - robot.radius
    with np.errstate(invalid="ignore", divide="ignore"):
        grad = (x - near.points) / near.distance[:, None]
    grad = np.where(near.distance[:, None] > 0.0, grad, 0.0)
    f_att = attraction(x, target, cfg.xi)
    if not isinstance(cfg, IAPFConfig):
        return f_att + classic_repulsion(rho, grad, cfg.eta, cfg.rho0).sum(axis=0)
    ref = target if cfg.rho_g_reference == "target" else goal
    rep1, rep2 = improved_repulsion(rho, grad, x, ref, cfg.eta, cfg.rho0, cfg.n)
    active = rho <= cfg.rho0
    ids = near.ids
    if state is not None:
        sides = np.array([state.sides.get(int(i), 0.0) for i in ids])
        rep1, sides = redirect_tangential(rep1, grad, f_att, sides)
        state.sides = {int(i): float(s) for i, s, a in zip(ids, sides, active, strict=True) if a and s}
    else:
        rep1, _ = redirect_tangential(rep1, grad, f_att, np.zeros(len(ids)))
    return f_att + rep1.sum(axis=0) + rep2.sum(axis=0)


_SETTLE_EVALS = 4


def _settle(
    world: World, x: Vec, x_new: Vec, f: Vec, target: Vec, goal: Vec, robot: Robot,
    cfg: APFConfig, state: FieldState | None,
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
        probe = FieldState(dict(state.sides)) if state is not None else None
        return float(resultant_force(world, p, target, goal, robot, cfg, probe) @ nrm)

    lo, f_lo = 0.0, float(f @ nrm)
    hi, f_hi = lat_full, sideways(x_new)
    if f_lo * f_hi >= 0.0:
        return x_new
    # Illinois-modified regula falsi on the sideways offset, a few evaluations at most
    side = 0
    for _ in range(_SETTLE_EVALS):
        mid = hi - f_hi * (hi - lo) / (f_hi - f_lo)
        f_mid = sideways(moved(mid))
        if f_mid * f_hi < 0.0:
            lo, f_lo = hi, f_hi
            if side == -1:
                f_lo *= 0.5
            side = -1
        else:
            if side == 1:
                f_lo *= 0.5
            side = 1
        hi, f_hi = mid, f_mid
        if f_mid == 0.0:
            break
    return moved(hi)


def _passes_within(a: Vec, b: Vec, p: Vec, tol: float) -> bool:
    ab = b - a
    t = min(max(float((p - a) @ ab) / float(ab @ ab), 0.0), 1.0)
    q = a + t * ab - p
    return float(np.hypot(q[0], q[1])) <= tol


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
    (improved; ``grids`` must be given unless ``cfg.targets == "none"``).
    """
    improved = isinstance(cfg, IAPFConfig)
    use_targets = improved and cfg.targets != "none"  # type: ignore[union-attr]
    interval, trap_radius = cfg.trap_test(robot.step)
    step = robot.step
    x = np.array(start, dtype=np.float64)
    goal = np.asarray(goal, dtype=np.float64)
    path = [x.copy()]
    forces: list[Vec] = []
    traps: list[TrapEvent] = []
    all_targets: list[Vec] = []
    reference: Vec | None = None
    queue: list[Vec] = [goal]
    reached = 0
    state = FieldState() if improved else None
    tolerance = cfg.tolerance(step)
    switch = cfg.switching(step) if improved else 0.0  # type: ignore[union-attr]
    replans = 0
    check_from = 0  # trap test compares with the position `interval` steps back, from here on

    def plan_from(p: Vec, single: bool) -> bool:
        nonlocal queue, reference
        assert isinstance(cfg, IAPFConfig) and grids is not None
        found = astar_targets(world, grids, p, goal, robot.radius, cfg)
        if found is None:
            return False
        tg, ref_path = found
        if reference is None:
            reference = ref_path
        if single and len(tg) > 1:
            tg = np.vstack([tg[0], goal])
        queue = [t for t in tg]
        all_targets.extend(queue)
        if state is not None:
            state.sides.clear()
        return True

    if use_targets and cfg.targets == "global":  # type: ignore[union-attr]
        if not plan_from(x, single=False):
            return Trajectory(Status.NO_PATH, np.array(path), np.empty((0, 2)), 0, (), None,
                              np.empty((0, 2)))
    status = Status.ITERATION_LIMIT
    for k in range(1, cfg.max_iterations + 1):
        while len(queue) > 1 and float(np.hypot(*(x - queue[0]))) <= switch:
            queue.pop(0)
            reached += 1
            if state is not None:
                # a side was chosen to reach the old target; the new one may lie the other way
                state.sides.clear()
        f = resultant_force(world, x, queue[0], goal, robot, cfg, state)
        norm = float(np.hypot(f[0], f[1]))
        stuck = not np.isfinite(norm) or norm <= 1e-12
        if not stuck:
            x_new = x + step * f / norm
            if improved and cfg.settle_lateral:  # type: ignore[union-attr]
                x_new = _settle(world, x, x_new, f, queue[0], goal, robot, cfg, state)
            if world.segment_clearance(x, x_new) <= robot.radius:
                forces.append(f)
                path.append(x_new)
                status = Status.COLLIDED
                break
            forces.append(f)
            if _passes_within(x, x_new, goal, tolerance):
                # the robot stops at the goal on its way through the tolerance disc
                x = goal.copy()
                path.append(x)
                status = Status.REACHED
                break
            x = x_new
            path.append(x)
        due = (k - check_from) % interval == 0 and k - check_from >= interval
        trapped = stuck or (
            due and float(np.hypot(*(path[-1] - path[-1 - interval]))) < trap_radius
        )
        if not trapped:
            continue
        traps.append(TrapEvent(k, (float(x[0]), float(x[1]))))
        if not use_targets or replans >= cfg.max_replans:  # type: ignore[union-attr]
            status = Status.TRAPPED
            break
        replans += 1
        check_from = k
        if not plan_from(x, single=cfg.targets == "on-trap"):  # type: ignore[union-attr]
            status = Status.TRAPPED
            break
    return Trajectory(
        status,
        np.array(path),
        np.array(all_targets) if all_targets else np.empty((0, 2)),
        reached,
        tuple(traps),
        reference,
        np.array(forces) if forces else np.empty((0, 2)),
    )
