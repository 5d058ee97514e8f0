"""``mppi``: Nav2's Model Predictive Path Integral controller (``nav2_mppi_controller``,
github:ros-navigation/navigation2, Apache-2.0; G. Williams et al., "Information theoretic
MPC for model-based reinforcement learning", ICRA 2017), with its defaults and its
README's critics.

Each control step, as its optimizer does (``src/optimizer.cpp``): the state's speed is the
last command as reached from the measured velocity within one control period; ``batch_size``
sequences of ``time_steps`` controls are sampled around the present control sequence
(Gaussian noise of ``vx_std``, ``wz_std`` — and ``vy_std`` for the holonomic robot — from a
seeded generator, :meth:`MPPIController.reset` restarts it), rolled out through the motion
model (DiffDrive: ``vx, wz``; Omni: ``vx, vy, wz``) within the robot's acceleration limits,
scored by the critics, and the sequence becomes their softmax-weighted mean (``temperature``,
with the control cost ``gamma``), smoothed by the Savitzky-Golay filter and clipped to the
robot's limits; the command is its second point, and the sequence shifts by one step.
When every sampled trajectory collides, or the optimal one does within
``collision_lookahead_time``, the optimizer resets and tries again (``retry_attempt_limit``),
then the robot stops and reports ``blocked``.

Critics (the README's set, with the weights of its example configuration, which
``nav2_bringup``'s ``nav2_params.yaml`` ships): Constraint, Cost (over a costmap of the
scan's points, priced as Nav2's inflation layer with ``nav2_params.yaml``'s local costmap
inflation: radius 0.7 m, scaling 3.0), Goal, GoalAngle, PathAlign, PathFollow, PathAngle,
PreferForward — and ours, People: the Cost critic's pricing of the people where the tracks
predict each at each step (:func:`~iapf.online.controllers.mppi_kernels.people_critic`).

The global plan is resampled every ``path_resolution`` metres (the grid paths Nav2's
planners hand over, whose points the critics' offsets count) and cut as Nav2's path
handler cuts it: from the point nearest the robot (never going back), ``prune_distance``
metres on, within the local costmap's window.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from ..core_robot import ParameterError
from ..messages import Command, ControllerProblem, Scan, Tracks, Twist
from ..ranges import Range
from ..robot import RobotModel
from . import mppi_kernels as k
from .base import check_params, configure, stop
from .common import space
from .dwa import local_points
from .points import DistanceGrid, distance_grid

__all__ = ["MPPIParams", "MPPIController", "make_mppi"]

Vec = NDArray[np.float64]
MAX_SAMPLES = 500_000  # batch_size * time_steps: the states one iteration rolls out
MAX_REACH = 20.0  # metres: the half-width of a step's costmap (beyond it, free space)


def _weight(unit: str = "") -> Range:
    return Range(0.0, 1e6, unit=unit)


def _power() -> Range:
    return Range(1, 4, integer=True)


@dataclass(frozen=True)
class MPPIParams:
    """Parameters of ``mppi``: Nav2's defaults (``src/optimizer.cpp``, the critics' sources)
    and the weights of the README's example configuration; the robot's limits come from
    the robot model (``vx_max = v_max``, ``vx_min = v_min``, ``wz_max = omega_max``,
    ``ax_max = a_max``, ``az_max = alpha_max``).

    Scaled to our robot: ``vx_std`` and ``vy_std`` 0.4 (Nav2: 0.2 for its 0.5 m/s
    ``vx_max``; at 0.2 our 1 m/s robot tops out at 0.6 m/s on a straight plan, and the
    README asks for larger deviations for faster robots, "If you're not seeing your robot
    get to full speed, increase your std").

    Ours: ``seed`` (of the noise, drawn at every reset as Nav2 does without
    ``regenerate_noises``); the local costmap ``local_window`` (half-width) and the path
    handler's ``prune_distance`` at 3 m (Nav2: a 3 m costmap and 2 m for a 0.5 m/s robot;
    its README asks for at least the horizon at top speed, 2.8 m at 1 m/s); the people
    critic's ``people_*`` parameters.

    Examples
    --------
    >>> p = MPPIParams()
    >>> p.batch_size, p.time_steps, p.model_dt, p.temperature, p.gamma
    (1000, 56, 0.05, 0.3, 0.015)
    >>> MPPIParams(temperature=0.0)
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: mppi.temperature must lie in (0, 1000], got 0.0
    """

    # the optimizer (src/optimizer.cpp, noise_generator.cpp)
    batch_size: int = 1000
    time_steps: int = 56
    model_dt: float = 0.05
    iteration_count: int = 1
    temperature: float = 0.3
    gamma: float = 0.015
    vx_std: float = 0.4
    vy_std: float = 0.4
    wz_std: float = 0.4
    sgf_order: int = 2
    retry_attempt_limit: int = 1
    collision_lookahead_time: float = 2.0
    regenerate_noises: bool = False
    seed: int = 0
    # the path handler and the local costmap
    path_resolution: float = 0.05
    prune_distance: float = 3.0
    local_window: float = 3.0
    inflation_radius: float = 0.7
    cost_scaling_factor: float = 3.0
    # ConstraintCritic
    constraint_weight: float = 4.0
    constraint_power: int = 1
    # CostCritic
    cost_weight: float = 3.81
    cost_power: int = 1
    critical_cost: float = 300.0
    near_collision_cost: float = 253.0
    collision_cost: float = 1_000_000.0
    near_goal_distance: float = 1.0
    cost_point_step: int = 2
    # GoalCritic
    goal_weight: float = 5.0
    goal_power: int = 1
    goal_threshold: float = 1.4
    # GoalAngleCritic
    goal_angle_weight: float = 3.0
    goal_angle_power: int = 1
    goal_angle_threshold: float = 0.5
    # PathAlignCritic
    path_align_weight: float = 14.0
    path_align_power: int = 1
    path_align_threshold: float = 0.5
    path_align_offset: int = 20
    path_align_point_step: int = 4
    max_path_occupancy_ratio: float = 0.05
    # PathFollowCritic
    path_follow_weight: float = 5.0
    path_follow_power: int = 1
    path_follow_threshold: float = 1.4
    path_follow_offset: int = 5
    # PathAngleCritic (mode 0: forward preference)
    path_angle_weight: float = 2.0
    path_angle_power: int = 1
    path_angle_threshold: float = 0.5
    path_angle_offset: int = 4
    max_angle_to_furthest: float = 1.0
    # PreferForwardCritic
    prefer_forward_weight: float = 5.0
    prefer_forward_power: int = 1
    prefer_forward_threshold: float = 0.5
    # the people critic (ours)
    people_weight: float = 3.81
    people_power: int = 1
    people_critical_cost: float = 300.0
    people_influence: float = 0.7
    people_scaling: float = 3.0
    people_sigma: float = 1.0
    people_max_inflation: float = 0.5
    people_point_step: int = 2

    RANGES: ClassVar[dict[str, Range]] = {
        "batch_size": Range(2, 20_000, integer=True),
        "time_steps": Range(2, 400, integer=True),
        "model_dt": Range(1e-3, 1.0, unit="s"),
        "iteration_count": Range(1, 10, integer=True),
        "temperature": Range(0.0, 1000.0, low_open=True),
        "gamma": Range(0.0, 1000.0),
        "vx_std": Range(0.0, 10.0, low_open=True, unit="m/s"),
        "vy_std": Range(0.0, 10.0, low_open=True, unit="m/s"),
        "wz_std": Range(0.0, 20.0, unit="rad/s"),
        "sgf_order": Range(1, 2, integer=True),
        "retry_attempt_limit": Range(0, 10, integer=True),
        "collision_lookahead_time": Range(0.0, 20.0, unit="s"),
        "seed": Range(0, 2**63, high_open=True, integer=True),
        "path_resolution": Range(0.01, 1.0, unit="m"),
        "prune_distance": Range(0.1, 50.0, unit="m"),
        "local_window": Range(0.5, 20.0, unit="m"),
        "inflation_radius": Range(0.0, 10.0, low_open=True, unit="m"),
        "cost_scaling_factor": Range(0.0, 100.0),
        "constraint_weight": _weight(),
        "constraint_power": _power(),
        "cost_weight": _weight(),
        "cost_power": _power(),
        "critical_cost": _weight(),
        "near_collision_cost": Range(1.0, 253.0),
        "collision_cost": Range(0.0, 1e9),
        "near_goal_distance": Range(0.0, 50.0, unit="m"),
        "cost_point_step": Range(1, 50, integer=True),
        "goal_weight": _weight(),
        "goal_power": _power(),
        "goal_threshold": Range(0.0, 50.0, unit="m"),
        "goal_angle_weight": _weight(),
        "goal_angle_power": _power(),
        "goal_angle_threshold": Range(0.0, 50.0, unit="m"),
        "path_align_weight": _weight(),
        "path_align_power": _power(),
        "path_align_threshold": Range(0.0, 50.0, unit="m"),
        "path_align_offset": Range(0, 1000, integer=True),
        "path_align_point_step": Range(1, 50, integer=True),
        "max_path_occupancy_ratio": Range(0.0, 1.0),
        "path_follow_weight": _weight(),
        "path_follow_power": _power(),
        "path_follow_threshold": Range(0.0, 50.0, unit="m"),
        "path_follow_offset": Range(0, 1000, integer=True),
        "path_angle_weight": _weight(),
        "path_angle_power": _power(),
        "path_angle_threshold": Range(0.0, 50.0, unit="m"),
        "path_angle_offset": Range(0, 1000, integer=True),
        "max_angle_to_furthest": Range(0.0, math.pi, unit="rad"),
        "prefer_forward_weight": _weight(),
        "prefer_forward_power": _power(),
        "prefer_forward_threshold": Range(0.0, 50.0, unit="m"),
        "people_weight": _weight(),
        "people_power": _power(),
        "people_critical_cost": _weight(),
        "people_influence": Range(0.0, 10.0, unit="m"),
        "people_scaling": Range(0.0, 100.0),
        "people_sigma": Range(0.0, 10.0),
        "people_max_inflation": Range(0.0, 10.0, unit="m"),
        "people_point_step": Range(1, 50, integer=True),
    }

    def __post_init__(self) -> None:
        check_params(self, "mppi.")
        if not isinstance(self.regenerate_noises, bool):
            raise ParameterError(
                f"mppi.regenerate_noises must be true or false, got {self.regenerate_noises!r}"
            )
        if self.batch_size * self.time_steps > MAX_SAMPLES:
            raise ParameterError(
                f"mppi.batch_size * mppi.time_steps must be <= {MAX_SAMPLES} (the states one "
                f"iteration rolls out), got {self.batch_size * self.time_steps}"
            )


class MPPIController:
    """Nav2's MPPI over the laser's points, the people's tracks and the global plan."""

    def __init__(self, robot: RobotModel, dt: float, params: MPPIParams) -> None:
        self.name = "mppi"
        self.robot, self.dt, self.params = robot, float(dt), params
        # Nav2 shifts the sequence when the control period equals model_dt
        self._shift = abs(self.dt - params.model_dt) < 1e-6
        m = robot
        self._limits = np.array([m.v_max, m.v_min, m.omega_max, m.a_max, m.alpha_max])
        self._std = np.array([params.vx_std, params.vy_std if m.holonomic else 0.0, params.wz_std])
        self._path = np.empty((0, 2))
        self._start = 0
        self.target: Vec | None = None
        self.reset()

    def reset(self) -> None:
        self._path = np.empty((0, 2))
        self._start = 0
        self.target = None
        self._rng = np.random.default_rng(self.params.seed)
        self._reset_optimizer()

    def _reset_optimizer(self) -> None:
        """``Optimizer::reset``: a zero sequence and history, no last command, fresh noise."""
        p = self.params
        self._sequence = np.zeros((p.time_steps, 3))
        self._history = np.zeros((4, 3))
        self._last = Twist()
        self._noise = self._draw()
        b, t = self.params.batch_size, self.params.time_steps
        self._controls, self._v, self._xyt = (np.empty((b, t, 3)) for _ in range(3))
        self._lengths, self._costs = np.empty(b), np.empty(b)
        self._collides = np.zeros(b, dtype=np.bool_)

    def _draw(self) -> Vec:
        p = self.params
        noise = np.zeros((p.batch_size, p.time_steps, 3))
        for a in range(3):
            if self._std[a] > 0.0:
                noise[:, :, a] = self._rng.standard_normal((p.batch_size, p.time_steps))
                noise[:, :, a] *= self._std[a]
        return noise

    def set_plan(self, path: Vec) -> None:
        pts = np.ascontiguousarray(path, dtype=np.float64).reshape(-1, 2)
        self._path = space(pts, self.params.path_resolution) if len(pts) > 1 else pts
        self._start = 0

    def _local_path(self, pose: Vec) -> Vec:
        """Nav2's path handler: from the point nearest the robot (searched within the
        window's half-width along the path, never the last), ``prune_distance`` on, cut at
        the first point outside the window; the points passed are pruned."""
        p, path = self.params, self._path[self._start :]
        seg = np.hypot(*np.diff(path, axis=0).T) if len(path) > 1 else np.zeros(0)
        along = np.concatenate([[0.0], np.cumsum(seg)])
        upper = int(np.searchsorted(along, p.local_window, side="right")) + 1
        d = np.hypot(path[:upper, 0] - pose[0], path[:upper, 1] - pose[1])
        closest = int(np.argmin(d))
        if len(path) > 1 and closest == len(path) - 1:
            closest -= 1
        end = int(np.searchsorted(along, along[closest] + p.prune_distance, side="right"))
        local = path[closest : max(end, closest + 1)]
        outside = np.flatnonzero(
            (np.abs(local[:, 0] - pose[0]) > p.local_window)
            | (np.abs(local[:, 1] - pose[1]) > p.local_window)
        )
        if len(outside):
            local = local[: max(int(outside[0]), 1)]
        self._start += closest
        return np.ascontiguousarray(local)

    def _people(self, tracks: Tracks | None, now: float) -> tuple[Vec, Vec]:
        """Each person's predicted centre ``(T, N, 2)`` at each trajectory point's time and
        the distance below which the robot overlaps them ``(T, N)``: the radii plus
        ``people_sigma`` standard deviations of the predicted position (the mean of the
        two axes' variances of a constant-velocity motion), at most
        ``people_max_inflation``."""
        p = self.params
        if tracks is None or len(tracks) == 0:
            return np.zeros((p.time_steps, 0, 2)), np.zeros((p.time_steps, 0))
        tau = now - tracks.time + p.model_dt * np.arange(1, p.time_steps + 1)
        centres = tracks.position[None] + tau[:, None, None] * tracks.velocity[None]
        c = tracks.covariance
        pos = c[:, 0, 0] + c[:, 1, 1]
        cross = c[:, 0, 2] + c[:, 1, 3]
        vel = c[:, 2, 2] + c[:, 3, 3]
        var = 0.5 * (pos[None] + 2 * tau[:, None] * cross[None] + tau[:, None] ** 2 * vel[None])
        grow = np.minimum(p.people_sigma * np.sqrt(np.maximum(var, 0.0)), p.people_max_inflation)
        reach = self.robot.circumscribed_radius + tracks.radius[None] + grow
        return np.ascontiguousarray(centres), np.ascontiguousarray(reach)

    def compute_velocity_commands(
        self, pose: Vec, velocity: Twist, scan: Scan, tracks: Tracks | None = None
    ) -> Command:
        if len(self._path) == 0:
            return stop()
        p, m = self.params, self.robot
        pose = np.asarray(pose, dtype=np.float64)
        # the speed one control period on, towards the last command (Optimizer::prepare)
        speed = m.limit(velocity, self._last, self.dt).as_array()
        path = self._local_path(pose)
        seg = np.hypot(*np.diff(path, axis=0).T) if len(path) > 1 else np.zeros(0)
        along = np.ascontiguousarray(np.concatenate([[0.0], np.cumsum(seg)]))
        # the trajectories at top speed stay within it (beyond, the costmap is free)
        span = min(max(m.v_max * p.time_steps * p.model_dt, p.prune_distance) + 0.3, MAX_REACH)
        hits = local_points(scan, pose, span + p.inflation_radius, p.path_resolution)
        grid = distance_grid(hits, float(pose[0]), float(pose[1]), span, p.inflation_radius)
        valid = k.clear_of(grid, path, m.radius)
        people, reach = self._people(tracks, scan.time)
        tail = path[-1] - path[-2] if len(path) > 1 else self._path[-1] - pose[:2]
        goal_yaw = math.atan2(tail[1], tail[0]) if np.any(tail) else float(pose[2])
        attempts = 0
        while True:
            furthest, fail = self._optimize(
                pose, speed, path, along, float(along[-1]), valid, grid, people, reach, goal_yaw
            )
            if not fail:
                fail = self._optimal_collides(pose, grid)
            if not fail:
                break
            self._reset_optimizer()
            attempts += 1
            if attempts > p.retry_attempt_limit:
                return stop(ControllerProblem.BLOCKED)
        self.target = path[min(furthest + p.path_follow_offset, len(path) - 1)].copy()
        u = self._sequence[1 if self._shift else 0]
        self._last = Twist(float(u[0]), float(u[1]) if m.holonomic else 0.0, float(u[2]))
        if self._shift:
            self._sequence[:-1] = self._sequence[1:].copy()
        return Command(self._last)

    def _optimal_collides(self, pose: Vec, grid: DistanceGrid) -> bool:
        """The trajectory validator: the optimal trajectory's centre within the radius of a
        hit within ``collision_lookahead_time``."""
        p = self.params
        n = min(int(p.collision_lookahead_time / p.model_dt), p.time_steps)
        poses = k.integrate_sequence(pose, self._sequence, p.model_dt)
        return not bool(np.all(k.clear_of(grid, poses[:n], self.robot.circumscribed_radius)))

    def _optimize(
        self,
        pose: Vec,
        speed: Vec,
        path: Vec,
        along: Vec,
        length: float,
        valid: NDArray[np.bool_],
        grid: DistanceGrid,
        people: Vec,
        reach: Vec,
        goal_yaw: float,
    ) -> tuple[int, bool]:
        """``Optimizer::optimize``: the furthest path point reached and whether every
        sampled trajectory collided (in the last iteration)."""
        p, m = self.params, self.robot
        holo = m.holonomic
        furthest, fail = -1, False
        v, xyt, controls, costs = self._v, self._xyt, self._controls, self._costs
        for _ in range(p.iteration_count):
            seq = self._sequence
            if self._shift:  # the first point is now
                seq[0] = speed if holo else (speed[0], 0.0, speed[2])
            else:
                k.constrain_sequence(seq[:1], speed, self._limits, self.dt, p.model_dt, holo, False)
            k.rollout(
                pose, speed, self._noise, seq, p.model_dt, self._limits[3:], holo, controls, v,
                xyt, self._lengths,
            )  # fmt: skip
            if p.regenerate_noises:
                self._noise = self._draw()
            costs[:] = 0.0
            if furthest < 0:
                furthest = k.furthest_reached(xyt, self._lengths, path, along)
            fail = self._score(
                xyt, v, costs, self._collides, pose, path, along, length, valid, grid, people,
                reach, goal_yaw, furthest,
            )  # fmt: skip
            self._sequence = k.softmax_update(
                costs, controls, seq, self._std, p.gamma, p.temperature, holo
            )
            k.savitzky_golay(self._sequence, self._history, p.sgf_order, int(self._shift))
            k.constrain_sequence(
                self._sequence, speed, self._limits, self.dt, p.model_dt, holo, self._shift
            )
        return furthest, fail

    def _score(
        self,
        xyt: Vec,
        v: Vec,
        costs: Vec,
        collides: NDArray[np.bool_],
        pose: Vec,
        path: Vec,
        along: Vec,
        length: float,
        valid: NDArray[np.bool_],
        grid: DistanceGrid,
        people: Vec,
        reach: Vec,
        goal_yaw: float,
        furthest: int,
    ) -> bool:
        """Every critic's cost added to ``costs``; True when every trajectory collides."""
        p, m, dt = self.params, self.robot, self.params.model_dt
        body = m.circumscribed_radius  # a footprint's every corner, as it turns
        vx_min = -m.v_max if m.holonomic else m.v_min
        k.constraint_critic(
            v, dt, m.v_max, vx_min, m.holonomic, p.constraint_weight, p.constraint_power, costs
        )
        fail = k.cost_critic(
            xyt, grid, body, p.inflation_radius, p.cost_scaling_factor, p.cost_point_step,
            length < p.near_goal_distance, p.cost_weight, p.cost_power, p.critical_cost,
            p.near_collision_cost, p.collision_cost, costs, collides,
        )  # fmt: skip
        goal = path[-1]
        if length <= p.goal_threshold:
            k.goal_critic(xyt, goal[0], goal[1], p.goal_weight, p.goal_power, costs)
        if length <= p.goal_angle_threshold:
            k.goal_angle_critic(xyt, goal_yaw, p.goal_angle_weight, p.goal_angle_power, costs)
        if length >= p.path_align_threshold:
            k.path_align_critic(
                xyt, path, along, valid, furthest, p.path_align_offset,
                p.max_path_occupancy_ratio, p.path_align_point_step, p.path_align_weight,
                p.path_align_power, costs,
            )  # fmt: skip
        if len(path) >= 2 and length >= p.path_follow_threshold:
            k.path_follow_critic(
                xyt, path, valid, furthest, p.path_follow_offset, p.path_follow_weight,
                p.path_follow_power, costs,
            )  # fmt: skip
        if length >= p.path_angle_threshold:
            k.path_angle_critic(
                xyt, pose, path, furthest, p.path_angle_offset, p.max_angle_to_furthest,
                p.path_angle_weight, p.path_angle_power, costs,
            )  # fmt: skip
        if length >= p.prefer_forward_threshold:
            k.prefer_forward_critic(v, dt, p.prefer_forward_weight, p.prefer_forward_power, costs)
        k.people_critic(
            xyt, people, reach, p.people_point_step, p.people_influence, p.people_scaling,
            p.people_critical_cost, p.people_weight, p.people_power, costs,
        )  # fmt: skip
        return bool(fail)


def make_mppi(robot: RobotModel, dt: float, overrides: Mapping[str, Any]) -> MPPIController:
    """The ``mppi`` controller; its control period ``dt`` must not exceed ``model_dt``
    (Nav2 refuses it too).

    Examples
    --------
    >>> make_mppi(RobotModel(), 0.05, {"batch_size": 500}).params.batch_size
    500
    >>> make_mppi(RobotModel(), 0.1, {})
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: mppi.model_dt must be >= the control period 1 / drive.rate = 0.1 s, got 0.05
    """  # noqa: E501
    params = configure(MPPIParams(), overrides, "mppi")
    if dt > params.model_dt + 1e-6:
        raise ParameterError(
            f"mppi.model_dt must be >= the control period 1 / drive.rate = {dt:g} s, got "
            f"{params.model_dt:g}"
        )
    return MPPIController(robot, dt, params)
