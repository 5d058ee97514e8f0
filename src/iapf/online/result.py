"""What a drive returns: a status, the trajectory, the events and the measures."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .messages import Tracks

__all__ = [
    "DriveStatus",
    "DriveEvent",
    "DriveTrajectory",
    "MapHistory",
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
    time of a plan, ``detail`` free text (the length of a plan, what was hit).

    Examples
    --------
    >>> e = DriveEvent(12.5, "replan", reason="blocked", ms=3.2)
    >>> e.kind, e.reason, e.detail
    ('replan', 'blocked', '')
    """

    time: float
    kind: str
    reason: str = ""
    ms: float = 0.0
    detail: str = ""


CHANGE_BYTES = 5
"""Bytes a changed cell takes in a :class:`MapHistory`: its index (int32) and value (int8)."""


class MapHistory:
    """The robot's map at successive moments, kept as the first map and, for each later
    one, the cells that changed (a map of 16 million cells that a scan changes by a few
    thousand keeps kilobytes a snapshot, not 16 MB).

    Indexing gives a map ``(rows, cols) int8`` (rebuilt from the changes); iterating gives
    them in order, each rebuilt from the last.

    Examples
    --------
    >>> a = np.zeros((2, 3), np.int8)
    >>> h = MapHistory(a)
    >>> a[1, 2] = 100; h.append(a)
    >>> a[0, 0] = -1; h.append(a)
    >>> len(h), h[1].tolist(), h[-1].tolist(), h.changes(2)
    (3, [[0, 0, 0], [0, 0, 100]], [[-1, 0, 0], [0, 0, 100]], 1)
    """

    def __init__(self, first: NDArray[np.int8]) -> None:
        self.shape: tuple[int, int] = (int(first.shape[0]), int(first.shape[1]))
        self._first = np.array(first, dtype=np.int8)
        self._last = self._first.copy()
        self._index: list[NDArray[np.int32]] = []
        self._value: list[NDArray[np.int8]] = []

    @staticmethod
    def bound(cells: int, snapshots: int, changes: int) -> int:
        """Bytes at most that ``snapshots`` maps of ``cells`` cells take when each changes
        at most ``changes`` cells from the one before (the first map and the working copy
        in full, each change at :data:`CHANGE_BYTES`).

        >>> MapHistory.bound(100, 3, 500)  # no map changes more than all its cells
        1200
        """
        return 2 * cells + max(snapshots - 1, 0) * min(changes, cells) * CHANGE_BYTES

    def append(self, cells: NDArray[np.int8]) -> None:
        """Add a map of the same shape (only what changed is kept; ``cells`` is not)."""
        flat, last = cells.reshape(-1), self._last.reshape(-1)
        index = np.flatnonzero(flat != last).astype(np.int32)
        value = flat[index].astype(np.int8)
        last[index] = value
        self._index.append(index)
        self._value.append(value)

    def changes(self, k: int) -> int:
        """The cells map ``k`` changed from map ``k - 1`` (all of them for the first)."""
        k = range(len(self))[k]
        return self._first.size if k == 0 else len(self._index[k - 1])

    @property
    def nbytes(self) -> int:
        """Bytes held."""
        return (
            self._first.nbytes
            + self._last.nbytes
            + sum(i.nbytes + v.nbytes for i, v in zip(self._index, self._value, strict=True))
        )

    def __len__(self) -> int:
        return 1 + len(self._index)

    def __getitem__(self, k: int) -> NDArray[np.int8]:
        k = range(len(self))[k]  # negative indices, and an IndexError past the end
        out = self._first.copy()
        flat = out.reshape(-1)
        for index, value in zip(self._index[:k], self._value[:k], strict=True):
            flat[index] = value
        return out

    def __iter__(self) -> Iterator[NDArray[np.int8]]:
        cur = self._first.copy()
        yield cur.copy()
        flat = cur.reshape(-1)
        for index, value in zip(self._index, self._value, strict=True):
            flat[index] = value
            yield cur.copy()


@dataclass(frozen=True, eq=False)
class DriveTrajectory:
    """The run, one row per control step ``(N, ...)``.

    ``time (N,)``; ``pose (N, 3)`` x, y, yaw before the step; ``velocity (N, 3)`` and
    ``command (N, 3)`` robot-frame ``(vx, vy, omega)``; ``step_ms (N,)`` the robot's
    compute time (map update, planning, controller; ``step_cpu_ms`` the same in CPU time,
    which a busy machine's preemption does not inflate); ``target (N, 2)`` the controller's
    current target (NaN when it has none); ``people (N, P, 2)`` and ``people_velocity
    (N, P, 2)``; ``clearance_static (N,)``, ``clearance_moving (N,)`` over each step.
    ``scans`` ``(N, B)`` ranges (read by a laser of ``scan_range`` = (range_min,
    range_max) metres, beams at ``scan_angles``) and ``maps`` (the robot's map every
    ``map_every`` steps, a :class:`MapHistory`) only when the drive was asked to record
    them; so too ``tracks``: per step the people the controller received
    (:class:`~iapf.online.messages.Tracks`: ids, positions, velocities, covariances, radii;
    the tracker's, or the truth's with the ``oracle`` perception).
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
    maps: MapHistory | None = None
    map_every: int = 0
    scan_range: tuple[float, float] = (0.0, math.inf)
    tracks: tuple[Tracks, ...] | None = None

    def __len__(self) -> int:
        return len(self.time)


@dataclass(frozen=True)
class DriveMeasures:
    """The measures of a drive (docs/guide/online.md). Smoothness is the mean absolute
    linear acceleration (m/s^2) and angular acceleration (rad/s^2) over the control
    steps; clearances are from the robot's boundary (negative: contact); compute times
    per control step. The tracking measures (:mod:`iapf.online.track_quality`): the mean
    position and velocity error of the tracks matched to people in view, the share of
    people in view who were tracked, and the tracks matched to no one per step (``nan``
    when no one was in view)."""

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
    track_position_error_m: float = math.nan
    track_velocity_error_mps: float = math.nan
    track_recall: float = math.nan
    track_false_per_step: float = math.nan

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
    perception : {"laser", "oracle"}
        How the controller learnt of the people (:func:`iapf.online.drive`).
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
    perception: str = "laser"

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
            "perception": self.perception,
        }
        out.update(asdict(m))
        out["events"] = [asdict(e) for e in self.events]
        return {
            k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in out.items()
        }
