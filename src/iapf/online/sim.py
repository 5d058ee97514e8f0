"""The simulator: a pure, seeded step function over the truth.

``state' = step(truth, state, command)`` advances one control period (``1 / rate``
seconds) in ``substeps`` physics sub-steps. In each sub-step the robot's velocity moves
towards the command within the limits (:func:`~iapf.online.robot.limit_velocity`), the
pose follows the exact arc, the people move (:func:`~iapf.online.pedestrians.step_people`),
and the swept footprint is checked against the truth. A disc's arc is cut into chords whose
sagitta is below 1 micrometre, each chord's distance to the world is exact at any distance
(:func:`iapf.world.queries.packed_segment_clearance`), and the distance to each person is the
exact minimum over the piece of two linear motions (a scripted person that jumps in a
sub-step moves from where it lands); a polygon footprint is swept by certified bisection
(:mod:`iapf.online.sweep`). The first contact ends the motion:
the state keeps the last pose before it and says what was hit. :func:`sense` is the laser
at a state (noise seeded by ``(seed, step)``). Nothing here is ever read by the robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from .core_world import Packed, ParameterError, World, part_buffer, segment_clearance_in
from .laser import Laser
from .laser import sense as _sense
from .messages import Scan, Twist
from .pedestrians import SOCIAL, Crowd, people_step, sweep_origin
from .robot import RobotModel, integrate, limit_velocity
from .sweep import advance_polygon

__all__ = ["Truth", "SimState", "step", "sense", "initial_state", "CONTACTS", "SAGITTA"]

Vec = NDArray[np.float64]
CONTACTS = ("", "static", "moving")
SAGITTA = 1e-6
"""Largest gap (metres) between the robot's arc and the chords that are checked."""


@dataclass(frozen=True, eq=False)
class Truth:
    """The simulated world: what decides sensing and collisions.

    Attributes
    ----------
    world : World
        The true static world (a shape or grid world).
    crowd : Crowd
    robot : RobotModel
    laser : Laser
    rate : float
        Control rate, Hz (20, as Nav2's default controller frequency).
    substeps : int
        Physics sub-steps per control period.
    seed : int
        Seeds the laser noise.
    """

    world: World
    crowd: Crowd = field(default_factory=Crowd)
    robot: RobotModel = field(default_factory=RobotModel)
    laser: Laser = field(default_factory=Laser)
    rate: float = 20.0
    substeps: int = 5
    seed: int = 0

    def __post_init__(self) -> None:
        if not (isinstance(self.rate, int | float) and 0 < self.rate <= 1000):
            raise ParameterError(f"rate must lie in (0, 1000] Hz, got {self.rate!r}")
        if (
            isinstance(self.substeps, bool)
            or not isinstance(self.substeps, int)
            or self.substeps < 1
        ):
            raise ParameterError(f"substeps must be an integer >= 1, got {self.substeps!r}")

    @property
    def dt(self) -> float:
        """The control period, seconds."""
        return 1.0 / float(self.rate)


@dataclass(frozen=True, eq=False)
class SimState:
    """Everything that changes: time, the robot, the people, and the last period's contact
    and smallest clearances (to the world and to the people, from the robot's boundary)."""

    time: float
    step: int
    pose: Vec  # (3,) x, y, yaw
    velocity: Vec  # (3,) robot frame
    people_pos: Vec  # (N, 2)
    people_vel: Vec  # (N, 2)
    people_target: NDArray[np.int64]  # (N,)
    contact: str = ""
    clearance_static: float = math.inf
    clearance_moving: float = math.inf

    def __post_init__(self) -> None:
        for name in ("pose", "velocity", "people_pos", "people_vel", "people_target"):
            arr = np.array(getattr(self, name))
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)


def initial_state(truth: Truth, pose: tuple[float, float, float]) -> SimState:
    """The robot at rest at ``pose``, the people at their starts."""
    pos, vel, target = truth.crowd.initial()
    return SimState(0.0, 0, np.array(pose, dtype=np.float64), np.zeros(3), pos, vel, target)


@numba.njit(cache=True)
def _closest_approach(ax: float, ay: float, ux: float, uy: float) -> float:
    """Smallest |a + t u| over t in [0, 1]."""
    uu = ux * ux + uy * uy
    t = 0.0 if uu == 0.0 else min(max(-(ax * ux + ay * uy) / uu, 0.0), 1.0)
    return math.hypot(ax + t * ux, ay + t * uy)


@numba.njit(cache=True)
def _pieces(v: float, w: float, h: float) -> int:
    """Chords per sub-step so that the arc stays within SAGITTA of them."""
    turn = abs(w * h)
    if turn == 0.0 or v == 0.0:
        return 1
    radius = abs(v / w)
    if radius <= SAGITTA:
        return 1
    phi = 2.0 * math.acos(1.0 - SAGITTA / radius)
    if phi <= 0.0:  # so wide an arc that its sagitta rounds to 0
        return 1
    return min(max(1, int(math.ceil(turn / phi))), 256)


@numba.njit(cache=True)
def _advance(
    w: Packed,
    lim: Vec,
    radius: float,
    pose: Vec,
    vel: Vec,
    cmd: Vec,
    h: float,
    substeps: int,
    kind: NDArray[np.int64] | None,
    pr: Vec,
    speed: Vec,
    wps: Vec,
    first: NDArray[np.int64],
    ppos: Vec,
    pvel: Vec,
    ptarget: NDArray[np.int64],
    sees_robot: NDArray[np.bool_],
    prm: Vec,
    reach: float,
) -> tuple[Vec, Vec, Vec, Vec, NDArray[np.int64], int, float, float]:
    x, y, yaw = pose[0], pose[1], pose[2]
    v = vel.copy()
    contact = 0
    clear_s, clear_m = np.inf, np.inf
    m = max(w.obstacles, 1)
    scratch = (np.empty(m, dtype=np.int64), np.empty(m), np.empty(m), np.empty(m), part_buffer(w))
    for _ in range(substeps):
        v = limit_velocity(lim, v, cmd, h)
        c, s = math.cos(yaw), math.sin(yaw)
        robot = np.array([x, y, v[0] * c - v[1] * s, v[0] * s + v[1] * c, radius])
        if kind is None:  # no one: the people's kernels are not compiled for a drive alone
            npos, nvel, ntarget = ppos.copy(), pvel.copy(), ptarget.copy()
            sweep = npos
        else:
            npos, nvel, ntarget = people_step(
                w, kind, pr, speed, wps, first, ppos, pvel, ptarget, robot, sees_robot, h, prm,
                scratch,
            )  # fmt: skip
            sweep = sweep_origin(kind, wps, first, ppos, ptarget, ntarget)  # after a jump
        n = _pieces(math.hypot(v[0], v[1]), v[2], h)
        px, py, pyaw = x, y, yaw
        for k in range(n):
            qx, qy, qyaw = integrate(px, py, pyaw, v[0], v[1], v[2], h / n)
            d = segment_clearance_in(w, px, py, qx, qy, reach, scratch[4]) - radius
            clear_s = min(clear_s, d)
            if d < 0.0:
                contact = 1
            for j in range(len(ppos)):
                a0 = (k / n, (k + 1) / n)
                ox = sweep[j, 0] + (npos[j, 0] - sweep[j, 0]) * a0[0]
                oy = sweep[j, 1] + (npos[j, 1] - sweep[j, 1]) * a0[0]
                ex = sweep[j, 0] + (npos[j, 0] - sweep[j, 0]) * a0[1]
                ey = sweep[j, 1] + (npos[j, 1] - sweep[j, 1]) * a0[1]
                gap = _closest_approach(
                    px - ox, py - oy, (qx - ex) - (px - ox), (qy - ey) - (py - oy)
                )
                gap -= radius + pr[j]
                clear_m = min(clear_m, gap)
                if gap < 0.0 and contact == 0:
                    contact = 2
            if contact:
                break
            px, py, pyaw = qx, qy, qyaw
        ppos, pvel, ptarget = npos, nvel, ntarget
        if contact:
            v[:] = 0.0
            break
        x, y, yaw = px, py, pyaw
    return np.array([x, y, yaw]), v, ppos, pvel, ptarget, contact, clear_s, clear_m


def _reach(truth: Truth, state: SimState) -> float:
    """How far from the robot's path this period's clearance search must look to be exact.

    The last period's clearance (exact, from the boundary) bounds the distance from the
    robot's centre to the nearest obstacle at its end by ``clearance + radius + one
    period's travel``; this period moves one period's travel more. Within that reach the
    search always finds the nearest obstacle, and a reach as small as the clearance keeps
    it to the obstacles nearby (the first period, with no clearance yet, searches outwards
    until it finds one).
    """
    last = state.clearance_static
    if not math.isfinite(last):
        return math.inf
    robot = truth.robot
    travel = max(robot.v_max, -robot.v_min) * truth.dt
    if robot.polygon:  # the footprint's edges are searched: a point of them moves at most
        circ = robot.circumscribed_radius  # the centre's travel plus the turn's sweep
        moved = travel + circ * robot.omega_max * truth.dt
        return max(circ + 2.0, (last + 2.0 * moved) * (1.0 + 1e-9) + 1e-9)
    return max(robot.radius + 2.0, (last + robot.radius + 2.0 * travel) * (1.0 + 1e-9) + 1e-9)


def step(truth: Truth, state: SimState, command: Twist) -> SimState:
    """The state one control period after ``state`` with ``command`` held.

    A run that has made contact does not move any more.

    Examples
    --------
    >>> from iapf.world.shapes import ShapeWorld
    >>> t = Truth(ShapeWorld((10.0, 10.0)))
    >>> s = step(t, initial_state(t, (5.0, 5.0, 0.0)), Twist(1.0, 0.0, 0.0))
    >>> round(s.time, 9), s.velocity.tolist(), s.contact  # 5 sub-steps of 0.015 m/s each
    (0.05, [0.075, 0.0, 0.0], '')
    """
    if state.contact:
        return state
    crowd, dt = truth.crowd, truth.dt
    robot = truth.robot
    args: tuple[Any, ...] = (
        truth.world.arrays,
        truth.robot.limits(),
        np.ascontiguousarray(robot.vertices) if robot.polygon else robot.radius,
        state.pose,
        state.velocity,
        command.as_array(),
        dt / truth.substeps,
        truth.substeps,
        crowd.kind if len(crowd.kind) else None,
        crowd.radius,
        crowd.speed,
        crowd.waypoints,
        crowd.first,
        state.people_pos,
        state.people_vel,
        state.people_target,
        crowd.sees_robot,
        SOCIAL,
        _reach(truth, state),
    )
    if robot.polygon:  # the certified sweep of a turning polygon (iapf.online.sweep)
        out = advance_polygon(*args, robot.circumscribed_radius)  # type: ignore[call-arg]
    else:
        out = _advance(*args)
    pose, vel, ppos, pvel, ptarget, contact, cs, cm = out
    return SimState(  # every field: what dataclasses.replace would build, without its lookups
        (state.step + 1) / float(truth.rate),  # 274 / 20 is 13.7; 274 * 0.05 is not
        state.step + 1,
        pose,
        vel,
        ppos,
        pvel,
        ptarget,
        CONTACTS[contact],
        float(cs),
        float(cm),
    )


def people_discs(truth: Truth, state: SimState) -> Vec:
    """The people as ``(N, 3)`` rows ``x, y, r``."""
    return _discs(state.people_pos, truth.crowd.radius)


@numba.njit(cache=True)
def _discs(pos: Vec, radius: Vec) -> Vec:
    out = np.empty((len(pos), 3))
    for i in range(len(pos)):
        out[i, 0], out[i, 1], out[i, 2] = pos[i, 0], pos[i, 1], radius[i]
    return out


def sense(truth: Truth, state: SimState) -> Scan:
    """The laser scan at ``state`` (a pure function of the truth, the state and the seed)."""
    return _sense(
        truth.world.arrays,
        people_discs(truth, state),
        state.pose,
        truth.laser,
        seed=truth.seed,
        step=state.step,
        time=state.time,
    )
