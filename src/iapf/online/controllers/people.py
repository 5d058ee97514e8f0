"""People who walk on: where each tracked person will be, and how long until the robot meets one.

Shared by the controllers and the safety layer (:mod:`iapf.online.safety`); everything
here reads :class:`~iapf.online.messages.Tracks` (the robot's belief), never the truth.

- :func:`position_sigma`: a person's position uncertainty after ``t`` seconds at constant
  velocity, from the track's ``(x, y, vx, vy)`` covariance ``P``: the position block of
  ``F P F^T`` with ``F = [[I, t I], [0, I]]`` is ``P_pp + t (P_pv + P_vp) + t^2 P_vv``; its
  largest eigenvalue's square root is the standard deviation along the worst direction.
- :func:`predicted_points`: each person's nearest point to the robot over a horizon of
  predicted positions (``0, step, ..., horizon`` seconds), seen from the robot as it moves
  on at its present velocity (the relative motion, as a time-to-collision test takes it):
  the person's disc inflated by ``sigmas`` of its grown uncertainty. The robot is pushed
  away from where the person will be when they are closest, not from where they are.
- :func:`rollouts`: for each of a batch of commands, the time until the robot driving it
  (its velocity moving towards the command within its acceleration limits, in steps of
  ``h``) first touches a static laser hit or a predicted person, within a horizon.
- :func:`choose`: the command the safety layer and the ``iapf`` controller keep: the
  commanded one when nothing is met within the horizons, else the largest fraction of
  its speed that meets nothing (Nav2's collision monitor's approach model: the speed
  limited so that the time to collision stays at least the horizon), else a way out
  (backwards, sideways, turning away) that meets nothing, else the one that meets it
  latest: a robot never stands still in the path of someone who walks on when some
  motion takes it out of the way.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from ..core_robot import inlined
from ..messages import Scan, Tracks, Twist, scan_points, sensor_pose
from ..robot import RobotModel
from .give_way_kernels import judge, reachable
from .points import PointGrid, nearest, point_grid

__all__ = [
    "position_sigma",
    "predicted_points",
    "people_rows",
    "off_people",
    "rollouts",
    "escapes",
    "choose",
    "give_way",
    "static_hits",
    "on_tracks",
    "scan_field",
    "in_field",
    "people_force",
    "FRACTIONS",
    "WALKING",
]

Vec = NDArray[np.float64]
FRACTIONS = (1.0, 0.8, 0.6, 0.45, 0.3, 0.2, 0.1, 0.0)
"""Fractions of the commanded speed tried, fastest first (the last: stop)."""
ESCAPE_MARGIN = 0.1
"""m: the more a way out (:func:`give_way`'s slower fractions and escapes) keeps from walls."""
WALKING = 0.2
"""m/s: a tracked person slower than this stands (a slow step is 0.5 m/s)."""


@inlined  # (called with read-only and writable arrays: one compiled copy for each)
def position_sigma(cov: Vec, t: float) -> float:
    """The largest standard deviation of a person's position ``t`` seconds ahead at
    constant velocity, for the ``(4, 4)`` covariance ``cov`` of ``(x, y, vx, vy)``.

    Examples
    --------
    >>> cov = np.diag([0.04, 0.01, 0.25, 0.0])
    >>> round(position_sigma(cov, 0.0), 6), round(position_sigma(cov, 2.0), 6)
    (0.2, 1.019804)
    """
    a = cov[0, 0] + t * (cov[0, 2] + cov[2, 0]) + t * t * cov[2, 2]
    b = cov[0, 1] + t * (cov[0, 3] + cov[2, 1]) + t * t * cov[2, 3]
    d = cov[1, 1] + t * (cov[1, 3] + cov[3, 1]) + t * t * cov[3, 3]
    half = 0.5 * (a + d)
    top = half + math.sqrt(max(0.25 * (a - d) ** 2 + b * b, 0.0))
    return math.sqrt(max(top, 0.0))


@numba.njit(cache=True)
def predicted_points(
    pos: Vec,
    vel: Vec,
    cov: Vec,
    radius: Vec,
    x: float,
    y: float,
    ux: float,
    uy: float,
    horizon: float,
    step: float,
    sigmas: float,
) -> Vec:
    """Rows ``(N, 5)``, one a person: the nearest point ``qx, qy`` of the person's inflated
    disc, seen from the robot at ``(x, y)`` moving on at ``(ux, uy)`` (world frame), at the
    predicted time ``t`` when the gap is smallest; its distance from the robot's centre
    (at least 1 mm); ``t``; and the inflated radius then.

    Examples
    --------
    >>> pos, vel = np.array([[3.0, 0.0]]), np.array([[-1.0, 0.0]])
    >>> row = predicted_points(pos, vel, np.zeros((1, 4, 4)), np.array([0.3]),
    ...                        0.0, 0.0, 0.0, 0.0, 2.0, 0.5, 1.0)[0]
    >>> [round(float(v), 6) for v in row]  # it will be at x = 1, its edge at 0.7, in 2 s
    [0.7, 0.0, 0.7, 2.0, 0.3]
    """
    n = len(pos)
    out = np.empty((n, 5))
    k = max(1, int(math.ceil(horizon / step - 1e-9))) if horizon > 0 else 0
    for i in range(n):
        best_gap, bx, by, bt, br = math.inf, 0.0, 0.0, 0.0, radius[i]
        for j in range(k + 1):
            t = min(j * step, horizon)
            dx = pos[i, 0] + (vel[i, 0] - ux) * t - x
            dy = pos[i, 1] + (vel[i, 1] - uy) * t - y
            r = radius[i] + sigmas * position_sigma(cov[i], t)
            gap = math.hypot(dx, dy) - r
            if gap < best_gap - 1e-12:
                best_gap, bx, by, bt, br = gap, dx, dy, t, r
        d = math.hypot(bx, by)
        keep = max(d - br, 1e-3)
        ex, ey = (bx / d, by / d) if d > 0 else (1.0, 0.0)
        out[i, 0], out[i, 1] = x + ex * keep, y + ey * keep
        out[i, 2], out[i, 3], out[i, 4] = keep, bt, br
    return out


def people_rows(tracks: Tracks | None, time: float) -> tuple[Vec, Vec, Vec, Vec]:
    """The tracks' positions at ``time`` ``(N, 2)``, velocities, covariances ``(N, 4, 4)``
    and radii (empty arrays without tracks).

    Examples
    --------
    >>> people_rows(None, 0.0)[0].shape
    (0, 2)
    """
    if tracks is None or len(tracks) == 0:
        return np.empty((0, 2)), np.empty((0, 2)), np.empty((0, 4, 4)), np.empty(0)
    last = _LAST_ROWS
    if last and last[0] is tracks and last[1] == time:  # a step asks for it several times
        return last[2]
    pos = np.ascontiguousarray(tracks.predict(time))
    rows = (
        pos,
        np.ascontiguousarray(tracks.velocity),
        np.ascontiguousarray(tracks.covariance),
        np.ascontiguousarray(tracks.radius),
    )
    _LAST_ROWS[:] = [tracks, float(time), rows]  # holds the tracks: their id stays theirs
    return rows


_LAST_ROWS: list[Any] = []
"""The last :func:`people_rows` call's tracks, time and answer (its readers only read it)."""


def off_people(
    points: Vec,
    pos: Vec,
    radius: Vec,
    margin: float,
    centre: tuple[float, float] = (0.0, 0.0),
    within: float = math.inf,
) -> Vec:
    """The laser hits ``(M, 2)`` that do not lie on a tracked person (within its radius
    plus ``margin`` of its centre): the static ones; only those within ``within`` of
    ``centre``.

    Examples
    --------
    >>> pts = np.array([[1.0, 0.0], [3.0, 0.0], [9.0, 0.0]])
    >>> off_people(pts, np.array([[1.1, 0.0]]), np.array([0.3]), 0.1, within=5.0).tolist()
    [[3.0, 0.0]]
    """
    if len(points) == 0 or (len(pos) == 0 and within == math.inf):
        return points
    pts = np.ascontiguousarray(points, dtype=np.float64)
    reach = np.ascontiguousarray(radius, dtype=np.float64) + margin
    keep = _off(pts, np.ascontiguousarray(pos, dtype=np.float64), reach, *centre, within)
    return pts[keep]


@numba.njit(cache=True)
def _off(
    points: Vec, pos: Vec, reach: Vec, cx: float, cy: float, within: float
) -> NDArray[np.bool_]:
    keep = np.ones(len(points), dtype=np.bool_)
    w2 = within * within
    for k in range(len(points)):
        if (points[k, 0] - cx) ** 2 + (points[k, 1] - cy) ** 2 > w2:
            keep[k] = False
            continue
        for i in range(len(pos)):
            dx, dy = points[k, 0] - pos[i, 0], points[k, 1] - pos[i, 1]
            if dx * dx + dy * dy <= reach[i] * reach[i]:
                keep[k] = False
                break
    return keep


@numba.njit(cache=True)
def rollouts(
    g: PointGrid,
    x: float,
    y: float,
    yaw: float,
    velocity: Vec,
    commands: Vec,
    lim: Vec,
    h: float,
    horizon: float,
    static_clearance: float,
    pos: Vec,
    vel: Vec,
    cov: Vec,
    reach: Vec,
    sigmas: float,
) -> Vec:
    """For each command ``(K, 3)`` (robot frame, as :class:`~iapf.online.messages.Twist`),
    the time ``(K, 2)`` until the robot driving it first comes within ``reach[i]`` (the
    person's radius plus the robot's, plus a margin, plus ``sigmas`` of its grown
    uncertainty) of person ``i`` at constant velocity, and until it comes within
    ``static_clearance`` of a static hit of ``g``; ``inf`` when not within ``horizon``.
    The velocity moves from ``velocity`` towards the command within ``lim``'s limits;
    a robot already that near may still move away (only an approach counts)."""
    k = len(commands)
    out = np.full((k, 2), np.inf)
    n = max(1, int(math.ceil(horizon / h - 1e-9)))
    holo = lim[5] > 0.5
    grown = np.empty((len(pos), n + 1))  # each person's reach at each step
    for i in range(len(pos)):
        for j in range(n + 1):
            grown[i, j] = reach[i] + (sigmas * position_sigma(cov[i], j * h) if sigmas > 0 else 0.0)
    for c in range(k):
        px, py, th = x, y, yaw
        vx, vy, w = velocity[0], velocity[1], velocity[2]
        cx, cy, cw = commands[c, 0], commands[c, 1], commands[c, 2]
        if not holo:
            cx, cy = min(max(cx, lim[1]), lim[0]), 0.0
        s_now = nearest(g, px, py)
        p_now = np.empty(len(pos))
        for i in range(len(pos)):
            p_now[i] = math.hypot(pos[i, 0] - px, pos[i, 1] - py)
        for j in range(1, n + 1):
            t = j * h
            dv = lim[3] * h
            if holo:
                ex, ey = cx - vx, cy - vy
                e = math.hypot(ex, ey)
                if e > dv:
                    ex, ey = ex * dv / e, ey * dv / e
                vx, vy = vx + ex, vy + ey
            else:
                vx = vx + min(max(cx - vx, -dv), dv)
            dw = lim[4] * h
            w = w + min(max(cw - w, -dw), dw)
            mid = th + 0.5 * w * h
            c0, s0 = math.cos(mid), math.sin(mid)
            px, py = px + (c0 * vx - s0 * vy) * h, py + (s0 * vx + c0 * vy) * h
            th += w * h
            if out[c, 1] == np.inf:
                d = nearest(g, px, py)
                if d <= static_clearance and d < s_now:
                    out[c, 1] = t
                s_now = min(s_now, d) if d <= static_clearance else s_now
            if out[c, 0] == np.inf:
                for i in range(len(pos)):
                    qx, qy = pos[i, 0] + vel[i, 0] * t, pos[i, 1] + vel[i, 1] * t
                    d = math.hypot(qx - px, qy - py)
                    if d <= grown[i, j] and d < p_now[i]:
                        out[c, 0] = t
                        break
                    p_now[i] = d
            if out[c, 0] != np.inf and out[c, 1] != np.inf:
                break
    return out


def escapes(holonomic: bool, lim: Vec, yaw: float) -> Vec:
    """The ways out a robot may take when its command meets someone, ``(K, 3)`` robot-frame
    twists: a holonomic robot moves in any of 16 directions at full and half speed; a
    unicycle drives at full or half speed forwards or (if ``v_min < 0``) backwards, or
    stands, turning either way at full or half rate or not at all.

    Examples
    --------
    >>> from iapf.online.robot import RobotModel
    >>> escapes(False, RobotModel(v_min=-0.5).limits(), 0.0).shape
    (25, 3)
    >>> escapes(True, RobotModel(kind="holonomic").limits(), 0.0).shape
    (32, 3)
    """
    if holonomic:
        a = np.arange(16) * (2 * math.pi / 16)
        rows = [
            np.column_stack([s * np.cos(a), s * np.sin(a), np.zeros(16)])
            for s in (lim[0], 0.5 * lim[0])
        ]
        return np.vstack(rows)
    speeds = [lim[0], 0.5 * lim[0], 0.0]
    if lim[1] < 0:
        speeds += [0.5 * lim[1], lim[1]]
    turns = [0.0, 0.5 * lim[2], -0.5 * lim[2], lim[2], -lim[2]]
    return np.array([[v, 0.0, w] for v in speeds for w in turns], dtype=np.float64)


def choose(options: Vec, ok: NDArray[np.bool_], score: Vec, n_fractions: int) -> tuple[int, str]:
    """Which of the candidate ``options`` ``(K, 3)`` to drive and why: the rows are the
    command's speed fractions of :data:`FRACTIONS` first (``n_fractions`` of them, the
    command itself the first), then the escapes; ``ok`` says which meet nothing within
    their horizons, ``score`` how late each meets something (a fraction of the horizon,
    looked at up to twice as far). The index and the action: ``""`` (the command meets
    nothing), ``"approach"`` (a slower fraction), ``"stop"``, ``"evade"`` (of the clear
    escapes, those that stay clear longest, the nearest the command: reversing slowly
    from someone who walks on is clear for a while, stepping out of their way for
    good), ``"brace"`` (nothing is clear: the option that meets it latest).

    Examples
    --------
    >>> opts = np.array([[1.0, 0, 0], [0.5, 0, 0], [0.0, 0, 0], [-1.0, 0, 0], [0.0, 0, 2.0]])
    >>> choose(opts, np.array([False, True, True, False, False]), np.zeros(5), 3)
    (1, 'approach')
    >>> choose(opts, np.array([False, False, False, True, True]), np.ones(5), 3)
    (3, 'evade')
    >>> choose(opts, np.array([False, False, False, True, True]), np.array([0, 0, 0, 1.2, 2]), 3)
    (4, 'evade')
    >>> choose(opts, np.zeros(5, bool), np.array([0.1, 0.2, 0.3, 0.9, 0.5]), 3)
    (3, 'brace')
    """
    if ok[0]:
        return 0, ""
    for i in range(1, n_fractions):
        if ok[i]:
            return i, "stop" if not np.any(options[i, :2]) else "approach"
    clear = np.flatnonzero(ok[n_fractions:]) + n_fractions
    if len(clear):
        clear = clear[score[clear] >= score[clear].max() - 1e-9]
        gap = np.hypot(*(options[clear, :2] - options[0, :2]).T) + np.abs(
            options[clear, 2] - options[0, 2]
        )
        return int(clear[int(np.argmin(gap))]), "evade"
    return int(np.argmax(score)), "brace"


def give_way(
    robot: RobotModel,
    dt: float,
    pose: Vec,
    velocity: Twist,
    command: Twist,
    hits: Vec,
    people: tuple[Vec, Vec, Vec, Vec],
    horizon: float,
    *,
    h: float = 0.05,
    people_margin: float = 0.05,
    static_margin: float = 0.01,
    sigmas: float = 1.0,
    first: Vec | None = None,
    seen: tuple[float, float] | None = None,
) -> tuple[Twist, str]:
    """``command``, or what to drive instead, and the action (:func:`choose`; ``""``:
    unchanged): each option is rolled out (:func:`rollouts`) against the static ``hits``
    ``(M, 2)`` and the ``people`` (:func:`people_rows`); it is clear when no person is met
    within ``horizon`` seconds and no hit before the robot could brake from the option's
    speed plus one control period (``v / (2 a_max) + dt``). ``first``, if given, is tried
    before the command (the safety layer's slowdown) and the action is then ``"first"``
    when it is clear and the command is too. ``seen`` (the laser's field of view, robot
    frame, :func:`scan_field`) keeps a holonomic robot's ways out to the directions the
    laser sees (it has ways aside): the static hits and the tracks say nothing of the
    world behind a 270-degree laser, and a robot backing blind into someone it stopped
    seeing is the collision this avoids. A unicycle's way out from someone walking at it
    is backwards (where ``v_min < 0``), seen or not.

    Examples
    --------
    >>> pos, vel = np.array([[2.0, 0.0]]), np.array([[-1.0, 0.0]])  # walking at the robot
    >>> people = (pos, vel, np.zeros((1, 4, 4)), np.array([0.3]))
    >>> m = RobotModel(kind="holonomic")
    >>> twist, action = give_way(m, 0.05, np.zeros(3), Twist(), Twist(), np.empty((0, 2)),
    ...                          people, 2.0)
    >>> action, abs(twist.linear_y) > 0.0  # it steps aside rather than stand
    ('evade', True)
    """
    x, y, yaw = float(pose[0]), float(pose[1]), float(pose[2])
    pos, vel, cov, rad = people
    lim = robot.limits()
    body = robot.circumscribed_radius  # a footprint's every corner, as it turns
    reach = max(horizon, robot.v_max / (2 * robot.a_max) + dt)
    cap = body + 0.1 + ESCAPE_MARGIN + static_margin
    grid = point_grid(hits, x, y, 2 * robot.v_max * reach + body, cap)
    c = command.as_array()
    # people who cannot come within reach in time are left out of the rollouts
    keep = reachable(pos, vel, cov, rad, x, y, body, people_margin, robot.v_max, reach, sigmas)
    grow = np.ascontiguousarray(rad[keep] + body + people_margin)
    crowd = (np.ascontiguousarray(pos[keep]), np.ascontiguousarray(vel[keep]))
    covs = np.ascontiguousarray(cov[keep])
    now = velocity.as_array()
    now_speed = math.hypot(now[0], now[1])

    def clear(
        options: Vec, ahead: float, margin: float = 0.0
    ) -> tuple[NDArray[np.bool_], Vec, NDArray[np.bool_]]:
        times = rollouts(
            grid, x, y, yaw, now, options, lim, h, ahead, body + static_margin + margin,
            crowd[0], crowd[1], covs, grow, sigmas,
        )  # fmt: skip
        # the brake from the faster of the option and the present speed: a stop
        # commanded at speed still runs on while the robot brakes
        return judge(times, options, now_speed, robot.a_max, dt, horizon)

    head = c[None, :] if first is None else np.vstack([first, c])
    ok, late, _ = clear(head, reach)
    if ok.all():  # the common case: one or two rollouts
        if first is None:
            return command, ""
        return Twist(float(first[0]), float(first[1]), float(first[2])), "first"
    fractions = np.array([c * np.array([f, f, 1.0]) for f in FRACTIONS[1:]])
    ways = _escapes(robot.holonomic, tuple(float(v) for v in lim))
    if seen is not None and robot.holonomic:  # a unicycle's only way out may be back
        ways = ways[in_field(ways, seen)]
    rest = np.vstack([fractions, ways])
    # a way out keeps ESCAPE_MARGIN more from the walls: one that only just clears a wall
    # step after step runs the robot into it when the next step finds no way at all
    rest_ok, rest_late, rest_walls = clear(rest, 2 * reach, ESCAPE_MARGIN)
    _, _, head_walls = clear(head, reach)
    options = np.vstack([head, rest])
    ok, late = np.concatenate([ok, rest_ok]), np.concatenate([late, rest_late])
    walls = np.concatenate([head_walls, rest_walls])
    if first is not None:  # the slowdown is refused: choose as without it
        options, ok, late, walls = options[1:], ok[1:], late[1:], walls[1:]
    idx, action = choose(options, ok, np.minimum(late, 2.0), len(FRACTIONS))
    if action == "brace" and not walls[idx] and walls.any():
        # nothing is clear of people: of the options that can still stop short of every
        # wall, the one that meets a person latest (a wall stands; a person may yet turn)
        safe = np.flatnonzero(walls)
        idx = int(safe[np.argmax(late[safe])])
    if action == "" or (action == "stop" and not np.any(c[:2])):
        return command, ""  # clear, or standing already: nothing to take away
    row = options[idx]
    return Twist(float(row[0]), float(row[1]), float(row[2])), action


def scan_field(scan: Scan) -> tuple[float, float] | None:
    """The bearings ``(lo, hi)`` (robot frame, radians) the laser of ``scan`` sees,
    None for a laser all round.

    Examples
    --------
    >>> scan = Scan(-2.0, 2.0, 1.0, 0.05, 10.0, np.ones(5))
    >>> scan_field(scan)
    (-2.0, 2.0)
    """
    if scan.angle_max - scan.angle_min + scan.angle_increment >= 2 * math.pi - 1e-9:
        return None
    return float(scan.angle_min + scan.origin[2]), float(scan.angle_max + scan.origin[2])


def in_field(twists: Vec, seen: tuple[float, float]) -> NDArray[np.bool_]:
    """Which robot-frame twists ``(K, 3)`` move the robot towards bearings within ``seen``
    (a turn on the spot always does).

    Examples
    --------
    >>> in_field(np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 0, 1.0]]), (-2.0, 2.0)).tolist()
    [True, False, True]
    """
    heading = np.arctan2(twists[:, 1], twists[:, 0])
    moving = np.hypot(twists[:, 0], twists[:, 1]) > 0
    return ~moving | ((heading >= seen[0]) & (heading <= seen[1]))


@functools.lru_cache(maxsize=8)
def _escapes(holonomic: bool, lim: tuple[float, ...]) -> Vec:
    out = escapes(holonomic, np.array(lim), 0.0)
    out.setflags(write=False)
    return out


def static_hits(
    scan: Scan,
    pose: Vec,
    people: tuple[Vec, Vec, Vec, Vec],
    within: float = math.inf,
    margin: float = 0.15,
) -> Vec:
    """The scan's hits ``(M, 2)`` (world frame) within ``within`` of the robot that are
    not on a tracked person (within its radius plus ``margin`` of its centre).

    Examples
    --------
    >>> scan = Scan(0.0, 1.0, 1.0, 0.05, 10.0, np.array([1.0, 2.0]))  # at 0 and 1 rad
    >>> people = people_rows(Tracks(np.array([1]), np.array([[1.0, 0.0]]), np.zeros((1, 2)),
    ...                             np.zeros((1, 4, 4)), np.array([0.3])), 0.0)
    >>> static_hits(scan, np.zeros(3), people, 5.0).round(6).tolist()  # the wall 5 m off stays
    [[1.080605, 1.682942]]
    """
    x, y = float(pose[0]), float(pose[1])
    return off_people(scan_points(scan, pose), people[0], people[3], margin, (x, y), within)


def on_tracks(
    scan: Scan, pose: Vec, tracks: Tracks | None, margin: float = 0.15
) -> NDArray[np.bool_] | None:
    """Which beams of ``scan`` (taken at ``pose``) hit a tracked person: the hit within the
    person's radius plus ``margin`` of where the track puts them at the scan's time (the
    robot's map leaves those hits unmarked: a person who walks on is no wall). None
    without tracks.

    Examples
    --------
    >>> scan = Scan(0.0, 1.0, 1.0, 0.05, 10.0, np.array([1.0, 2.0]))  # at 0 and 1 rad
    >>> one = Tracks(np.array([1]), np.array([[1.0, 0.0]]), np.zeros((1, 2)),
    ...              np.zeros((1, 4, 4)), np.array([0.3]))
    >>> on_tracks(scan, np.zeros(3), one).tolist()
    [True, False]
    """
    if tracks is None or len(tracks) == 0:
        return None
    pos = tracks.predict(scan.time)
    ca, sa = scan.units()
    sp = sensor_pose(scan, pose)
    c, s = math.cos(sp[2]), math.sin(sp[2])
    r = np.where(np.isfinite(scan.ranges), scan.ranges, np.nan)
    hx = sp[0] + r * (c * ca - s * sa)
    hy = sp[1] + r * (s * ca + c * sa)
    d = np.hypot(hx[:, None] - pos[None, :, 0], hy[:, None] - pos[None, :, 1])
    return np.asarray(np.any(d <= tracks.radius[None, :] + margin, axis=1))


@numba.njit(cache=True)
def people_force(
    x: float,
    y: float,
    tx: float,
    ty: float,
    xi: float,
    eta: float,
    rho0: float,
    n: float,
    robot_radius: float,
    goal_floor: float,
    rows: Vec,
    vel: Vec,
    sides: Vec,
    tangent: bool = True,
) -> tuple[float, float]:
    """The repulsion ``(fx, fy)`` of the people's predicted points (``rows`` of
    :func:`predicted_points`), the improved field's eq. 2 and 3 with ``rho_i`` the gap
    from the robot's boundary to the inflated disc and ``rho_g`` the distance to the
    target (for a person walking faster than :data:`WALKING`, no less than ``goal_floor``:
    they keep pushing the robot near its goal; a standing one lets it reach the goal, as
    the paper's factor does for any obstacle).
    An ``F_rep1`` against the attraction turns to the tangent (the paper's Fig. 2a) on
    the side that passes behind the person (against its velocity ``vel``); for a person
    coming straight on, standing or walking away, the side of the attraction, and the
    robot's right on a tie. ``sides`` ``(N,)`` holds each person's side (+1: the
    counter-clockwise tangent, -1, 0: none yet), kept while the person repels.
    ``tangent`` False: no redirection (with ``n`` 0, Khatib's classic repulsion).

    Examples
    --------
    >>> rows = np.array([[0.0, 1.0, 1.0, 0.0, 0.3]])  # a gap of 0.7 m straight ahead
    >>> fx, fy = people_force(0.0, 0.0, 0.0, -2.0, 25.0, 8.0, 1.0, 2.0, 0.3, 1.0,
    ...                       rows, np.zeros((1, 2)), np.zeros(1))
    >>> round(fx, 6), round(fy, 6)  # the target behind: pushed back, pulled to it
    (0.0, -30.927114)
    """
    fx, fy = 0.0, 0.0
    gx, gy = x - tx, y - ty
    rg = math.hypot(gx, gy)
    ax, ay = -xi * gx, -xi * gy
    for i in range(len(rows)):
        rho = rows[i, 2] - robot_radius
        if rho > rho0:
            sides[i] = 0.0
            continue
        rho = max(rho, 1e-3)
        walking = math.hypot(vel[i, 0], vel[i, 1]) > WALKING
        rge = max(rg, goal_floor) if walking else rg
        ux, uy = (x - rows[i, 0]) / rows[i, 2], (y - rows[i, 1]) / rows[i, 2]
        k = 1.0 / rho - 1.0 / rho0
        m1 = eta * k / (rho * rho) * rge**n
        f1x, f1y = m1 * ux, m1 * uy
        if tangent and f1x * ax + f1y * ay < 0:
            if sides[i] == 0.0:
                px, py = vel[i, 0], vel[i, 1]
                sp = math.hypot(px, py)
                ccw = -uy * px + ux * py  # the counter-clockwise tangent along the walk
                if sp > 0.1 and abs(ccw) > 0.3 * sp:
                    sides[i] = -1.0 if ccw > 0 else 1.0
                else:
                    along = -uy * ax + ux * ay
                    sides[i] = 1.0 if along > 1e-9 else -1.0 if along < -1e-9 else 0.0
                    if sides[i] == 0.0:  # the robot's right, looking at the person
                        sides[i] = 1.0
            s = sides[i]
            f1x, f1y = m1 * (-uy * s), m1 * (ux * s)
        fx += f1x
        fy += f1y
        if rg > 0:
            m2 = 0.5 * n * eta * k * k * rge ** (n - 1)
            fx -= m2 * gx / rg
            fy -= m2 * gy / rg
    return fx, fy
