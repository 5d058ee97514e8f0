"""Moving obstacles: discs that bounce, walk waypoint loops, walk as people, or follow a
script.

Four kinds:

- ``bounce``: constant velocity, reflected off walls (the velocity's normal part flips
  at the wall's nearest point); it ignores everyone.
- ``loop``: constant speed along a closed loop of waypoints (a single waypoint: it walks
  there and stands); it ignores everyone.
- ``social``: the social force model of D. Helbing and P. Molnar, "Social force model
  for pedestrian dynamics", Phys. Rev. E 51(5), 4282-4286 (1995): a driving term towards
  the next waypoint, ``(v0 e - v) / tau``; the repulsion of every other person and of
  the robot from the elliptical potential ``V0 exp(-b / sigma)`` whose semi-minor axis
  ``b`` accounts for the other's step ``|v_b| dt``; the repulsion of walls,
  ``U0 exp(-d / R)``; forces from behind (outside ``2 phi``) weighted by ``c``; speed
  capped at 1.3 v0. Parameters as published: tau 0.5 s, V0 2.1 m^2/s^2, sigma 0.3 m,
  dt 2 s, U0 10 m^2/s^2, R 0.2 m, phi 100 deg, c 0.5. The 1995 model's pedestrians are
  points; ours have bodies, so distances are measured between the bodies (the centres'
  distance less both radii; to a wall, less the person's radius), as Helbing, Farkas and
  Vicsek (Nature 407, 2000) do: measured between centres, the repulsion balances a
  person's drive 0.3 m from a standing robot's centre, well inside its body.
- ``orca``: the people of CrowdNav (C. Chen, Y. Liu, S. Kreiss, A. Alahi, "Crowd-robot
  interaction", ICRA 2019; github:vita-epfl/CrowdNav, ``crowd_sim/envs/policy/orca.py``):
  each sub-step, each person takes the ORCA velocity (:mod:`iapf.online.orca`) nearest
  its preferred velocity, avoiding the other people and the robot as agents that avoid
  it in turn, and the walls' nearest points as static obstacles. CrowdNav's parameters:
  neighbours within 10 m, at most 10, time horizons 5 s (agents and obstacles), each
  disc 0.01 m wider for ORCA than its body, the person's ``speed`` its preferred and
  largest speed. The preferred velocity points at the waypoint: at full speed to each
  but the last; towards the last, CrowdNav's ``(goal - p)`` per second, at most
  ``speed``, so that the person slows down into its goal and stands there, still giving
  way as an ORCA agent with a preferred velocity of nearly zero (CrowdNav's people
  never get a new goal in its test cases). A waypoint but the last is passed once the
  person's centre is within its radius of it. With ``sees_robot`` false the robot is
  not one of its neighbours (CrowdNav's "invisible robot": people who walk through it).

- ``scripted``: timed key frames, linear between them, the first pose held before the
  first key frame and the last after the last; with a ``period`` the script repeats
  (the time wraps at the period, as a looping Gazebo pose animation's does, so the disc
  jumps back to its first key frame). Two key frames at one time make a jump too. It
  ignores everyone. Its clock is its integer state (nanoseconds since the start), so the
  kernels take no time argument; the simulator's swept contact check starts a sub-step
  with a jump at the pose after it (:func:`sweep_origin`).

Why not a package: ``pysocialforce`` (last release 2020) implements the later extended
model on its own world type; ``pyrvo`` (ORCA) binds RVO2 through its own simulator
object and pulls in a whole simulator (ir-sim); neither takes our packed worlds or grid
maps, nor the robot as an agent (:mod:`iapf.online.orca` says more).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numba
import numpy as np
from numpy.typing import NDArray

from .core_world import (
    Packed,
    ParameterError,
    packed_near,
    packed_segment_clearance,
    part_buffer,
)
from .orca import orca_velocity
from .ranges import DRIVE_RANGES, Range, check_value

__all__ = [
    "Pedestrian",
    "PEDESTRIAN_RANGES",
    "AREA_PER_PERSON",
    "Crowd",
    "check_substep",
    "step_people",
    "people_step",
    "random_pedestrians",
    "PEDESTRIAN_KINDS",
    "SOCIAL",
    "ORCA",
    "SCRIPTED",
    "scripted_position",
    "sweep_origin",
]

Vec = NDArray[np.float64]
PEDESTRIAN_KINDS = ("bounce", "loop", "social", "orca", "scripted")
ORCA = PEDESTRIAN_KINDS.index("orca")  # the kernels' index of the orca kind
SCRIPTED = PEDESTRIAN_KINDS.index("scripted")  # the kernels' index of the scripted kind
PEDESTRIAN_RANGES: dict[str, Range] = {
    "speed": Range(0.0, 3.0, low_open=True, unit="m/s"),  # a run; social people reach 1.3x
    "velocity": Range(0.0, 3.0, unit="m/s"),  # a bounce person's speed, |velocity|
    "radius": Range(0.1, 1.0, unit="m"),
}
"""The ranges of a person's numbers (README, "Online parameter ranges"): fast enough to
run, no thinner than a child, no wider than a pushchair; with the people's positions
(inside the map, clear of the walls and of the robot's start, checked by the scenario)
they keep the crowd on the floor."""
AREA_PER_PERSON = 8.0  # m^2 of the map's extent per person, as random floors have at most
WALK_GAP = 0.5  # metres from a random person's walk to the walls (see random_pedestrians)
SOCIAL = np.array(
    [0.5, 2.1, 0.3, 2.0, 10.0, 0.2, math.cos(math.radians(100.0)), 0.5, 1.3, 2.0, 0.5]
)
"""Helbing-Molnar parameters: tau, V0, sigma, dt, U0, R, cos(phi), c, speed cap factor,
wall reach (m), waypoint switching radius (m)."""
ORCA_PEOPLE = np.array([10.0, 10.0, 5.0, 5.0, 0.01])
"""CrowdNav's ORCA parameters of its people: neighbour distance (m), most neighbours,
time horizon (s), time horizon for obstacles (s), margin added to each disc's radius (m)."""


def _xy(name: str, value: object) -> tuple[float, float]:
    try:
        a = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        a = np.empty(0)
    if a.shape != (2,) or not np.all(np.isfinite(a)):
        raise ParameterError(f"{name} must be two finite numbers [x, y], got {value!r}")
    return float(a[0]), float(a[1])


@dataclass(frozen=True)
class Pedestrian:
    """One moving disc.

    Attributes
    ----------
    kind : {"bounce", "loop", "social", "orca", "scripted"}
    start : (x, y)
        ``scripted``: its position at t = 0 (:func:`scripted_position`).
    velocity : (vx, vy)
        ``bounce`` only, m/s.
    waypoints : sequence of (x, y)
        ``loop`` and ``social``: visited in turn, then from the first again; ``orca``:
        visited in turn, the person stands at the last; ``scripted``: the key frames'
        positions.
    speed : float
        ``loop``: the speed; ``social``: the desired speed v0; ``orca``: the preferred
        and largest speed, m/s.
    radius : float
    sees_robot : bool
        ``social`` and ``orca``: whether the person avoids the robot (False: it walks as
        if the robot were not there, CrowdNav's invisible robot); the other kinds ignore
        everyone.
    times : sequence of float
        ``scripted`` only: each key frame's time, seconds, >= 0 and never decreasing.
    period : float
        ``scripted`` only: the script repeats every ``period`` seconds (0: it does not;
        else at least the last key frame's time).

    Examples
    --------
    >>> Pedestrian("loop", (1.0, 1.0), waypoints=((4.0, 1.0), (1.0, 1.0))).speed
    1.2
    >>> Pedestrian("scripted", (1.0, 1.0), waypoints=((1.0, 1.0), (3.0, 1.0)), times=(0, 2)).times
    (0.0, 2.0)
    >>> Pedestrian("run", (1.0, 1.0))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: pedestrian kind must be one of ('bounce', ... got 'run'
    """

    kind: str
    start: tuple[float, float]
    velocity: tuple[float, float] = (0.0, 0.0)
    waypoints: tuple[tuple[float, float], ...] = ()
    speed: float = 1.2
    radius: float = 0.25
    sees_robot: bool = True
    times: tuple[float, ...] = ()
    period: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.sees_robot, bool | np.bool_):
            raise ParameterError(
                f"pedestrian sees_robot must be true or false, got {self.sees_robot!r}"
            )
        object.__setattr__(self, "sees_robot", bool(self.sees_robot))
        if self.kind not in PEDESTRIAN_KINDS:
            raise ParameterError(
                f"pedestrian kind must be one of {PEDESTRIAN_KINDS}, got {self.kind!r}"
            )
        object.__setattr__(self, "start", _xy("pedestrian start", self.start))
        object.__setattr__(self, "velocity", _xy("pedestrian velocity", self.velocity))
        if isinstance(self.waypoints, str) or not isinstance(self.waypoints, Sequence):
            raise ParameterError(f"waypoints must be a list of [x, y], got {self.waypoints!r}")
        wps = tuple(_xy("pedestrian waypoint", p) for p in self.waypoints)
        if self.kind != "bounce" and not wps:
            raise ParameterError(f"a {self.kind} pedestrian needs at least one waypoint")
        object.__setattr__(self, "waypoints", wps)
        for name in ("speed", "radius"):
            v = check_value(name, getattr(self, name), PEDESTRIAN_RANGES[name], "pedestrian.")
            object.__setattr__(self, name, v)
        r = PEDESTRIAN_RANGES["velocity"]
        if not r.low <= math.hypot(*self.velocity) <= r.high:
            raise ParameterError(
                f"pedestrian.velocity must have a speed in {r.text()}, got "
                f"[{self.velocity[0]:g}, {self.velocity[1]:g}] "
                f"({math.hypot(*self.velocity):.3g} m/s)"
            )
        self._check_script()

    def _check_script(self) -> None:
        if self.kind != "scripted":
            if self.times or self.period:
                raise ParameterError(
                    f"pedestrian times and period are for scripted pedestrians, not {self.kind}"
                )
            return
        if isinstance(self.times, str) or not isinstance(self.times, Sequence):
            raise ParameterError(f"pedestrian.times must be a list of seconds, got {self.times!r}")
        try:
            times = tuple(float(t) for t in self.times)
            period = float(self.period)
        except (TypeError, ValueError):
            got = f"{self.times!r}, {self.period!r}"[:160]
            raise ParameterError(
                f"pedestrian.times and period must be numbers, got {got}"
            ) from None
        if len(times) != len(self.waypoints):
            raise ParameterError(
                f"a scripted pedestrian needs one time per waypoint, got {len(times)} times "
                f"for {len(self.waypoints)} waypoints"
            )
        t = np.array(times)
        if not np.all(np.isfinite(t)) or np.any(t < 0) or np.any(np.diff(t) < 0):
            raise ParameterError(
                f"pedestrian.times must be finite seconds >= 0, never decreasing, got "
                f"{list(times)}"[:200]
            )
        if not (math.isfinite(period) and (period == 0.0 or period >= t[-1] and period > 0)):
            raise ParameterError(
                f"pedestrian.period must be 0 (no repeat) or at least the last time "
                f"{t[-1]:g} s, got {self.period!r}"
            )
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "period", period)
        x, y = scripted_position(self.times, self.waypoints, period, 0.0)
        if math.hypot(x - self.start[0], y - self.start[1]) > 1e-9:
            raise ParameterError(
                f"a scripted pedestrian's start must be its position at t = 0, ({x:g}, {y:g}), "
                f"got ({self.start[0]:g}, {self.start[1]:g})"
            )


@dataclass(frozen=True, eq=False)
class Crowd:
    """Pedestrians as the kernels take them (``N`` people, ``M`` waypoints in all).

    A scripted person's block of ``waypoints`` holds its ``K`` key frames' positions, then
    ``K`` rows ``(time, period)``; its ``target`` is its clock, in nanoseconds.
    """

    people: tuple[Pedestrian, ...] = ()
    kind: NDArray[np.int64] = field(init=False, repr=False)  # (N,) index into PEDESTRIAN_KINDS
    radius: Vec = field(init=False, repr=False)  # (N,)
    speed: Vec = field(init=False, repr=False)  # (N,)
    waypoints: Vec = field(init=False, repr=False)  # (M, 2)
    first: NDArray[np.int64] = field(init=False, repr=False)  # (N + 1,) waypoints of person i
    sees_robot: NDArray[np.bool_] = field(init=False, repr=False)  # (N,)

    def __post_init__(self) -> None:
        people = tuple(self.people)
        object.__setattr__(self, "people", people)
        object.__setattr__(
            self, "kind", np.array([PEDESTRIAN_KINDS.index(p.kind) for p in people], dtype=np.int64)
        )
        object.__setattr__(self, "radius", np.array([p.radius for p in people], dtype=np.float64))
        object.__setattr__(self, "speed", np.array([p.speed for p in people], dtype=np.float64))
        blocks = [_block(p) for p in people]
        wps = [w for b in blocks for w in b]
        object.__setattr__(self, "waypoints", np.array(wps, dtype=np.float64).reshape(-1, 2))
        object.__setattr__(
            self, "first", np.cumsum([0] + [len(b) for b in blocks]).astype(np.int64)
        )
        object.__setattr__(
            self, "sees_robot", np.array([p.sees_robot for p in people], dtype=np.bool_)
        )

    def __len__(self) -> int:
        return len(self.people)

    def initial(self) -> tuple[Vec, Vec, NDArray[np.int64]]:
        """Positions ``(N, 2)``, velocities ``(N, 2)`` and waypoint indices ``(N,)`` at t = 0."""
        pos = np.array([p.start for p in self.people], dtype=np.float64).reshape(-1, 2)
        vel = np.array([p.velocity for p in self.people], dtype=np.float64).reshape(-1, 2)
        return pos, vel, np.zeros(len(self.people), dtype=np.int64)


def _block(p: Pedestrian) -> list[tuple[float, float]]:
    """A person's rows of :attr:`Crowd.waypoints`."""
    if p.kind != "scripted":
        return list(p.waypoints)
    return list(p.waypoints) + [(t, p.period) for t in p.times]


NS = 1e-9  # a scripted person's clock counts nanoseconds: exact over any drive


@numba.njit(cache=True)
def _script_at(wps: Vec, base: int, k: int, tau: float) -> tuple[float, float, float, float]:
    """Position and velocity at script time ``tau`` (already wrapped) of the ``k`` key
    frames at ``wps[base:]``: right-continuous, held before the first and after the last."""
    times = wps[base + k : base + 2 * k, 0]
    j = np.searchsorted(times, tau, side="right")  # key frames at or before tau
    if j == 0:
        return wps[base, 0], wps[base, 1], 0.0, 0.0
    if j == k:
        return wps[base + k - 1, 0], wps[base + k - 1, 1], 0.0, 0.0
    a, b = base + j - 1, base + j
    d = times[j] - times[j - 1]  # > 0: times[j - 1] <= tau < times[j]
    s = (tau - times[j - 1]) / d
    vx, vy = (wps[b, 0] - wps[a, 0]) / d, (wps[b, 1] - wps[a, 1]) / d
    return wps[a, 0] + s * (wps[b, 0] - wps[a, 0]), wps[a, 1] + s * (wps[b, 1] - wps[a, 1]), vx, vy


@numba.njit(cache=True)
def _script_time(wps: Vec, base: int, k: int, t: float) -> float:
    period = wps[base + k, 1]
    return t - period * math.floor(t / period) if period > 0.0 else t


@numba.njit(cache=True)
def _script_jump(wps: Vec, base: int, k: int, t0: float, t1: float) -> float:
    """The last time in ``(t0, t1]`` at which the script jumps (a wrap of the period, or
    two key frames at one time), or -1."""
    period = wps[base + k, 1]
    times = wps[base + k : base + 2 * k, 0]
    last = -1.0
    if period > 0.0:
        m = math.floor(t1 / period)
        if m * period > t0:
            last = m * period
    tau0, tau1 = _script_time(wps, base, k, t0), _script_time(wps, base, k, t1)
    lo = max(int(np.searchsorted(times, tau0, side="right")) - 1, 0)
    hi = min(int(np.searchsorted(times, tau1, side="right")), k - 1)
    if tau1 >= tau0:  # no wrap within: look for repeated times in (tau0, tau1]
        for j in range(lo, hi):
            if times[j] == times[j + 1] and tau0 < times[j] <= tau1:
                last = max(last, t0 + (times[j] - tau0))
    return last


@numba.njit(cache=True)
def sweep_origin(
    kind: NDArray[np.int64],
    wps: Vec,
    first: NDArray[np.int64],
    pos: Vec,
    target: NDArray[np.int64],
    ntarget: NDArray[np.int64],
) -> Vec:
    """Where each person's motion over a sub-step starts, for a swept contact check: its
    position ``pos`` at the sub-step's start, but for a scripted person that jumps in it
    (``target`` to ``ntarget``, its clock), the position just after its last jump."""
    out = pos.copy()
    for i in range(len(pos)):
        if kind[i] != SCRIPTED:
            continue
        k = (first[i + 1] - first[i]) // 2
        t0, t1 = target[i] * NS, ntarget[i] * NS
        at = _script_jump(wps, first[i], k, t0, t1)
        if at >= 0.0:
            x, y, _, _ = _script_at(wps, first[i], k, _script_time(wps, first[i], k, at))
            out[i, 0], out[i, 1] = x, y
    return out


def scripted_position(
    times: Sequence[float], waypoints: Sequence[tuple[float, float]], period: float, t: float
) -> tuple[float, float]:
    """The position at time ``t`` of a script of key frames (see the module docstring).

    Examples
    --------
    >>> keys = ((0.0, 0.0), (2.0, 0.0), (2.0, 4.0))
    >>> [scripted_position((1, 3, 5), keys, 0.0, t) for t in (0.0, 2.0, 4.0, 9.0)]
    [(0.0, 0.0), (1.0, 0.0), (2.0, 2.0), (2.0, 4.0)]
    >>> scripted_position((1, 3, 5), keys, 6.0, 8.0)  # 8 s wraps to 2 s
    (1.0, 0.0)
    """
    k = len(times)
    wps = np.array([*waypoints, *((float(s), float(period)) for s in times)], dtype=np.float64)
    x, y, _, _ = _script_at(wps.reshape(-1, 2), 0, k, _script_time(wps, 0, k, float(t)))
    return float(x), float(y)


def check_substep(crowd: Crowd, period: float, substeps: int) -> None:
    """Refuse a control ``period`` (of ``substeps`` physics sub-steps) in which a bouncing
    person moves more than its radius in a sub-step: a wall's reflection sees it only
    within its radius, so it could step through the wall.

    Examples
    --------
    >>> check_substep(Crowd((Pedestrian("bounce", (1.0, 1.0), velocity=(3.0, 0.0)),)), 1.0, 5)
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: drive.rate: pedestrians[0] (bounce, 3 m/s) moves 0.6 m in a physics sub-step of 0.2 s, more than its radius 0.25 m (it could pass through a wall): drive.rate must be at least 3 Hz
    """  # noqa: E501
    sub = period / substeps
    for i, p in enumerate(crowd.people):
        v = math.hypot(*p.velocity)
        if p.kind == "bounce" and v * sub > p.radius:
            need = math.ceil(v / p.radius / substeps)
            raise ParameterError(
                f"drive.rate: pedestrians[{i}] (bounce, {v:g} m/s) moves {v * sub:.3g} m "
                f"in a physics sub-step of {sub:g} s, more than its radius {p.radius:g} m "
                f"(it could pass through a wall): drive.rate must be at least {need} Hz"
            )


@numba.njit(cache=True)
def _repulsion(
    rx: float, ry: float, bodies: float, bvx: float, bvy: float, prm: Vec
) -> tuple[float, float]:
    """``-grad V0 exp(-b / sigma)`` at ``r = r_a - r_b`` (shortened by ``bodies``, the two
    radii) for a person b walking at bv."""
    d0 = math.hypot(rx, ry)
    if d0 == 0.0:
        return 0.0, 0.0
    shrink = max(d0 - bodies, 1e-3) / d0
    rx, ry = rx * shrink, ry * shrink
    s = math.hypot(bvx, bvy) * prm[3]
    ex, ey = (bvx / math.hypot(bvx, bvy), bvy / math.hypot(bvx, bvy)) if s > 0.0 else (0.0, 0.0)
    d1 = math.hypot(rx, ry)
    qx, qy = rx - s * ex, ry - s * ey
    d2 = math.hypot(qx, qy)
    b2 = (d1 + d2) ** 2 - s * s
    if d1 == 0.0 or d2 == 0.0 or b2 <= 0.0:
        return 0.0, 0.0
    b = 0.5 * math.sqrt(b2)
    k = prm[1] / prm[2] * math.exp(-b / prm[2]) * (d1 + d2) / (4.0 * b)
    return k * (rx / d1 + qx / d2), k * (ry / d1 + qy / d2)


@numba.njit(cache=True)
def _weight(ex: float, ey: float, fx: float, fy: float, prm: Vec) -> float:
    """1 for a force whose source lies within phi of the walking direction, else c."""
    return 1.0 if -(ex * fx + ey * fy) >= math.hypot(fx, fy) * prm[6] else prm[7]


@numba.njit(cache=True)
def _social(
    w: Packed,
    i: int,
    radius: Vec,
    pos: Vec,
    vel: Vec,
    gx: float,
    gy: float,
    v0: float,
    robot: Vec,
    sees_robot: bool,
    prm: Vec,
    ids: NDArray[np.int64],
    dist: Vec,
    qx: Vec,
    qy: Vec,
    buf: NDArray[np.int64],
) -> tuple[float, float]:
    """The social force on person ``i`` walking to (gx, gy)."""
    px, py = pos[i, 0], pos[i, 1]
    d = math.hypot(gx - px, gy - py)
    ex, ey = ((gx - px) / d, (gy - py) / d) if d > 0.0 else (0.0, 0.0)
    ax = (v0 * ex - vel[i, 0]) / prm[0]
    ay = (v0 * ey - vel[i, 1]) / prm[0]
    for j in range(len(pos) + (1 if sees_robot else 0)):
        if j == i:
            continue
        if j < len(pos):
            fx, fy = _repulsion(
                px - pos[j, 0], py - pos[j, 1], radius[i] + radius[j], vel[j, 0], vel[j, 1], prm
            )
        else:
            fx, fy = _repulsion(
                px - robot[0], py - robot[1], radius[i] + robot[4], robot[2], robot[3], prm
            )
        wt = _weight(ex, ey, fx, fy, prm)
        ax += wt * fx
        ay += wt * fy
    k = packed_near(w, px, py, prm[9], ids, dist, qx, qy, buf)
    for j in range(k):
        if dist[j] > 0.0:
            gap = max(dist[j] - radius[i], 1e-3)
            m = prm[4] / prm[5] * math.exp(-gap / prm[5]) / dist[j]
            fx, fy = m * (px - qx[j]), m * (py - qy[j])
            wt = _weight(ex, ey, fx, fy, prm)
            ax += wt * fx
            ay += wt * fy
    return ax, ay


@numba.njit(cache=True)
def _orca_agents(kind: NDArray[np.int64], radius: Vec, pos: Vec, vel: Vec, robot: Vec) -> Vec:
    """The discs the orca people avoid, rows ``x, y, vx, vy, radius`` (ORCA's radii): the
    people, then the robot (empty when no one walks by ORCA)."""
    n = len(pos)
    if not np.any(kind == ORCA):
        return np.empty((0, 5))
    out = np.empty((n + 1, 5))
    out[:n, :2] = pos
    out[:n, 2:4] = vel
    out[:n, 4] = radius + ORCA_PEOPLE[4]
    out[n, :4] = robot[:4]
    out[n, 4] = robot[4] + ORCA_PEOPLE[4]
    return out


@numba.njit(cache=True)
def _orca_person(
    w: Packed,
    i: int,
    agents: Vec,
    sees_robot: bool,
    gx: float,
    gy: float,
    last: bool,
    speed: float,
    dt: float,
    scratch: tuple[NDArray[np.int64], Vec, Vec, Vec, NDArray[np.int64]],
) -> tuple[float, float]:
    """The ORCA velocity of person ``i`` (row ``i`` of :func:`_orca_agents`) walking to
    (gx, gy), its last waypoint when ``last``."""
    ids, dist, qx, qy, buf = scratch
    px, py = agents[i, 0], agents[i, 1]
    dx, dy = gx - px, gy - py
    d = math.hypot(dx, dy)
    scale = 0.0 if d == 0.0 else speed / d
    if last:  # CrowdNav: (goal - p) per second, slowing into the goal
        scale = min(scale, 1.0)
    reach = ORCA_PEOPLE[3] * speed + agents[i, 4]
    k = packed_near(w, px, py, reach, ids, dist, qx, qy, buf)
    walls = np.zeros((k, 3))
    walls[:, 0] = qx[:k]
    walls[:, 1] = qy[:k]
    others = agents[: len(agents) - (0 if sees_robot else 1)]
    return orca_velocity(
        px,
        py,
        agents[i, 2],
        agents[i, 3],
        agents[i, 4],
        speed,
        dx * scale,
        dy * scale,
        others,
        i,
        walls,
        ORCA_PEOPLE[0],
        int(ORCA_PEOPLE[1]),
        ORCA_PEOPLE[2],
        ORCA_PEOPLE[3],
        dt,
    )


@numba.njit(cache=True)
def _bounce(
    w: Packed,
    px: float,
    py: float,
    vx: float,
    vy: float,
    r: float,
    dt: float,
    ids: NDArray[np.int64],
    dist: Vec,
    qx: Vec,
    qy: Vec,
    buf: NDArray[np.int64],
) -> tuple[float, float, float, float]:
    nx, ny = px + vx * dt, py + vy * dt
    k = packed_near(w, nx, ny, r, ids, dist, qx, qy, buf)
    for j in range(k):
        gx, gy = nx - qx[j], ny - qy[j]
        g = math.hypot(gx, gy)
        if g > 0.0:
            gx, gy = gx / g, gy / g
            dot = vx * gx + vy * gy
            if dot < 0.0:  # moving into this wall: reflect, and stay put this step
                vx, vy = vx - 2.0 * dot * gx, vy - 2.0 * dot * gy
                nx, ny = px, py
    return nx, ny, vx, vy


@numba.njit(cache=True)
def step_people(
    w: Packed,
    kind: NDArray[np.int64],
    radius: Vec,
    speed: Vec,
    wps: Vec,
    first: NDArray[np.int64],
    pos: Vec,
    vel: Vec,
    target: NDArray[np.int64],
    robot: Vec,
    sees_robot: NDArray[np.bool_],
    dt: float,
    prm: Vec,
) -> tuple[Vec, Vec, NDArray[np.int64]]:
    """The crowd ``dt`` seconds later (new arrays; the inputs are not changed).

    ``robot`` is ``[x, y, vx, vy, radius]`` (world frame): the social and orca people
    whose ``sees_robot`` ``(N,)`` is true avoid it too.
    """
    m = max(w.obstacles, 1)
    scratch = (np.empty(m, dtype=np.int64), np.empty(m), np.empty(m), np.empty(m), part_buffer(w))
    return people_step(
        w, kind, radius, speed, wps, first, pos, vel, target, robot, sees_robot, dt, prm, scratch
    )


@numba.njit(cache=True)
def people_step(
    w: Packed,
    kind: NDArray[np.int64],
    radius: Vec,
    speed: Vec,
    wps: Vec,
    first: NDArray[np.int64],
    pos: Vec,
    vel: Vec,
    target: NDArray[np.int64],
    robot: Vec,
    sees_robot: NDArray[np.bool_],
    dt: float,
    prm: Vec,
    scratch: tuple[NDArray[np.int64], Vec, Vec, Vec, NDArray[np.int64]],
) -> tuple[Vec, Vec, NDArray[np.int64]]:
    """:func:`step_people` with the caller's scratch arrays (room for every obstacle, and
    the candidate parts of a query: :func:`iapf.world.queries.part_buffer`)."""
    ids, dist, qx, qy, buf = scratch
    n = len(pos)
    npos, nvel, ntarget = pos.copy(), vel.copy(), target.copy()
    agents = _orca_agents(kind, radius, pos, vel, robot)
    for i in range(n):
        if kind[i] == 0:
            npos[i, 0], npos[i, 1], nvel[i, 0], nvel[i, 1] = _bounce(
                w, pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1], radius[i], dt, ids, dist, qx, qy, buf
            )
            continue
        count = first[i + 1] - first[i]
        if kind[i] == SCRIPTED:
            k = count // 2
            ntarget[i] = target[i] + np.int64(round(dt / NS))
            tau = _script_time(wps, first[i], k, ntarget[i] * NS)
            npos[i, 0], npos[i, 1], nvel[i, 0], nvel[i, 1] = _script_at(wps, first[i], k, tau)
            continue
        g = first[i] + target[i]
        gx, gy = wps[g, 0], wps[g, 1]
        if kind[i] == 1:
            d = math.hypot(gx - pos[i, 0], gy - pos[i, 1])
            if d <= speed[i] * dt:  # arrive, and turn towards the next waypoint
                npos[i, 0], npos[i, 1] = gx, gy
                ntarget[i] = (target[i] + 1) % count
                if count == 1:  # a walk to one point ends there: the person stands
                    nvel[i, 0], nvel[i, 1] = 0.0, 0.0
            else:
                nvel[i, 0], nvel[i, 1] = (
                    speed[i] * (gx - pos[i, 0]) / d,
                    speed[i] * (gy - pos[i, 1]) / d,
                )
                npos[i, 0], npos[i, 1] = pos[i, 0] + nvel[i, 0] * dt, pos[i, 1] + nvel[i, 1] * dt
            continue
        if kind[i] == ORCA:
            last = target[i] == count - 1
            nvel[i, 0], nvel[i, 1] = _orca_person(
                w, i, agents, sees_robot[i], gx, gy, last, speed[i], dt, scratch
            )
            npos[i, 0], npos[i, 1] = pos[i, 0] + nvel[i, 0] * dt, pos[i, 1] + nvel[i, 1] * dt
            if not last and math.hypot(gx - npos[i, 0], gy - npos[i, 1]) <= radius[i]:
                ntarget[i] = target[i] + 1
            continue
        ax, ay = _social(
            w,
            i,
            radius,
            pos,
            vel,
            gx,
            gy,
            speed[i],
            robot,
            sees_robot[i],
            prm,
            ids,
            dist,
            qx,
            qy,
            buf,
        )
        vx, vy = vel[i, 0] + ax * dt, vel[i, 1] + ay * dt
        cap = prm[8] * speed[i]
        s = math.hypot(vx, vy)
        if s > cap:
            vx, vy = vx * cap / s, vy * cap / s
        nvel[i, 0], nvel[i, 1] = vx, vy
        npos[i, 0], npos[i, 1] = pos[i, 0] + vx * dt, pos[i, 1] + vy * dt
        if math.hypot(gx - npos[i, 0], gy - npos[i, 1]) <= prm[10]:
            ntarget[i] = (target[i] + 1) % count
    return npos, nvel, ntarget


def random_pedestrians(
    world: Packed,
    bounds: tuple[float, float, float, float],
    count: int,
    seed: int,
    keep_away: Sequence[tuple[float, float]] = (),
    *,
    radius: float = 0.25,
) -> tuple[Pedestrian, ...]:
    """``count`` social pedestrians walking back and forth between two seeded points in
    sight of each other, on free floor, at least 1.5 m from each point of ``keep_away``
    and starting at least 1 m from each other.

    The first point is drawn uniformly over ``bounds``, the second from it: a uniform
    direction and a length of 2 to 8 m (two independent uniform points on an indoor floor
    of small rooms are rarely in sight of each other: 10 people found no room on one
    random floor in four). The walk keeps ``WALK_GAP`` (0.5 m) from every wall: with the
    published wall repulsion a person cannot pass a door narrower than about 2 m straight
    on (1.4 m wide, the two posts push back 3.1 m/s^2 against a drive of 2.4 m/s^2 0.4 m
    before it), so a walk through a door ends with the person standing in front of it
    for good, and the door shut for the robot: an artefact of the model, not a crowd.

    Examples
    --------
    >>> from iapf.world.shapes import ShapeWorld
    >>> people = random_pedestrians(ShapeWorld((10.0, 10.0)).arrays, (0, 0, 10, 10), 2, 7)
    >>> len(people), people[0].kind, people == random_pedestrians(
    ...     ShapeWorld((10.0, 10.0)).arrays, (0, 0, 10, 10), 2, 7)
    (2, 'social', True)
    """
    count = int(check_value("pedestrians", count, DRIVE_RANGES["pedestrians"]))
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = bounds
    people: list[Pedestrian] = []
    for _ in range(400 * max(count, 1)):
        if len(people) == count:
            break
        a = rng.uniform((x0, y0), (x1, y1))
        heading, length = rng.uniform(-math.pi, math.pi), rng.uniform(2.0, 8.0)
        b = a + length * np.array([math.cos(heading), math.sin(heading)])
        if not (x0 <= b[0] <= x1 and y0 <= b[1] <= y1):
            continue
        gap = packed_segment_clearance(world, a[0], a[1], b[0], b[1], 1.0) - radius
        ok = gap >= WALK_GAP
        ok = ok and all(math.hypot(a[0] - k[0], a[1] - k[1]) >= 1.5 for k in keep_away)
        # nobody starts inside or against someone else
        ok = ok and all(math.hypot(a[0] - q.start[0], a[1] - q.start[1]) >= 1.0 for q in people)
        if ok:
            speed = float(np.clip(rng.normal(1.2, 0.2), 0.6, 1.6))
            people.append(
                Pedestrian(
                    "social",
                    (float(a[0]), float(a[1])),
                    waypoints=((float(b[0]), float(b[1])), (float(a[0]), float(a[1]))),
                    speed=speed,
                    radius=radius,
                )
            )
    if len(people) < count:
        raise ParameterError(
            f"found room for only {len(people)} of {count} pedestrians (each walk at least "
            f"{WALK_GAP} m from the walls, starts 1 m apart and 1.5 m from the robot's start "
            "and goal): ask for fewer"
        )
    return tuple(people)
