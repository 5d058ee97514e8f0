"""What a drive returns: a status, the trajectory, the events and the measures."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "DriveStatus",
    "DriveEvent",
    "DriveTrajectory",
    "DriveMeasures",
    "DriveResult",
    "measure",
]

Vec = NDArray[np.float64]


class DriveStatus(StrEnum):
    """How a drive ended; truthy only when the goal was reached.

    Examples
    --------
    >>> bool(DriveStatus.REACHED), bool(DriveStatus.COLLIDED)
    (True, False)
    """

    REACHED = "reached"
    COLLIDED = "collided"
    TIMEOUT = "timeout"
    STUCK = "stuck"
    NO_PATH = "no_path"

    def __bool__(self) -> bool:
        return self is DriveStatus.REACHED


@dataclass(frozen=True)
class DriveEvent:
    """Something the loop did or met at ``time``: ``plan``, ``replan`` (``reason``:
    ``blocked``, ``trapped``, ``no_progress``, ``no_path``), ``clear_map`` (no path on the
    robot's map: cleared to its prior before the plan is tried again),
    ``progress_failure``, ``no_path`` and the end (``reached``, ``collided``, ``timeout``,
    ``stuck``); ``ms`` is the planning
    time of a plan, ``detail`` free text (the length of a plan, what was hit)."""

    time: float
    kind: str
    reason: str = ""
    ms: float = 0.0
    detail: str = ""


@dataclass(frozen=True, eq=False)
class DriveTrajectory:
    """The run, one row per control step ``(N, ...)``.

    ``time (N,)``; ``pose (N, 3)`` x, y, yaw before the step; ``velocity (N, 3)`` and
    ``command (N, 3)`` robot-frame ``(vx, vy, omega)``; ``step_ms (N,)`` the robot's
    compute time (map update, planning, controller; ``step_cpu_ms`` the same in CPU time,
    which a busy machine's preemption does not inflate); ``target (N, 2)`` the controller's
    current target (NaN when it has none); ``people (N, P, 2)`` and ``people_velocity
    (N, P, 2)``; ``clearance_static (N,)``, ``clearance_moving (N,)`` over each step.
    ``scans`` ``(N, B)`` ranges and ``maps`` (the robot's map every ``map_every`` steps)
    only when the drive was asked to record them.
    """

    time: Vec
    pose: Vec
    velocity: Vec
    command: Vec
    step_ms: Vec
    step_cpu_ms: Vec
    target: Vec
    people: Vec
    people_velocity: Vec
    people_radius: Vec
    clearance_static: Vec
    clearance_moving: Vec
    scans: Vec | None = None
    scan_angles: Vec | None = None
    maps: NDArray[np.int8] | None = None
    map_every: int = 0

    def __len__(self) -> int:
        return len(self.time)


@dataclass(frozen=True)
class DriveMeasures:
    """The measures of SPEC §7. Smoothness is the mean absolute linear acceleration
    (m/s^2) and angular acceleration (rad/s^2) over the control steps; clearances are from
    the robot's boundary (negative: contact); compute times per control step."""

    time_s: float
    length_m: float
    min_clearance_static_m: float
    min_clearance_moving_m: float
    mean_abs_accel: float
    mean_abs_alpha: float
    replans: int
    replan_ms_total: float
    step_ms_mean: float
    step_ms_p99: float
    step_cpu_ms_p99: float

    @property
    def min_clearance_m(self) -> float:
        """The smaller of the two clearances."""
        return min(self.min_clearance_static_m, self.min_clearance_moving_m)


def measure(tr: DriveTrajectory, end_time: float, replans: int, replan_ms: float) -> DriveMeasures:
    """The measures of a trajectory (its last pose is the robot's final one).

    Examples
    --------
    >>> z = np.zeros((3, 3)); t = np.array([0.0, 0.05, 0.1])
    >>> p = np.array([[0.0, 0, 0], [0.05, 0, 0], [0.1, 0, 0]])
    >>> tr = DriveTrajectory(t, p, z, z, np.ones(3), np.ones(3), z[:, :2], np.zeros((3, 0, 2)),
    ...     np.zeros((3, 0, 2)), np.zeros(0), np.ones(3), np.full(3, np.inf))
    >>> measure(tr, 0.1, 0, 0.0).length_m
    0.1
    """
    dt = np.diff(tr.time) if len(tr) > 1 else np.ones(1)
    dt = np.where(dt > 0, dt, 1.0)
    length = float(np.sum(np.hypot(*np.diff(tr.pose[:, :2], axis=0).T))) if len(tr) > 1 else 0.0
    dv = (
        np.abs(np.diff(np.hypot(tr.velocity[:, 0], tr.velocity[:, 1]))) / dt
        if len(tr) > 1
        else np.zeros(1)
    )
    dw = np.abs(np.diff(tr.velocity[:, 2])) / dt if len(tr) > 1 else np.zeros(1)
    ms = tr.step_ms if len(tr) else np.zeros(1)
    return DriveMeasures(
        time_s=float(end_time),
        length_m=round(length, 12),
        min_clearance_static_m=float(np.min(tr.clearance_static, initial=math.inf)),
        min_clearance_moving_m=float(np.min(tr.clearance_moving, initial=math.inf)),
        mean_abs_accel=float(np.mean(dv)) if len(dv) else 0.0,
        mean_abs_alpha=float(np.mean(dw)) if len(dw) else 0.0,
        replans=int(replans),
        replan_ms_total=float(replan_ms),
        step_ms_mean=float(np.mean(ms)),
        step_ms_p99=float(np.percentile(ms, 99)),
        step_cpu_ms_p99=float(np.percentile(tr.step_cpu_ms if len(tr) else ms, 99)),
    )


@dataclass(frozen=True, eq=False)
class DriveResult:
    """One drive: truthy only when the goal was reached.

    Attributes
    ----------
    status : DriveStatus
    collided_with : {"", "static", "moving"}
    scenario, controller : str
    goal : (x, y)
    trajectory : DriveTrajectory
    events : tuple of DriveEvent
    plans : tuple of (time, (K, 2) path)
        Every global plan, when it was made.
    measures : DriveMeasures
    robot_radius : float
        The radius of the robot that drove, metres (the override, else the scenario's).
    """

    status: DriveStatus
    collided_with: str
    scenario: str
    controller: str
    goal: tuple[float, float]
    trajectory: DriveTrajectory
    events: tuple[DriveEvent, ...]
    plans: tuple[tuple[float, Vec], ...]
    measures: DriveMeasures
    robot_radius: float = math.nan

    def __bool__(self) -> bool:
        return bool(self.status)

    def as_dict(self) -> dict[str, Any]:
        """The summary as JSON-ready values (the CLI's ``--json``)."""
        m = self.measures
        out: dict[str, Any] = {
            "scenario": self.scenario,
            "controller": self.controller,
            "status": self.status.value,
            "collided_with": self.collided_with or None,
            "time_s": m.time_s,
            "length_m": m.length_m,
            "min_clearance_m": m.min_clearance_m,
            "robot_radius": self.robot_radius,
        }
        out.update(asdict(m))
        out["events"] = [asdict(e) for e in self.events]
        return {
            k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in out.items()
        }
