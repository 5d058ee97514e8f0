"""The passing side and the speed among people who walk on: velocities by time to collision.

The field says where to go; among people who do not give way it cannot say *when*: a
person who crosses the robot's way is passed in front or behind, and the robot that
keeps its speed meets them where the two paths cross. :func:`anticipate` chooses the
velocity to drive as the sampling form of the velocity obstacle does (J. van den Berg,
M. Lin and D. Manocha, "Reciprocal Velocity Obstacles for Real-Time Multi-Agent
Navigation", ICRA 2008, §V: each candidate velocity is penalised by its deviation from the
preferred one plus ``w / tc``, ``tc`` its time to collision), over the people's predicted
tracks rather than their present velocities alone:

- the *preferred* velocity is the field's command (its direction and speed);
- each candidate (:func:`candidates`: velocities in 24 directions at a few fractions of
  the top speed, for a holonomic robot those its laser sees; a unicycle turns to face
  the direction, and has arcs of held speed and turn rate too) is driven from the robot's
  present velocity within its acceleration limits
  (:func:`evaluate`, in steps of ``h`` over ``horizon`` seconds), against each tracked
  person walking on at its estimated velocity, its disc grown by ``sigmas`` of its
  position uncertainty at that time (:func:`~iapf.online.controllers.people.position_sigma`):
  the uncertainty of a prediction grows with how far ahead it looks;
- its cost is the mean gap between where it takes the robot and where the preferred
  velocity would, divided by the time (a velocity deviation, m/s), plus
  ``weight / tc`` (``tc`` the time to first contact with a person or a static hit, none
  within the horizon: no penalty), plus a large one when ``tc`` is shorter than
  ``hard`` seconds, or when the candidate cannot brake short of a static laser hit.
  When every candidate meets a person within ``hard`` seconds, the one met latest (of
  those that can brake short of every wall) is driven.

Slowing down to let a person cross in front and turning to pass behind them both come
out of this one comparison: the cheapest candidate that keeps clear. With nobody who
can come near within the horizon, the preferred velocity costs nothing and is driven
unchanged.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from ..messages import Twist
from ..robot import RobotModel
from .people import in_field, position_sigma
from .points import PointGrid, nearest, point_grid

__all__ = ["evaluate", "candidates", "anticipate", "HARD_PENALTY"]

Vec = NDArray[np.float64]
HARD_PENALTY = 1e3
"""The cost added to a candidate that meets a person within ``hard`` seconds or cannot
brake short of a static hit: it is driven only when every candidate does."""
ARCS = 8  # a unicycle's arcs, the last rows of its candidates
SPEEDS = (1.0, 0.7, 0.4, 0.15)
"""Fractions of the top speed of the candidates (and standing still)."""


@numba.njit(cache=True)
def evaluate(
    g: PointGrid,
    x: float,
    y: float,
    yaw: float,
    velocity: Vec,
    commands: Vec,
    world: bool,
    lim: Vec,
    h: float,
    horizon: float,
    static_clearance: float,
    pos: Vec,
    vel: Vec,
    cov: Vec,
    reach: Vec,
    sigmas: float,
    pref: Vec,
    gain: float = 3.0,
) -> Vec:
    """For each command ``(K, 3)``, rows ``(K, 3)``: the time until the robot driving it
    first comes within ``reach[i]`` (plus ``sigmas`` of the person's grown uncertainty)
    of person ``i`` (``inf``: not within ``horizon``), the time until it first comes
    within ``static_clearance`` of a hit of ``g`` while approaching it (``inf``: not
    within the horizon), and the mean distance from where the preferred world velocity
    ``pref`` ``(2,)`` (reached within the same limits) would take it.

    The commands are world-frame velocities ``(vx, vy, 0)``. ``world`` True: a holonomic
    robot moves along them (its heading left aside); else a unicycle turns towards the
    command's direction (at ``gain`` times its heading error, at most ``lim[2]``) and
    drives at the command's speed times the cosine of that error (none beyond 90 degrees);
    a unicycle's row ``(v, -, w)`` with ``w`` not 0 is an arc, its speed and turn rate held.
    The velocity moves from ``velocity`` (robot frame) towards the command by at most
    ``lim[3] * h`` (``lim[4] * h`` for the turn rate) a step.

    Examples
    --------
    >>> g = point_grid(np.empty((0, 2)), 0.0, 0.0, 5.0, 0.5)
    >>> lim = np.array([1.0, 0.0, 2.0, 1e9, 1e9, 1.0])
    >>> person = (np.array([[3.0, 0.0]]), np.array([[-1.0, 0.0]]), np.zeros((1, 4, 4)))
    >>> out = evaluate(g, 0.0, 0.0, 0.0, np.zeros(3), np.array([[1.0, 0.0, 0.0],
    ...                [0.0, 1.0, 0.0]]), True, lim, 0.1, 3.0, 0.3, *person,
    ...                np.array([0.6]), 0.0, np.array([1.0, 0.0]))
    >>> [round(float(v), 6) for v in out[0]], float(out[1, 0])  # met at 1.2 s; aside: never
    ([1.2, inf, 0.0], inf)
    """
    k = len(commands)
    out = np.empty((k, 3))
    n = max(1, int(math.ceil(horizon / h - 1e-9)))
    grown = np.empty((len(pos), n + 1))
    for i in range(len(pos)):
        for j in range(n + 1):
            grown[i, j] = reach[i] + (sigmas * position_sigma(cov[i], j * h) if sigmas > 0 else 0.0)
    c, s = math.cos(yaw), math.sin(yaw)
    wx0 = c * velocity[0] - s * velocity[1]  # the present velocity, world frame
    wy0 = s * velocity[0] + c * velocity[1]
    dv = lim[3] * h
    dw = lim[4] * h
    # the preferred path: the preferred world velocity reached within the limits
    ref = np.empty((n + 1, 2))
    rx, ry, vx, vy = x, y, wx0, wy0
    ref[0, 0], ref[0, 1] = rx, ry
    for j in range(1, n + 1):
        ex, ey = pref[0] - vx, pref[1] - vy
        e = math.hypot(ex, ey)
        if e > dv:
            ex, ey = ex * dv / e, ey * dv / e
        vx, vy = vx + ex, vy + ey
        rx, ry = rx + vx * h, ry + vy * h
        ref[j, 0], ref[j, 1] = rx, ry
    for q in range(k):
        px, py, th = x, y, yaw
        vx, vy, v, w = wx0, wy0, velocity[0], velocity[2]
        cv = math.hypot(commands[q, 0], commands[q, 1])
        t_person, t_static, dev = np.inf, np.inf, 0.0
        s_now = nearest(g, px, py)
        p_now = np.empty(len(pos))
        for i in range(len(pos)):
            p_now[i] = math.hypot(pos[i, 0] - px, pos[i, 1] - py)
        for j in range(1, n + 1):
            t = j * h
            if world:
                ex, ey = commands[q, 0] - vx, commands[q, 1] - vy
                e = math.hypot(ex, ey)
                if e > dv:
                    ex, ey = ex * dv / e, ey * dv / e
                vx, vy = vx + ex, vy + ey
                px, py = px + vx * h, py + vy * h
            else:  # a unicycle turns towards the direction and drives as it faces it
                if commands[q, 2] != 0.0:  # an arc: speed and turn rate held
                    tv, tw = commands[q, 0], commands[q, 2]
                else:
                    err = math.atan2(commands[q, 1], commands[q, 0]) - th
                    err = (err + math.pi) % (2 * math.pi) - math.pi
                    tw = min(max(gain * err, -lim[2]), lim[2]) if cv > 0 else 0.0
                    tv = cv * max(math.cos(err), 0.0)
                v = v + min(max(tv - v, -dv), dv)
                w = w + min(max(tw - w, -dw), dw)
                mid = th + 0.5 * w * h
                px, py = px + math.cos(mid) * v * h, py + math.sin(mid) * v * h
                th += w * h
            dev += math.hypot(px - ref[j, 0], py - ref[j, 1]) / t
            if t_static == np.inf:
                d = nearest(g, px, py)
                if d <= static_clearance and d < s_now:
                    t_static = t
                if d <= static_clearance:
                    s_now = min(s_now, d)
            if t_person == np.inf:
                for i in range(len(pos)):
                    qx, qy = pos[i, 0] + vel[i, 0] * t, pos[i, 1] + vel[i, 1] * t
                    d = math.hypot(qx - px, qy - py)
                    if d <= grown[i, j] and d < p_now[i]:
                        t_person = t
                        break
                    p_now[i] = d
        out[q, 0], out[q, 1], out[q, 2] = t_person, t_static, dev / n
    return out


def candidates(robot: RobotModel, seen: tuple[float, float] | None, yaw: float) -> Vec:
    """The candidate commands ``(K, 3)``, world-frame velocities ``(vx, vy, 0)``: 24
    directions at :data:`SPEEDS` of ``v_max``, and standing. A holonomic robot keeps those
    towards bearings its laser sees (``seen`` in the robot frame at heading ``yaw``,
    None: all round): the tracks say nothing of the world behind a 270-degree laser. A
    unicycle turns to face the direction it takes; its candidates also hold the arcs at
    full and half speed turning at full and half rate either way (robot frame,
    ``(v, 0, w)``, :func:`evaluate`).

    Examples
    --------
    >>> candidates(RobotModel(kind="holonomic"), None, 0.0).shape
    (97, 3)
    >>> candidates(RobotModel(kind="holonomic"), (-2.0, 2.0), 0.0).shape  # not behind it
    (61, 3)
    >>> candidates(RobotModel(), (-2.0, 2.0), 0.0).shape
    (105, 3)
    """
    a = np.arange(24) * (2 * math.pi / 24)
    rows = [np.zeros((1, 3))]
    for f in SPEEDS:
        v = f * robot.v_max
        rows.append(np.column_stack([v * np.cos(a), v * np.sin(a), np.zeros(24)]))
    out = np.vstack(rows)
    if seen is not None and robot.holonomic:  # the directions the laser sees, robot frame
        c, s = math.cos(yaw), math.sin(yaw)
        body = np.column_stack([c * out[:, 0] + s * out[:, 1], -s * out[:, 0] + c * out[:, 1]])
        out = out[in_field(np.column_stack([body, out[:, 2]]), seen)]
    if not robot.holonomic:  # and arcs: a way out that turns as it drives
        w = robot.omega_max
        arcs = [[f * robot.v_max, 0.0, k * w] for f in (1.0, 0.5) for k in (1.0, 0.5, -0.5, -1.0)]
        out = np.vstack([out, arcs])
    return out


def anticipate(
    robot: RobotModel,
    pose: Vec,
    velocity: Twist,
    command: Twist,
    hits: Vec,
    people: tuple[Vec, Vec, Vec, Vec],
    *,
    preferred: Vec | None = None,
    horizon: float = 3.0,
    hard: float = 1.0,
    weight: float = 1.0,
    margin: float = 0.1,
    sigmas: float = 1.0,
    h: float = 0.1,
    dt: float = 0.05,
    heading_gain: float = 3.0,
    seen: tuple[float, float] | None = None,
) -> tuple[Twist, float]:
    """The command to drive instead of ``command`` (robot frame) among the ``people``
    (:func:`~iapf.online.controllers.people.people_rows`) and the static ``hits``
    ``(M, 2)``, and its time to collision (``inf``: none within ``horizon``): ``command``
    itself when it costs least, else the cheapest of :func:`candidates` (module docstring;
    each person's reach is the two radii plus ``margin``). ``preferred`` is the preferred
    world velocity ``(2,)`` (default: ``command``'s, for a holonomic robot; a unicycle's
    command points along its heading, not where it turns to). The chosen velocity becomes
    a twist: a holonomic robot moves along it and turns towards it at ``heading_gain``
    (its laser looks where it goes), a unicycle turns towards it and drives at its speed
    times the cosine of its heading error.

    Examples
    --------
    >>> crossing = (np.array([[1.5, -1.5]]), np.array([[0.0, 1.0]]), np.zeros((1, 4, 4)),
    ...             np.array([0.3]))  # from the right, to meet the robot 1.5 m ahead
    >>> m = RobotModel(kind="holonomic")
    >>> twist, tc = anticipate(m, np.zeros(3), Twist(1.0), Twist(1.0), np.empty((0, 2)),
    ...                        crossing)
    >>> tc, twist.linear_x < 1.0  # slower, or behind the person: no contact within 3 s
    (inf, True)
    >>> alone = tuple(a[:0] for a in crossing)
    >>> anticipate(m, np.zeros(3), Twist(1.0), Twist(1.0), np.empty((0, 2)), alone)
    (Twist(linear_x=1.0, linear_y=0.0, angular_z=0.0), inf)
    """
    x, y, yaw = float(pose[0]), float(pose[1]), float(pose[2])
    pos, vel, cov, rad = people
    c, s = math.cos(yaw), math.sin(yaw)
    cmd = command.as_array()
    if preferred is None:
        pref = np.array([c * cmd[0] - s * cmd[1], s * cmd[0] + c * cmd[1]])
    else:
        pref = np.asarray(preferred, dtype=np.float64).reshape(2)
    opts = np.vstack([[pref[0], pref[1], 0.0], candidates(robot, seen, yaw)])
    body = robot.circumscribed_radius
    grid = point_grid(hits, x, y, robot.v_max * horizon + body, body + 0.3)
    lim = robot.limits()
    reach = np.ascontiguousarray(rad + body + margin)
    out = evaluate(
        grid, x, y, yaw, velocity.as_array(), opts, robot.holonomic, lim, h, horizon,
        body + 0.01, pos, vel, cov, reach, sigmas, pref, heading_gain,
    )  # fmt: skip
    t_person, t_static, dev = out[:, 0], out[:, 1], out[:, 2]
    speed = np.hypot(opts[:, 0], opts[:, 1])
    brake = speed / (2 * robot.a_max) + dt
    first = np.minimum(t_person, t_static)  # a wall met within the horizon counts too
    cost = dev + np.where(np.isfinite(first), weight / np.maximum(first, 1e-3), 0.0)
    bad = (t_person < hard) | (t_static < brake)
    cost += HARD_PENALTY * bad
    if bad.all():  # nothing keeps clear: of those that brake short of walls, the latest met
        late = np.where(t_static < brake, -1.0, t_person)
        cost = -late + 1e-3 * dev
    best = int(np.argmin(cost))
    tc = float(t_person[best])
    if best == 0 or cost[best] >= cost[0] - 1e-12:
        return command, float(t_person[0])
    row = opts[best]
    if speed[best] == 0.0:
        return Twist(0.0, 0.0, 0.0), tc
    err = (math.atan2(row[1], row[0]) - yaw + math.pi) % (2 * math.pi) - math.pi
    turn = math.copysign(min(heading_gain * abs(err), robot.omega_max), err)
    if not robot.holonomic:
        if best >= len(opts) - ARCS:  # an arc
            return Twist(float(row[0]), 0.0, float(row[2])), tc
        return Twist(float(speed[best]) * max(math.cos(err), 0.0), 0.0, turn), tc
    return Twist(c * row[0] + s * row[1], -s * row[0] + c * row[1], turn), tc
