"""``iapf``: the paper's improved potential field as a real-time controller.

Targets are the turning points of the global path (simplified within
``simplify_tolerance``, then spaced at most ``target_spacing`` apart: the paper's
corridor sub-targets), switched within ``switch_radius`` or once the robot is nearer the
next one than the current one is. The obstacles are the sensed ones: runs of neighbouring
laser hits (:func:`~iapf.online.controllers.common.scan_obstacles`), each with its exact
nearest point. The force is the core's compiled law (:func:`iapf.field.forces.resultant`): eq.
2 and 3 with ``rho_g`` measured to the current target, tangential redirection with the
side kept per obstacle while the obstacle is matched from scan to scan (its nearest point
moved no further than the robot did, plus ``match_slack``). Trap detection as the paper's
§2.3: every ``trap_interval`` seconds, a robot less than ``trap_radius`` from where it was
reports ``trapped`` (the loop replans). The force's direction, low-pass filtered with the
time constant ``direction_filter`` (one scan's flicker of a tangent does not jerk the
robot), becomes the command: a
holonomic robot moves along it; a unicycle turns towards it (``heading_gain``, never
faster than it can stop turning at the heading within ``decel * alpha_max``) and drives
at ``v_max cos^k`` of its heading error (``k = turn_slowdown``, 1), slowed near the goal
(stopping within ``decel * a_max``) and, if ``slow_distance`` > 0 (0: off), near
obstacles ahead (down to ``min_speed_scale`` at contact, from ``slow_distance``).
``turn_slowdown`` 1 and ``slow_distance`` 0 were chosen on 50 BARN worlds (0, 6, ...,
294) against 2 and 0.25 or 0.5 m (the speed law before the regulation below): with the
regulation the fixed slow-down only costs time (mean score 0.363 against 0.336).

Speed regulation by clearance: the speed is the largest (of the command, then of
fewer and fewer fractions of it) at which the robot could still stop — driving it for
this control period, then braking at ``decel * a_max`` — before its footprint comes
within ``stop_margin`` of a laser hit, along the path its own dynamics would take
(:func:`~iapf.online.controllers.points.stops_clear`: the turn rate too changes only
within its limits); none: it brakes, turning as commanded if braking so is safe, else
the first safe way of its present turn, none or either limit, else the one that keeps
clearest; stopped, it turns in place, which a disc can always do.
The field decides where to go; this decides how fast it is safe to go there, so that a
robot pushed towards a post in a narrow gap turns away from it instead of creeping into
it.

A footprint polygon (the Jackal's box) needs more: it keeps ``polygon_margin`` (0.15 m)
instead of ``stop_margin`` from every hit, so that where it stops it still has room to turn
(a box stopped 3 cm from a post in front of a side can turn neither way: its corners sweep
a circle 0.14 m wider than its sides, and it does not reverse); when no command is safe it
takes the first way out of :func:`~iapf.online.controllers.turning.turn_in_place` that
keeps ``turn_margin`` (0.05 m) from every hit, keeping to the side of its last way out,
rather than stand still for ever. Both margins were chosen on the BARN tuning worlds 2,
32, 62, ..., 272 (never the evaluation's 0, 6, ..., 294): ``polygon_margin`` 0.15 against
0.1 and 0.2 (10 of 10 reached, mean score 0.437, against 2 of 8 and 9 of 10, 0.354);
``turn_margin`` 0.05 against 0.01 on worlds 4 and 158 (0.01 collided: at full turn a
corner sweeps 4 cm between two poses of the check). The speed is also at most the
time-optimal profile (:mod:`~iapf.online.controllers.speed_profile`) to the corners of the
path ahead, each turned within ``corner_length`` (0.6 m; 0: off) at the robot's turn
rate. With ``lookahead`` > 0 (0: off, the paper's sub-targets) the field attracts to the
point of the path ``lookahead`` metres on instead.

A polygon that may reverse (the robot's ``v_min`` < 0) has a way out that turning does
not give: wedged between two posts on either side of its diagonal, or nose first in a
pocket its corners would sweep, it can neither turn nor go on, but the way it came is
known free. When the trap detection fires, it backs out along the poses it drove
(:class:`~iapf.online.controllers.turning.Retrace`: ``retrace`` metres, 0.6, at
``retrace_speed``, 0.3 m/s; 0: off), each reverse command checked for ``RETRACE_LOOK``
seconds against the scan and, since its laser does not see behind it, against the hits it
kept every ``SEEN_SPACING`` metres on the way in; then it follows the path itself
(a carrot ``FOLLOW_AIM`` ahead, without the field) for ``retrace_follow`` metres (2), so
that the field does not steer it back into the same wedge. Such a robot may also squeeze:
the room the speed check keeps shrinks with the speed, from ``polygon_margin`` at
``margin_speed`` (1 m/s; 0: off) and above to ``turn_margin`` at rest, so that it creeps
through a gap narrower than its turning room (where it would wedge, it can back out). On
20 BARN worlds none of the challenge's evaluation (the tuning worlds 2, 32, ..., 272 and
16, 46, ..., 286) x 3 seeds, with ``robot.v_min=-0.5``: 51 of 60 reached, none collided,
against 48 of 60 without (``v_min`` 0); squeezing without backing out lost 3 of 20.

With ``tracks`` (the people the robot follows), the scan's clusters on a tracked person
leave the field's obstacles and the speed regulation; instead each person repels from the
point of their disc, grown by ``people_sigmas`` of its uncertainty, nearest the robot
over ``people_horizon`` seconds of predicted positions as the robot moves on
(:func:`~iapf.online.controllers.people.predicted_points`; gain ``people_eta``, influence
``people_rho0``; the tangent passing behind a walking person,
:func:`~iapf.online.controllers.people.people_force`), and the regulated command gives way
(:func:`~iapf.online.controllers.people.give_way`, ``give_way_horizon``): slower, or a way
out, rather than standing in the path of someone who walks on. Without tracks (a
controller called outside the loop, which always hands it tracks), the hits stand where
they are seen.

With ``anticipation_horizon`` > 0 (3 s, the default of ``iapf``; ``apf`` has 0), the
people's repulsion leaves the field and the field's command (its direction at its speed)
is the preferred velocity of :func:`~iapf.online.controllers.anticipation.anticipate`,
which chooses the passing side and the speed by time to collision over the tracks'
predictions (weight ``anticipation_weight`` 0.5 m, a contact sooner than
``anticipation_hard`` 1 s ruled out, the two radii plus ``anticipation_margin`` 0.1 m);
the passage gate then holds the robot only while it still looks (``passage_look``) or
when no anticipated way keeps clear over the horizon. Chosen on CrowdNav's circle
crossing seeds 0-19 (never the test cases from 1000): weight 0.5 against 1 and 2,
horizon 3 s against 2 s; leaving the field's people repulsion in as well was slower
(14.2 s against 13.1 s to the goal) and collided more.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from ..core_robot import (
    AT_X,
    AT_Y,
    NEAR_X,
    NEAR_Y,
    SIDE,
    SIDE_COLUMNS,
    field_force,
)
from ..footprint import footprint_distances
from ..messages import (
    Command,
    ControllerProblem,
    Scan,
    Tracks,
    Twist,
    scan_points,
    sensor_pose,
    wrap_angle,
)
from ..ranges import Range
from ..robot import RobotModel
from .anticipation import anticipate
from .base import check_params, configure, stop
from .common import PathFollower, scan_clusters, simplify, space
from .field_kernels import nearest_obstacles
from .moving import PassageGate
from .people import give_way, people_force, people_rows, predicted_points, scan_field, static_hits
from .points import _clear, free_arc, point_grid, stops_clear
from .speed_ahead import SpeedAhead
from .turning import Retrace, turn_in_place

__all__ = ["FieldParams", "FieldController", "make_iapf"]

Vec = NDArray[np.float64]
SLOTS = 64  # obstacles the side memory can follow at once
FOLLOW_AIM = 0.5  # metres: the carrot on the path followed after backing out
SEEN_SPACING = 0.2  # metres of the way between two remembered scans
SEEN_KEEP = 10  # remembered scans (2 m of the way)
SEEN_REACH = 1.5  # metres around the robot a remembered scan keeps
RETRACE_LOOK = 0.3  # seconds of a reverse command checked against the scan
SPEED_STEPS = (1.0, 0.8, 0.6, 0.45, 0.3, 0.2, 0.12, 0.06)  # fractions tried by the check
People = tuple[Vec, Vec, Vec, Vec]  # positions, velocities, covariances, radii of the tracks
_NO_ONE = (np.empty((0, 2)), np.empty(0))  # no tracks: positions and radii of nobody


def _on_people(found: Vec, people: People, margin: float = 0.15) -> NDArray[np.bool_]:
    """Which scan clusters (rows of :func:`scan_clusters`) are a tracked person: seen no
    wider than the person and nearest within its radius plus ``margin`` of its centre."""
    pos, rad = people[0], people[3]
    if len(pos) == 0 or len(found) == 0:
        return np.zeros(len(found), dtype=np.bool_)
    d = np.hypot(found[:, None, 1] - pos[None, :, 0], found[:, None, 2] - pos[None, :, 1])
    near = (d <= rad[None, :] + margin) & (found[:, None, 5] <= 2 * rad[None, :] + 2 * margin)
    return np.asarray(near.any(axis=1), dtype=np.bool_)


@dataclass(frozen=True)
class FieldParams:
    """Parameters of the field controllers (``iapf`` and ``apf``); paper values for
    ``xi``, ``eta`` and ``n``, the rest ours (docs: "Driving online").

    Examples
    --------
    >>> p = FieldParams()
    >>> p.xi, p.eta, p.n, p.rho0
    (25.0, 8.0, 2.0, 1.0)
    """

    xi: float = 25.0
    eta: float = 8.0
    rho0: float = 1.0
    n: float = 2.0
    target_spacing: float = 2.0
    simplify_tolerance: float = 0.1
    switch_radius: float = 0.6
    heading_gain: float = 3.0
    slow_distance: float = 0.0
    min_speed_scale: float = 0.3
    decel: float = 0.8
    trap_interval: float = 3.0
    trap_radius: float = 0.3
    cluster_gap: float = 0.3
    match_slack: float = 0.15
    direction_filter: float = 0.15
    stop_margin: float = 0.03
    polygon_margin: float = 0.15
    turn_margin: float = 0.05
    corner_length: float = 0.6
    lookahead: float = 0.0
    turn_slowdown: float = 1.0
    people_horizon: float = 2.0
    people_step: float = 0.25
    people_rho0: float = 1.0
    people_eta: float = 8.0
    people_sigmas: float = 1.0
    people_goal_floor: float = 1.0
    give_way_horizon: float = 2.0
    passage_horizon: float = 3.0
    passage_margin: float = 0.2
    passage_refuge: float = 0.5
    passage_look: float = 0.6
    passage_watch: float = 2.0
    anticipation_horizon: float = 3.0
    anticipation_weight: float = 0.5
    anticipation_hard: float = 1.0
    anticipation_margin: float = 0.1
    passage_patience: float = 8.0
    retrace: float = 0.6
    retrace_speed: float = 0.3
    retrace_follow: float = 2.0
    margin_speed: float = 1.0

    RANGES: ClassVar[dict[str, Range]] = {
        "xi": Range(1e-6, 1e6),
        "eta": Range(0.0, 1e6),
        "rho0": Range(1e-3, 20.0, unit="m"),
        "n": Range(0.0, 10.0),
        "target_spacing": Range(0.01, 100.0, unit="m"),
        "simplify_tolerance": Range(0.0, 10.0, unit="m"),
        "switch_radius": Range(0.01, 10.0, unit="m"),
        "heading_gain": Range(0.0, 100.0),
        "slow_distance": Range(0.0, 10.0, unit="m"),
        "min_speed_scale": Range(0.0, 1.0),
        "decel": Range(1e-3, 1.0),
        "trap_interval": Range(0.01, 3600.0, unit="s"),
        "trap_radius": Range(0.0, 10.0, unit="m"),
        "cluster_gap": Range(0.01, 10.0, unit="m"),
        "match_slack": Range(0.0, 10.0, unit="m"),
        "direction_filter": Range(0.0, 10.0, unit="s"),
        "stop_margin": Range(0.0, 1.0, unit="m"),
        "polygon_margin": Range(0.0, 1.0, unit="m"),
        "turn_margin": Range(0.0, 1.0, unit="m"),
        "corner_length": Range(0.0, 10.0, unit="m"),
        "lookahead": Range(0.0, 10.0, unit="m"),
        "turn_slowdown": Range(0.0, 10.0),
        "people_horizon": Range(0.0, 10.0, unit="s"),
        "people_step": Range(0.01, 10.0, unit="s"),
        "people_rho0": Range(1e-3, 20.0, unit="m"),
        "people_eta": Range(0.0, 1e6),
        "people_sigmas": Range(0.0, 5.0),
        "people_goal_floor": Range(0.0, 100.0, unit="m"),
        "give_way_horizon": Range(0.0, 10.0, unit="s"),
        "passage_horizon": Range(0.0, 10.0, unit="s"),
        "passage_margin": Range(0.0, 5.0, unit="m"),
        "passage_refuge": Range(0.0, 100.0, unit="m"),
        "passage_look": Range(0.0, 100.0, unit="s"),
        "passage_watch": Range(0.0, 100.0, unit="m"),
        "anticipation_horizon": Range(0.0, 10.0, unit="s"),
        "anticipation_weight": Range(0.0, 100.0, unit="m"),
        "anticipation_hard": Range(0.0, 10.0, unit="s"),
        "anticipation_margin": Range(0.0, 2.0, unit="m"),
        "passage_patience": Range(0.0, 3600.0, unit="s"),
        "retrace": Range(0.0, 10.0, unit="m"),
        "retrace_speed": Range(0.01, 10.0, unit="m/s"),
        "retrace_follow": Range(0.0, 100.0, unit="m"),
        "margin_speed": Range(0.0, 100.0, unit="m/s"),
    }

    def __post_init__(self) -> None:
        check_params(self)


class FieldController:
    """A potential-field controller; ``improved`` selects eq. 1-3 (IAPF) or Khatib (APF)."""

    def __init__(self, robot: RobotModel, dt: float, params: FieldParams, improved: bool) -> None:
        self.name = "iapf" if improved else "apf"
        self.robot, self.dt, self.params, self.improved = robot, float(dt), params, improved
        self.follower = PathFollower()
        self.speed_ahead = SpeedAhead()  # corner_speeds and speed_ahead, the targets' part kept
        self.people_field = params.anticipation_horizon <= 0  # else anticipation's
        self.gate = PassageGate(
            robot, params.passage_horizon, params.passage_margin, params.passage_refuge,
            params.passage_look, params.people_sigmas, params.passage_watch,
            patience=params.passage_patience,
        )  # fmt: skip
        self.retrace = Retrace(params.retrace, params.retrace_speed)
        self.reset()

    def reset(self) -> None:
        self.follower.set_path(np.empty((0, 2)))
        self.targets = np.empty((0, 2))
        self.target_index = 0
        self.sides = np.zeros((SLOTS, SIDE_COLUMNS))
        self.memory = np.zeros(SLOTS + 1, dtype=np.int64)
        self.history: list[tuple[float, float]] = []
        self.last_force = np.zeros(2)
        self.direction = np.zeros(2)
        self.speed = 0.0
        self.people_sides: dict[int, float] = {}
        self.escape = 0.0  # the sign of a polygon's last way out (turning.turn_in_place)
        self.gate.reset()
        self.retrace.reset()
        self.follow_left = 0.0  # metres to follow the path itself after backing out
        self.seen: list[Vec] = []  # hits near the way in (see _remember)
        self.seen_at: tuple[float, float] | None = None
        self.follow_at: Vec | None = None

    def set_plan(self, path: Vec) -> None:
        path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        self.follower.set_path(path)
        if len(path) < 2:
            self.targets = path.copy()
        else:
            pts = space(simplify(path, self.params.simplify_tolerance), self.params.target_spacing)
            self.targets = pts[1:]
        self.target_index = 0
        self._forget_sides()
        self.history.clear()

    @property
    def target(self) -> Vec | None:
        """The current target point, if there is a plan."""
        return self.targets[self.target_index] if len(self.targets) else None

    def attractor(self, xy: Vec) -> Vec:
        """The point the field attracts to: the current target, or with ``lookahead`` > 0
        the point of the path ``lookahead`` metres on from the robot's nearest point
        (a carrot that slides along the path: the robot stays on the way the planner
        found clear for its footprint and never passes its target)."""
        if self.params.lookahead > 0 and not self.follower.empty:
            self.follower.advance(xy)
            return self.follower.carrot(xy, self.params.lookahead)
        return self.targets[self.target_index]

    def _forget_sides(self) -> None:
        self.sides[:, SIDE] = 0.0
        self.memory[0] = 0

    def _switch(self, xy: Vec) -> None:
        p = self.params
        while self.target_index < len(self.targets) - 1:
            t, nxt = self.targets[self.target_index], self.targets[self.target_index + 1]
            near = math.hypot(*(xy - t)) <= p.switch_radius
            passed = (
                math.hypot(*(xy - nxt)) < math.hypot(*(t - nxt)) and math.hypot(*(xy - t)) < 2.0
            )
            if not (near or passed):
                return
            self.target_index += 1
            self._forget_sides()

    def _match(self, qx: Vec, qy: Vec, x: float, y: float) -> NDArray[np.int64]:
        """Side-memory slots of the sensed obstacles: the remembered one whose nearest
        point moved no further than the robot did (plus slack), else a free slot."""
        kept = [int(i) for i in self.memory[1 : 1 + self.memory[0]]]
        used: set[int] = set()
        ids = np.empty(len(qx), dtype=np.int64)
        for j in range(len(qx)):
            best, best_d = -1, math.inf
            for i in kept:
                if i in used:
                    continue
                jump = math.hypot(qx[j] - self.sides[i, NEAR_X], qy[j] - self.sides[i, NEAR_Y])
                moved = math.hypot(x - self.sides[i, AT_X], y - self.sides[i, AT_Y])
                if jump <= moved + self.params.match_slack and jump < best_d:
                    best, best_d = i, jump
            if best >= 0:  # the same obstacle: let the kernel keep its side
                self.sides[best, NEAR_X], self.sides[best, NEAR_Y] = qx[j], qy[j]
                self.sides[best, AT_X], self.sides[best, AT_Y] = x, y
            else:
                best = next(i for i in range(SLOTS) if i not in used and i not in kept)
                self.sides[best, SIDE] = 0.0
            used.add(best)
            ids[j] = best
        return ids

    def _trapped(self, xy: Vec, goal: Vec) -> bool:
        self.history.append((float(xy[0]), float(xy[1])))
        steps = max(1, round(self.params.trap_interval / self.dt))
        if len(self.history) <= steps:
            return False
        old = self.history[-1 - steps]
        self.history = self.history[-1 - steps :]
        near_goal = math.hypot(*(xy - goal)) <= self.params.switch_radius
        if math.hypot(xy[0] - old[0], xy[1] - old[1]) < self.params.trap_radius and not near_goal:
            self.history.clear()
            return True
        return False

    def _obstacles(self, scan: Scan, pose: Vec, people: People | None) -> tuple[Vec, Vec, Vec]:
        """The sensed obstacles within ``rho0`` of the robot's boundary (the nearest
        ``SLOTS``), moving ones at their anticipated nearest points (module docstring);
        with tracks, the clusters on a tracked person are left to :meth:`_people_force`."""
        p, r = self.params, self.robot.radius
        reach = p.rho0 + r
        if not self.robot.polygon:  # a disc: the filters and the choice in one pass
            found = scan_clusters(scan, pose, p.cluster_gap, reach, 4 * SLOTS)
            pos, rad = (people[0], people[3]) if people is not None else _NO_ONE
            return nearest_obstacles(
                found, pos, rad, 0.15, float(pose[0]), float(pose[1]), reach, SLOTS
            )
        if people is not None:
            found = scan_clusters(scan, pose, p.cluster_gap, reach, 4 * SLOTS)
            found = found[~_on_people(found, people)]
            q = found[:, 1:3]
        else:  # no tracks (a controller driven outside the loop): the hits as they stand
            found = scan_clusters(scan, pose, p.cluster_gap, reach, 4 * SLOTS)
            q = found[:, 1:3]
        dist = np.hypot(q[:, 0] - pose[0], q[:, 1] - pose[1])
        if self.robot.polygon:  # rho from the footprint polygon, as from a disc's boundary
            dist = footprint_distances(self.robot.vertices, q, pose) + r
        near = np.flatnonzero(dist <= reach)
        near = near[np.argsort(dist[near], kind="stable")[:SLOTS]]
        near.sort()
        return dist[near], np.ascontiguousarray(q[near, 0]), np.ascontiguousarray(q[near, 1])

    def force(
        self,
        pose: Vec,
        scan: Scan,
        tracks: Tracks | None = None,
        velocity: Twist | None = None,
        repel: bool = True,
    ) -> tuple[Vec, Vec]:
        """The resultant force at ``pose`` and the sensed distances (from the centre);
        with ``tracks``, plus the people's predicted repulsion (:meth:`_people_force`)
        if ``repel`` (else the people are left to the anticipation)."""
        p, r = self.params, self.robot.radius
        x, y = float(pose[0]), float(pose[1])
        tx, ty = (float(v) for v in self.attractor(pose[:2]))
        people = people_rows(tracks, scan.time) if tracks is not None else None
        dist, qx, qy = self._obstacles(scan, pose, people)
        ids = self._match(qx, qy, x, y)
        fx, fy = field_force(
            x,
            y,
            tx,
            ty,
            self.improved,
            p.xi,
            p.eta,
            p.rho0,
            p.n,
            r,
            ids,
            dist,
            qx,
            qy,
            self.sides,
            self.memory,
        )
        if repel and people is not None and tracks is not None and len(tracks):
            px, py = self._people_force(pose, tracks, people, velocity or Twist(), tx, ty)
            fx, fy = fx + px, fy + py
        bearing = np.arctan2(qy - y, qx - x) - pose[2]
        ahead = np.abs((bearing + math.pi) % (2 * math.pi) - math.pi) < 0.6 * math.pi
        return np.array([fx, fy]), dist[ahead] - r

    def _people_force(
        self, pose: Vec, tracks: Tracks, people: People, velocity: Twist, tx: float, ty: float
    ) -> tuple[float, float]:
        """The improved field's repulsion from where each person will be: the nearest
        point of the person's disc, grown by ``people_sigmas`` of its uncertainty, over
        ``people_horizon`` seconds of predicted positions (every ``people_step``) as the
        robot moves on at its velocity (:func:`~iapf.online.controllers.people.predicted_points`),
        with the gain ``people_eta`` within ``people_rho0``; the tangent passes behind a
        walking person (:func:`~iapf.online.controllers.people.people_force`)."""
        p, m = self.params, self.robot
        pos, vel, cov, rad = people
        x, y, yaw = float(pose[0]), float(pose[1]), float(pose[2])
        c, s = math.cos(yaw), math.sin(yaw)
        ux = c * velocity.linear_x - s * velocity.linear_y
        uy = s * velocity.linear_x + c * velocity.linear_y
        rows = predicted_points(
            pos, vel, cov, rad, x, y, ux, uy, p.people_horizon, p.people_step, p.people_sigmas
        )
        ids = [int(i) for i in tracks.ids]
        sides = np.array([self.people_sides.get(i, 0.0) for i in ids])
        n = p.n if self.improved else 0.0  # apf: Khatib's repulsion, no tangent
        fx, fy = people_force(
            x, y, tx, ty, p.xi, p.people_eta, p.people_rho0, n, m.radius,
            p.people_goal_floor, rows, vel, sides, self.improved,
        )  # fmt: skip
        self.people_sides = {i: float(v) for i, v in zip(ids, sides, strict=True) if v != 0.0}
        return fx, fy

    def _aim(
        self, pose: Vec, scan: Scan, tracks: Tracks | None, velocity: Twist, people: bool
    ) -> tuple[Vec, Vec]:
        """The resultant force (with the people's repulsion if ``people``) and the gaps; for
        ``retrace_follow`` metres after backing out, the pull of the path's carrot instead."""
        f, gaps = self.force(pose, scan, tracks, velocity, people)
        if self.follow_left > 0.0 and not self.follower.empty:  # after backing out
            xy = pose[:2]
            if self.follow_at is not None:
                self.follow_left -= math.hypot(*(xy - self.follow_at))
            self.follow_at = xy.copy()
            self.follower.advance(xy)
            f = self.follower.carrot(xy, FOLLOW_AIM) - xy
        self.last_force = f
        return f, gaps

    def _steer(self, pose: Vec, f: Vec, gaps: Vec) -> Twist | None:
        """The field's command (None: no force): the direction of ``f``, low-pass filtered,
        as a twist."""
        norm = math.hypot(*f)
        if norm == 0.0 or not math.isfinite(norm):
            return None
        # a first-order filter of the direction: one scan's flicker does not jerk the robot
        a = self.dt / (self.params.direction_filter + self.dt)
        d = (1.0 - a) * self.direction + a * (f / norm) if self.direction.any() else f / norm
        self.direction = d / max(math.hypot(*d), 1e-12)
        return self._twist(pose, self.direction, gaps)

    def compute_velocity_commands(
        self, pose: Vec, velocity: Twist, scan: Scan, tracks: Tracks | None = None
    ) -> Command:
        if len(self.targets) == 0:
            return stop()
        pose = np.asarray(pose, dtype=np.float64)
        xy = pose[:2]
        self._switch(xy)
        trapped = self._trapped(xy, self.targets[-1])
        problem = ControllerProblem.TRAPPED if trapped else None
        f, gaps = self._aim(pose, scan, tracks, velocity, self.people_field)
        back = self._retrace(pose, scan, trapped)
        if back is not None:
            return Command(back, problem)
        twist = self._steer(pose, f, gaps)
        if twist is None:
            return stop(ControllerProblem.TRAPPED)
        if tracks is None:
            return Command(self._regulate(pose, velocity, twist, scan), problem)
        # with tracks: walls and posts regulate the speed; people are given way to
        people = people_rows(tracks, scan.time)
        m, p = self.robot, self.params
        reach = max(p.give_way_horizon, m.v_max / (2 * m.a_max) + self.dt, p.anticipation_horizon)
        hits = static_hits(scan, pose, people, m.v_max * 2 * reach + 2 * m.radius + 0.5)
        tc = 0.0  # the anticipated command's time to collision (0: not anticipated)
        if len(tracks) and p.anticipation_horizon > 0:
            twist, tc = anticipate(
                m, pose, velocity, twist, hits, people, preferred=self.speed * self.direction,
                horizon=p.anticipation_horizon,
                hard=p.anticipation_hard, weight=p.anticipation_weight,
                margin=p.anticipation_margin, sigmas=p.people_sigmas, dt=self.dt,
                heading_gain=p.heading_gain, seen=scan_field(scan),
            )  # fmt: skip
        g = self.gate  # the gate decides while it looks, or when no anticipated way is clear
        looking = g.home is None or scan.time - g.since < g.look
        if (looking or tc < math.inf) and self._hold(pose, velocity, people, scan):
            return Command(Twist(0.0, 0.0, 0.0), problem)
        twist = self._regulate(pose, velocity, twist, scan, hits)
        if len(tracks) and self.params.give_way_horizon > 0:
            twist, _ = give_way(
                self.robot, self.dt, pose, velocity, twist, hits, people,
                self.params.give_way_horizon, h=0.1, sigmas=self.params.people_sigmas,
                seen=scan_field(scan),
            )  # fmt: skip
        return Command(twist, problem)

    def _retrace(self, pose: Vec, scan: Scan, trapped: bool) -> Twist | None:
        """A polygon that may reverse backs out of a trap along the way it came
        (:class:`~iapf.online.controllers.turning.Retrace`), while no laser hit comes
        within ``turn_margin`` of its footprint on the next ``RETRACE_LOOK`` seconds of
        the reverse command (nor nearer than it is, where it is nearer); None: drive on."""
        m, p = self.robot, self.params
        if not m.polygon or m.v_min >= 0.0 or p.retrace <= 0:
            return None
        at = (float(pose[0]), float(pose[1]), float(pose[2]))
        if not self.retrace.active:
            if not (trapped and self.retrace.start(at)):
                self.retrace.record(at)
                self._remember(pose, scan)
                return None
        twist = self.retrace.command(at, m.omega_max)
        if not self.retrace.active:
            self.history.clear()
            self.follow_left, self.follow_at = p.retrace_follow, None
            return None
        twist = Twist(max(twist.linear_x, m.v_min), 0.0, twist.angular_z)
        hits = np.vstack([scan_points(scan, pose), *self.seen])  # behind: what it saw before
        reach = m.circumscribed_radius + 0.5
        grid = point_grid(hits, at[0], at[1], reach, m.circumscribed_radius + 0.2)
        fp = m.vertices
        now = _clear(grid, fp, m.radius, *at) - m.radius
        x, y, yaw, h = at[0], at[1], at[2], 0.025
        for _ in range(round(RETRACE_LOOK / h)):
            x += twist.linear_x * h * math.cos(yaw + 0.5 * twist.angular_z * h)
            y += twist.linear_x * h * math.sin(yaw + 0.5 * twist.angular_z * h)
            yaw += twist.angular_z * h
            d = _clear(grid, fp, m.radius, x, y, yaw) - m.radius
            if d <= p.turn_margin and d < now - 1e-9:
                self.retrace.stop()
                self.history.clear()
                self.follow_left, self.follow_at = p.retrace_follow, None
                return None
        self.history.clear()  # backing out is progress of a kind: no trap while it lasts
        return twist

    def _remember(self, pose: Vec, scan: Scan) -> None:
        """Keep the hits near the robot every ``SEEN_SPACING`` metres of the way (the last
        ``SEEN_KEEP`` of them): the laser does not see behind, and a robot backing out
        checks its way against what it saw on the way in."""
        xy = (float(pose[0]), float(pose[1]))
        if self.seen_at is not None and math.dist(xy, self.seen_at) < SEEN_SPACING:
            return
        hits = scan_points(scan, pose)
        near = np.hypot(hits[:, 0] - xy[0], hits[:, 1] - xy[1]) <= SEEN_REACH
        self.seen.append(hits[near])
        del self.seen[:-SEEN_KEEP]
        self.seen_at = xy

    def _hold(self, pose: Vec, velocity: Twist, people: People, scan: Scan) -> bool:
        """Whether to wait at the refuge for the dash along the field's direction to clear
        (:class:`~iapf.online.controllers.moving.PassageGate`); a robot that waits does not
        count as trapped."""
        if self.gate.gone or self.gate.horizon <= 0:  # never held again: skip the beams' work
            return False
        d = self.direction
        speed = math.hypot(velocity.linear_x, velocity.linear_y)
        xy = (float(pose[0]), float(pose[1]))
        heading = math.atan2(d[1], d[0]) if d.any() else float(pose[2])
        sp = sensor_pose(scan, pose)
        angles = scan.angles() + float(sp[2])
        bearings = (angles - heading + math.pi) % (2 * math.pi) - math.pi
        ranges = scan.ranges.copy()
        if len(people[0]):  # motion on a tracked obstacle is the dash check's to judge
            seen = np.where(np.isfinite(ranges), ranges, 0.0)
            hx = sp[0] + np.cos(angles) * seen
            hy = sp[1] + np.sin(angles) * seen
            d = np.hypot(hx[:, None] - people[0][None, :, 0], hy[:, None] - people[0][None, :, 1])
            ranges[np.any(d <= people[3][None, :] + 0.15, axis=1)] = np.inf
        hold = self.gate.wait(
            xy, speed, (math.cos(heading), math.sin(heading)), people, scan.time,
            ranges, bearings, angles,
        )  # fmt: skip
        if hold:
            self.history.clear()
        return hold

    def _regulate(
        self, pose: Vec, velocity: Twist, twist: Twist, scan: Scan, hits: Vec | None = None
    ) -> Twist:
        """``twist`` at the largest safe fraction of its speed (see the module docstring),
        given the laser's hits ``(M, 2)`` in the world frame (default: all of ``scan``'s)."""
        if hits is None:
            hits = scan_points(scan, pose)
        m, p = self.robot, self.params
        v = math.hypot(twist.linear_x, twist.linear_y)
        if v == 0.0 and not m.polygon:  # a disc turns in place freely; a polygon's corners sweep
            return twist
        brake = p.decel * m.a_max
        outer = m.circumscribed_radius  # the radius for a disc
        reach = m.v_max * self.dt + m.v_max**2 / (2 * brake) + outer + 0.2
        grid = point_grid(hits, float(pose[0]), float(pose[1]), reach, outer + 0.2)
        fp = m.vertices  # the footprint polygon the checks turn with, empty for a disc
        clearance = m.radius + (p.polygon_margin if len(fp) else p.stop_margin)
        x, y, yaw = float(pose[0]), float(pose[1]), float(pose[2])
        if m.holonomic:  # it moves straight along its velocity: the free length ahead
            now = math.hypot(velocity.linear_x, velocity.linear_y)
            heading = yaw + math.atan2(twist.linear_y, twist.linear_x)
            for scale in SPEED_STEPS:
                nxt = max(v * scale, now - m.a_max * self.dt)
                need = nxt * self.dt + nxt * nxt / (2 * brake) + 0.01
                body = heading - yaw
                ok = free_arc(grid, x, y, heading, 0.0, need, clearance, 0.02, fp, m.radius, body)
                if ok >= need - 1e-9:
                    return Twist(twist.linear_x * scale, twist.linear_y * scale, twist.angular_z)
            return Twist(0.0, 0.0, twist.angular_z)
        lim = m.limits()

        squeeze = len(fp) and p.margin_speed > 0 and m.v_min < 0 and p.retrace > 0

        def check(u: float, w: float) -> tuple[bool, float]:
            margin = clearance
            if squeeze:  # slower, less room needed (module docstring)
                share = min(max(u, velocity.linear_x, 0.0) / p.margin_speed, 1.0)
                margin = m.radius + p.turn_margin + (p.polygon_margin - p.turn_margin) * share
                margin = min(margin, clearance)
            return stops_clear(
                grid, x, y, yaw, velocity.linear_x, velocity.angular_z, u, w, self.dt,
                brake, lim, margin, 0.025, fp, m.radius,
            )  # fmt: skip

        rocking = len(fp) and v == 0.0 and self.escape * twist.angular_z < 0.0
        for scale in () if rocking else SPEED_STEPS:  # a way out goes on until it drives
            if check(v * scale, twist.angular_z)[0]:
                if scale * v > 0.0:
                    self.escape = 0.0
                return Twist(v * scale, 0.0, twist.angular_z)
        if len(fp):  # a polygon: the way out that turns (see turn_in_place)
            out = turn_in_place(twist, velocity, m, check, p.turn_margin, self.escape)
            self.escape = out.angular_z
            return out
        # nothing is safe at this turn rate: brake, turning as commanded if that is safe,
        # else the first other way that is, else the way that keeps clearest
        turns = (twist.angular_z, velocity.angular_z, 0.0, m.omega_max, -m.omega_max)
        outcomes = [check(0.0, w) for w in turns]
        safe = [w for w, (ok, _) in zip(turns, outcomes, strict=True) if ok]
        if safe:
            return Twist(0.0, 0.0, safe[0])
        best = max(range(len(turns)), key=lambda k: outcomes[k][1])
        return Twist(0.0, 0.0, turns[best])

    def _twist(self, pose: Vec, direction: Vec, gaps: Vec) -> Twist:
        p, m = self.params, self.robot
        self.follower.advance(pose[:2])
        to_goal = max(self.follower.remaining(pose[:2]), math.hypot(*(self.targets[-1] - pose[:2])))
        speed = min(m.v_max, math.sqrt(2.0 * p.decel * m.a_max * to_goal))
        if p.corner_length > 0:  # the time-optimal profile to the corners ahead
            ahead = self.speed_ahead.speed(
                float(pose[0]), float(pose[1]), self.targets, self.target_index,
                m.v_max, m.omega_max, p.decel * m.a_max, p.corner_length,
            )  # fmt: skip
            speed = min(speed, ahead)
        if len(gaps) and p.slow_distance > 0:
            closest = max(float(gaps.min()), 0.0)
            speed *= min(
                1.0, p.min_speed_scale + (1 - p.min_speed_scale) * closest / p.slow_distance
            )
        self.speed = speed  # along the direction, before the unicycle's turn slows it
        err = wrap_angle(math.atan2(direction[1], direction[0]) - pose[2])
        # no faster than the robot can stop turning at the heading: no overshoot
        rate = min(p.heading_gain * abs(err), math.sqrt(2.0 * p.decel * m.alpha_max * abs(err)))
        omega = math.copysign(min(rate, m.omega_max), err)
        if m.holonomic:  # it moves along the force and turns to face it: its laser sees ahead
            c, s = math.cos(pose[2]), math.sin(pose[2])
            vx, vy = speed * direction
            turn = omega if speed > 0 and not m.polygon else 0.0  # a polygon's corners sweep
            return Twist(c * vx + s * vy, -s * vx + c * vy, turn)
        return Twist(speed * max(math.cos(err), 0.0) ** p.turn_slowdown, 0.0, omega)


def make_iapf(robot: RobotModel, dt: float, overrides: Mapping[str, Any]) -> FieldController:
    """The ``iapf`` controller (improved field, eq. 1-3, tangential redirection).

    Examples
    --------
    >>> c = make_iapf(RobotModel(), 0.05, {"eta": 4.0})
    >>> c.name, c.params.eta
    ('iapf', 4.0)
    """
    return FieldController(robot, dt, configure(FieldParams(), overrides, "iapf"), True)
