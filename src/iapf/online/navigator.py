"""The robot's side of the loop: its map, its plan, its controller and their checks.

Each control step (:meth:`Navigator.tick`) updates the robot's map from the scan, checks
the goal, decides whether to replan (the path ahead blocked for ``confirm_steps`` steps in
a row, a trap or a blocked report from the controller, never within ``cooldown`` seconds
of the last plan; or no progress, at once), and asks the controller for a command. A
progress failure that the replan does not mend (it finds the route the robot could not
follow again, or none) ends the run as stuck. Like a
Nav2 navigator it owns the goal and progress checkers; unlike the simulator it never sees
the truth: only poses, velocities and scans come in. Each scan also goes to the people
tracker (:class:`~iapf.online.tracking.PeopleTracker`), whose tracks the controller
receives beside the scan; or the loop hands in tracks of its own (the ``oracle``
perception of :func:`iapf.online.drive`), and the tracker is not run.

When a plan finds no path on the robot's map, the map is first cleared back to its prior
and marked with the scan of this step only, and the plan tried again (Nav2's
clear-costmap recovery): people who stood in a door leave marks that no beam may clear
for a long time, and a door closed on the map by them is the commonest "no path" among
people. Once per failure streak; then the robot waits and retries as before.
"""

from __future__ import annotations

import math
import time as _time

import numpy as np
from numpy.typing import NDArray

from .belief import OCCUPIED, BeliefMap
from .controllers import Controller, GoalChecker, ProgressChecker
from .controllers.base import stop
from .controllers.common import PathFollower
from .controllers.people import on_tracks
from .messages import Command, ControllerProblem, Scan, Tracks, Twist
from .planning import PlanningConfig, cells_block_path, plan_path
from .result import DriveEvent, DriveStatus
from .safety import SafetyLayer
from .tracking import PeopleTracker

__all__ = ["Navigator", "MAX_PROGRESS_FAILURES", "same_route"]

Vec = NDArray[np.float64]
MAX_PROGRESS_FAILURES = 1
"""Progress failures in a row not recovered from before the robot is stuck: a failure is
answered by a replan (the cooldown waived), and it is recovered from when that replan finds
a different route (:func:`same_route`); the same route, where the robot made no progress,
ends the run at once."""


def same_route(old: Vec, new: Vec, tolerance: float) -> bool:
    """Whether every point of the path ``new`` ``(N, 2)`` lies within ``tolerance`` of the
    polyline ``old`` ``(M, 2)``: a replan that found the route the robot could not follow.

    Examples
    --------
    >>> old = np.array([[0.0, 0.0], [4.0, 0.0]])
    >>> same_route(old, np.array([[1.0, 0.1], [4.0, 0.0]]), 0.2)
    True
    >>> same_route(old, np.array([[1.0, 0.0], [2.0, 1.0], [4.0, 0.0]]), 0.2)
    False
    """
    a, b = old[:-1], old[1:]
    if len(a) == 0:
        a, b = old, old
    ab = b - a
    ab2 = np.maximum((ab * ab).sum(axis=1), 1e-300)
    ap = new[:, None, :] - a[None, :, :]
    t = np.clip((ap * ab[None]).sum(axis=2) / ab2[None], 0.0, 1.0)
    d = np.hypot(*(ap - t[..., None] * ab[None]).transpose(2, 0, 1))
    return bool((d.min(axis=1) <= tolerance).all())


class Navigator:
    """Plan, follow, replan: the robot's state between control steps."""

    def __init__(
        self,
        belief: BeliefMap,
        controller: Controller,
        goal: tuple[float, float],
        radius: float,
        planning: PlanningConfig,
        goal_checker: GoalChecker,
        progress: ProgressChecker,
        safety: SafetyLayer | None = None,
        tracker: PeopleTracker | None = None,
        outer: float | None = None,
    ) -> None:
        self.outer = outer  # a footprint's circumscribed radius (plan_path)
        self.belief, self.controller, self.goal = belief, controller, goal
        self.safety = safety
        self.safety_action = ""
        self.safety_steps: dict[str, int] = {}
        self.tracker = PeopleTracker() if tracker is None else tracker
        self.tracks = Tracks.empty()
        self.radius, self.cfg, self.goal_checker, self.progress = (
            radius,
            planning,
            goal_checker,
            progress,
        )
        self.follower = PathFollower()
        self.plan: Vec | None = None
        self.plans: list[tuple[float, Vec]] = []
        self.events: list[DriveEvent] = []
        self.replans = 0
        self.plan_ms = 0.0
        self.last_plan_time = -math.inf
        self.no_path_since: float | None = None
        self.blocked_steps = 0
        self.progress_failures = 0
        self.problem: ControllerProblem | None = None
        self.progress_anchor = np.zeros(2)

    def _search(self, pose: Vec) -> Vec | None:
        return plan_path(
            self.belief.occupancy(),
            np.asarray(pose[:2], dtype=np.float64),
            np.array(self.goal),
            self.radius,
            self.cfg,
            self.outer,
        )

    def _plan(self, pose: Vec, now: float, reason: str, scan: Scan | None = None) -> None:
        t0 = _time.perf_counter()
        path = self._search(pose)
        if path is None and scan is not None and self.no_path_since is None:
            self.belief.reset()  # the clear-costmap recovery (see the module docstring)
            self.belief.update(pose, scan)
            self.events.append(DriveEvent(now, "clear_map", reason, 0.0, "no path: map cleared"))
            path = self._search(pose)
        ms = (_time.perf_counter() - t0) * 1e3
        self.last_plan_time, self.plan_ms = now, self.plan_ms + ms
        kind = "plan" if not self.plans and reason == "start" else "replan"
        if kind == "replan":
            self.replans += 1
        if path is None:
            self.events.append(DriveEvent(now, kind, reason, ms, "no path on the robot's map"))
            self.plan = None
            self.no_path_since = now if self.no_path_since is None else self.no_path_since
            return
        length = float(np.sum(np.hypot(*np.diff(path, axis=0).T)))
        self.events.append(DriveEvent(now, kind, reason, ms, f"{length:.2f} m"))
        self.plan, self.no_path_since = path, None
        self.plans.append((now, path))
        self.follower.set_path(path)
        self.controller.set_plan(path)
        self.blocked_steps = 0
        self.problem = None

    def _trigger(self, pose: Vec, now: float) -> str:
        """Why the plan should change now ("" if it should not)."""
        if self.plan is None:
            return "no_path"
        self.follower.advance(pose[:2])
        b = self.belief
        blocked = cells_block_path(
            b.cells,
            OCCUPIED,
            b.resolution,
            b.origin,
            self.plan,
            self.follower.index,
            self.radius,
            self.cfg.horizon,
            np.asarray(pose[:2], dtype=np.float64),
        )
        self.blocked_steps = self.blocked_steps + 1 if blocked else 0
        reason = "blocked" if self.blocked_steps >= self.cfg.confirm_steps else ""
        if self.problem is not None:
            reason = self.problem.value
        if not self.progress.check(pose, now):
            self.progress_failures += 1
            self.events.append(
                DriveEvent(now, "progress_failure", "", 0.0, f"{self.progress_failures}")
            )
            reason = "no_progress"
        elif math.hypot(*(pose[:2] - self.progress_anchor)) > self.progress.radius:
            self.progress_failures, self.progress_anchor = 0, pose[:2].copy()
        return reason

    def _safe(
        self,
        cmd: Command,
        pose: Vec,
        velocity: Twist,
        scan: Scan,
        tracks: Tracks | None,
        now: float,
    ) -> Command:
        """``cmd`` after the safety layer (see the module docstring)."""
        if self.safety is None:
            return cmd
        twist, action = self.safety.filter(pose, velocity, cmd.twist, scan, tracks)
        if action != self.safety_action:
            detail = (
                f"v {math.hypot(cmd.twist.linear_x, cmd.twist.linear_y):.2f} -> "
                f"{math.hypot(twist.linear_x, twist.linear_y):.2f} m/s"
            )
            self.events.append(DriveEvent(now, "safety", action or "released", 0.0, detail))
            self.safety_action = action
        if not action:
            return cmd
        self.safety_steps[action] = self.safety_steps.get(action, 0) + 1
        return Command(twist, cmd.problem)

    def tick(
        self, pose: Vec, velocity: Twist, scan: Scan, now: float, tracks: Tracks | None = None
    ) -> tuple[Command, DriveStatus | None]:
        """The command for this control step and, when the run ends here, why:
        :attr:`~DriveStatus.REACHED`, :attr:`~DriveStatus.STUCK` or
        :attr:`~DriveStatus.NO_PATH` (None while it goes on). The people the controller
        and the safety layer receive are ``tracks`` when given, else the tracker's after
        ``scan``; either way :attr:`tracks` keeps them."""
        pose = np.asarray(pose, dtype=np.float64)
        self.tracks = self.tracker.update(pose, scan) if tracks is None else tracks
        self.belief.update(pose, scan, on_tracks(scan, pose, self.tracks))
        if self.goal_checker.is_reached(pose, self.goal):
            return stop(), DriveStatus.REACHED
        if not self.plans and self.plan is None and self.no_path_since is None:
            self.progress_anchor = pose[:2].copy()
            self._plan(pose, now, "start", scan)
        else:
            failures = self.progress_failures
            reason = self._trigger(pose, now)
            if self.progress_failures > failures:  # no progress: is there another way?
                old = self.plan
                self._plan(pose, now, reason, scan)
                if old is not None and self.plan is not None:
                    if not same_route(old, self.plan, self.radius):
                        self.progress_failures = 0  # recovered: a different route
                if self.progress_failures >= MAX_PROGRESS_FAILURES:
                    return stop(), DriveStatus.STUCK
            elif reason and now - self.last_plan_time >= self.cfg.cooldown:
                self._plan(pose, now, reason, scan)
        if self.plan is None:
            waited = now - (self.no_path_since if self.no_path_since is not None else now)
            end = DriveStatus.NO_PATH if waited >= self.cfg.no_path_patience else None
            return self._safe(stop(), pose, velocity, scan, self.tracks, now), end
        cmd = self.controller.compute_velocity_commands(pose, velocity, scan, self.tracks)
        self.problem = cmd.problem
        return self._safe(cmd, pose, velocity, scan, self.tracks, now), None
