"""``dwa``: the Dynamic Window Approach (D. Fox, W. Burgard, S. Thrun, "The dynamic window
approach to collision avoidance", IEEE Robotics & Automation Magazine 4(1), 1997), as
Nav2's DWB and PythonRobotics do it.

Each control step samples ``v_samples x w_samples`` commands in the window the robot can
reach within ``window_time`` (for a holonomic robot: ``(vx, vy)`` pairs), simulates each
for ``sim_time`` seconds in steps of ``sim_dt`` under the acceleration limits (DWB's
trajectory generator), and scores the survivors with critics: obstacle (rejects a
trajectory whose footprint comes within ``margin`` of a laser point, or within 0.9 of
the present clearance when that is smaller, but never within half the margin; otherwise
``max(0, safe - clearance) / safe``), path distance (metres from the end pose to the
plan), goal distance (metres from the end pose to the carrot: the plan's point ``carrot``
metres ahead), heading (radians between the end heading and the direction to the carrot)
and speed (``1 - v / v_max``).
Weights (ours): obstacle 0.5, path 1, goal 1.5, heading 0.6, speed 0.8, the carrot 1.5 m
ahead — obstacle weight and carrot chosen on 50 BARN worlds (0, 6, ..., 294) among 0.5 or
2 and 1.5 or 2.5 m, as the largest mean score without a collision (the weights first
chosen on the built-in scenarios, obstacle 2 and 2.5 m, stopped in front of BARN's gaps
on 60 % of those worlds: stopping cost less than passing 0.1 m from a post). No
surviving trajectory: stop and report ``blocked``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numba
import numpy as np
from numpy.typing import NDArray

from ..core_robot import ParameterError
from ..footprint import footprint_gap_cs
from ..messages import Command, ControllerProblem, Scan, Tracks, Twist, scan_points
from ..ranges import Range
from ..robot import RobotModel, integrate, limit_velocity
from .base import check_params, configure, stop
from .common import PathFollower
from .points import DistanceGrid, distance_grid, grid_clearance

__all__ = ["DWAParams", "DWAController", "make_dwa", "local_points"]

Vec = NDArray[np.float64]
MAX_ROLLOUT = 1_000_000  # simulated states per control step (the defaults: 20 * 20 * 17)
MAX_REACH = 20.0  # metres: v_max * sim_time, the half-width of a step's distance grid


@dataclass(frozen=True)
class DWAParams:
    """Parameters of ``dwa`` (DWB's sampling: 20 x 20; our weights).

    Examples
    --------
    >>> p = DWAParams()
    >>> p.v_samples * p.w_samples, p.sim_time, p.RANGES["w_obstacle"].text()
    (400, 1.7, '[0, 1e+06]')
    """

    v_samples: int = 20
    w_samples: int = 20
    window_time: float = 0.25
    sim_time: float = 1.7
    sim_dt: float = 0.1
    safe: float = 0.5
    margin: float = 0.05
    carrot: float = 1.5
    w_obstacle: float = 0.5
    w_path: float = 1.0
    w_goal: float = 1.5
    w_heading: float = 0.6
    w_speed: float = 0.8
    point_spacing: float = 0.1

    RANGES: ClassVar[dict[str, Range]] = {
        "v_samples": Range(2, 200, integer=True),
        "w_samples": Range(2, 200, integer=True),
        "window_time": Range(0.0, 10.0, unit="s"),
        "sim_time": Range(1e-3, 10.0, unit="s"),
        "sim_dt": Range(1e-3, 1.0, unit="s"),
        "safe": Range(0.0, 10.0, unit="m"),
        "margin": Range(0.0, 10.0, unit="m"),
        "carrot": Range(0.01, 100.0, unit="m"),
        "w_obstacle": Range(0.0, 1e6),
        "w_path": Range(0.0, 1e6),
        "w_goal": Range(0.0, 1e6),
        "w_heading": Range(0.0, 1e6),
        "w_speed": Range(0.0, 1e6),
        "point_spacing": Range(0.0, 10.0, unit="m"),
    }

    def __post_init__(self) -> None:
        check_params(self)
        if self.sim_time < self.sim_dt:
            raise ParameterError(
                f"sim_dt must be <= sim_time, got {self.sim_dt} and {self.sim_time}"
            )
        work = self.v_samples * self.w_samples * max(1, round(self.sim_time / self.sim_dt))
        if work > MAX_ROLLOUT:
            raise ParameterError(
                f"v_samples * w_samples * sim_time / sim_dt must be <= {MAX_ROLLOUT} "
                f"(the states one control step simulates), got {work}"
            )


@numba.njit(cache=True)
def _thin(points: Vec, x: float, y: float, reach: float, spacing: float) -> Vec:
    """Points within ``reach`` of (x, y), dropping each that lies within ``spacing`` of
    the last one kept (neighbouring beams on a wall)."""
    out = np.empty_like(points)
    k = 0
    for i in range(len(points)):
        if math.hypot(points[i, 0] - x, points[i, 1] - y) > reach:
            continue
        if (
            k > 0
            and math.hypot(points[i, 0] - out[k - 1, 0], points[i, 1] - out[k - 1, 1]) < spacing
        ):
            continue
        out[k] = points[i]
        k += 1
    return out[:k]


def local_points(scan: Scan, pose: Vec, reach: float, spacing: float) -> Vec:
    """The laser's hits within ``reach`` of the robot, ``(M, 2)``, thinned to ``spacing``."""
    return _thin(scan_points(scan, pose), float(pose[0]), float(pose[1]), reach, spacing)


@numba.njit(cache=True)
def _clearance(points: Vec, x: float, y: float) -> float:
    best = np.inf
    for i in range(len(points)):
        best = min(best, (points[i, 0] - x) ** 2 + (points[i, 1] - y) ** 2)
    return math.sqrt(best)


@numba.njit(cache=True)
def _ramp(v: float, target: float, step: float, lo: float, hi: float) -> float:
    """``v`` moved towards ``target`` (clipped to ``[lo, hi]``) by at most ``step``."""
    t = min(max(target, lo), hi)
    return min(max(v + min(max(t - v, -step), step), lo), hi)


@numba.njit(cache=True)
def _gap(
    points: DistanceGrid, fp: Vec, radius: float, x: float, y: float, c: float, s: float
) -> float:
    """The clearance of the robot at ``(x, y)`` heading ``(c, s)``: from a disc of
    ``radius``, or from the footprint polygon ``fp`` (then ``radius`` is its circumscribed
    radius: beyond the grid's cap, farther than ``cap - radius``, the critic's zero)."""
    d = grid_clearance(points, x, y)
    if len(fp) == 0 or d >= points.cap:
        return d - radius
    return footprint_gap_cs(fp, points.points, x, y, c, s, radius, points.cap - radius)


@numba.njit(cache=True)
def _roll(
    lim: Vec,
    x: float,
    y: float,
    yaw: float,
    v: float,
    w: float,
    command: Vec,
    steps: int,
    dt: float,
    points: DistanceGrid,
    radius: float,
    margin: float,
    fp: Vec,
) -> tuple[float, float, float, float, float, float]:
    """A unicycle's trajectory under ``command`` (the ramp of :func:`limit_velocity`, each
    step along the chord at the mid-step heading, turned by rotations rather than trig):
    the end pose and velocity and the least clearance, stopping at the margin."""
    c, sn = math.cos(yaw), math.sin(yaw)
    ch, sh, turned = 1.0, 0.0, 0.0
    clear = np.inf
    for _ in range(steps):
        v = _ramp(v, command[0], lim[3] * dt, lim[1], lim[0])
        w = _ramp(w, command[2], lim[4] * dt, -lim[2], lim[2])
        if w != turned:
            ch, sh, turned = math.cos(0.5 * w * dt), math.sin(0.5 * w * dt), w
        cm, sm = c * ch - sn * sh, sn * ch + c * sh
        x, y = x + v * dt * cm, y + v * dt * sm
        c, sn = cm * ch - sm * sh, sm * ch + cm * sh
        clear = min(clear, _gap(points, fp, radius, x, y, c, sn))
        if clear <= margin:
            break
    return x, y, math.atan2(sn, c), v, w, clear


@numba.njit(cache=True)
def _score(
    lim: Vec,
    radius: float,
    pose: Vec,
    vel: Vec,
    samples: Vec,
    steps: int,
    sim_dt: float,
    points: DistanceGrid,
    path: Vec,
    carrot: Vec,
    wts: Vec,
    safe: float,
    margin: float,
    fp: Vec,
) -> Vec:
    """The cost of each sampled command (``inf``: its trajectory meets an obstacle).
    Clearances come from ``points`` (exact below its cap, ``radius + safe``: farther
    obstacles cost nothing)."""
    costs = np.empty(len(samples))
    # already within the margin (a door post): reject only what comes closer still, but
    # never closer than half the margin (0.9 of the clearance, step after step, would let
    # the robot creep onto the post)
    now = _gap(points, fp, radius, pose[0], pose[1], math.cos(pose[2]), math.sin(pose[2]))
    margin = max(min(margin, 0.9 * now), 0.5 * margin)
    for s in range(len(samples)):
        v = vel.copy()
        x, y, yaw = pose[0], pose[1], pose[2]
        clear = np.inf
        if lim[5] == 0.0:
            x, y, yaw, v[0], v[2], clear = _roll(
                lim, x, y, yaw, v[0], v[2], samples[s], steps, sim_dt, points, radius, margin, fp
            )
        else:
            for _ in range(steps):
                v = limit_velocity(lim, v, samples[s], sim_dt)
                x, y, yaw = integrate(x, y, yaw, v[0], v[1], v[2], sim_dt)
                clear = min(clear, _gap(points, fp, radius, x, y, math.cos(yaw), math.sin(yaw)))
                if clear <= margin:
                    break
        if clear <= margin:
            costs[s] = np.inf
            continue
        path_d = _clearance(path, x, y)
        goal_d = math.hypot(carrot[0] - x, carrot[1] - y)
        if lim[5] != 0.0:  # holonomic: the direction of motion is the heading
            c, sn = math.cos(yaw), math.sin(yaw)
            yaw = math.atan2(v[0] * sn + v[1] * c, v[0] * c - v[1] * sn) if v[0] or v[1] else yaw
        head = math.atan2(carrot[1] - y, carrot[0] - x) - yaw
        head = abs(math.pi - (math.pi - head) % (2.0 * math.pi))
        speed = 1.0 - math.hypot(samples[s, 0], samples[s, 1]) / lim[0]
        obstacle = max(0.0, safe - clear) / safe
        costs[s] = (
            wts[0] * obstacle + wts[1] * path_d + wts[2] * goal_d + wts[3] * head + wts[4] * speed
        )
    return costs


@numba.njit(cache=True)
def _linspace(start: float, stop: float, num: int) -> Vec:
    """``numpy.linspace(start, stop, num)``, the same numbers (``k * step + start``, the
    last ``stop``), without numpy's per-call work: the window is sampled every step."""
    out = np.empty(num)
    div = num - 1
    delta = stop - start
    if div > 0:
        step = delta / div
        for k in range(num):
            out[k] = (k / div) * delta + start if step == 0.0 else k * step + start
        out[num - 1] = stop
    else:
        for k in range(num):
            out[k] = k * delta + start
    return out


@numba.njit(cache=True)
def _window(v: Vec, w: Vec) -> Vec:
    """The unicycle's samples ``(len(v) * len(w), 3)``: every ``(v, 0, w)``, ``v`` major."""
    out = np.empty((len(v) * len(w), 3))
    for i in range(len(v)):
        for j in range(len(w)):
            k = i * len(w) + j
            out[k, 0], out[k, 1], out[k, 2] = v[i], 0.0, w[j]
    return out


class DWAController:
    """Dynamic Window Approach over the laser's points and the global plan."""

    def __init__(self, robot: RobotModel, dt: float, params: DWAParams) -> None:
        self.name = "dwa"
        self.robot, self.dt, self.params = robot, float(dt), params
        self.follower = PathFollower()
        p = params
        self._weights = np.array([p.w_obstacle, p.w_path, p.w_goal, p.w_heading, p.w_speed])
        self.target: Vec | None = None

    def reset(self) -> None:
        self.follower.set_path(np.empty((0, 2)))
        self.target = None

    def set_plan(self, path: Vec) -> None:
        self.follower.set_path(path)

    def _samples(self, vel: Vec) -> Vec:
        m, p, t = self.robot, self.params, self.params.window_time
        if m.holonomic:
            a = np.linspace(vel[0] - m.a_max * t, vel[0] + m.a_max * t, p.v_samples)
            b = np.linspace(vel[1] - m.a_max * t, vel[1] + m.a_max * t, p.w_samples)
            grid = np.stack(np.meshgrid(a, b, indexing="ij"), axis=-1).reshape(-1, 2)
            speed = np.hypot(grid[:, 0], grid[:, 1])
            grid = grid[speed <= m.v_max + 1e-9]
            return np.column_stack([grid, np.zeros(len(grid))])
        v = _linspace(
            max(m.v_min, vel[0] - m.a_max * t), min(m.v_max, vel[0] + m.a_max * t), p.v_samples
        )
        w = _linspace(
            max(-m.omega_max, vel[2] - m.alpha_max * t),
            min(m.omega_max, vel[2] + m.alpha_max * t),
            p.w_samples,
        )
        return _window(v, w)

    def compute_velocity_commands(
        self, pose: Vec, velocity: Twist, scan: Scan, tracks: Tracks | None = None
    ) -> Command:
        if self.follower.empty:
            return stop()
        p, m = self.params, self.robot
        pose = np.asarray(pose, dtype=np.float64)
        self.follower.advance(pose[:2])
        carrot = self.follower.carrot(pose[:2], p.carrot)
        self.target = carrot
        i = self.follower.index
        stop_at = int(np.searchsorted(self.follower.along, self.follower.along[i] + 2 * p.carrot))
        path = np.ascontiguousarray(self.follower.path[i : max(stop_at, i + 1)])
        outer = m.circumscribed_radius  # the radius for a disc; a polygon is checked as such
        reach = m.v_max * p.sim_time + outer + p.safe
        hits = local_points(scan, pose, reach, p.point_spacing)
        span = m.v_max * p.sim_time + 0.1  # the trajectories stay within it
        points = distance_grid(hits, float(pose[0]), float(pose[1]), span, outer + p.safe)
        samples = self._samples(velocity.as_array())
        costs = _score(
            m.limits(),
            outer,
            pose,
            velocity.as_array(),
            samples,
            max(1, round(p.sim_time / p.sim_dt)),
            p.sim_dt,
            points,
            path,
            carrot,
            self._weights,
            p.safe,
            p.margin,
            np.ascontiguousarray(m.vertices),
        )
        best = int(np.argmin(costs))
        if not np.isfinite(costs[best]):
            return stop(ControllerProblem.BLOCKED)
        c = samples[best]
        return Command(Twist(float(c[0]), float(c[1]), float(c[2])))


def make_dwa(robot: RobotModel, dt: float, overrides: Mapping[str, Any]) -> DWAController:
    """The ``dwa`` controller.

    Examples
    --------
    >>> make_dwa(RobotModel(), 0.05, {"sim_time": 2.0}).params.sim_time
    2.0
    """
    params = configure(DWAParams(), overrides, "dwa")
    if robot.v_max * params.sim_time > MAX_REACH:
        raise ParameterError(
            f"sim_time * robot.v_max must be <= {MAX_REACH:g} m (the reach of the simulated "
            f"trajectories), got {params.sim_time} * {robot.v_max}"
        )
    return DWAController(robot, dt, params)
