"""Timing a passage among obstacles that do not give way: wait where standing is safe.

A robot among people who walk on, or cylinders that sweep across an arena, cannot always
dodge once it is among them; where it stands may be safe while the way ahead is not for
the next seconds. :class:`PassageGate` holds the robot at its refuge — where its run
began, the one place it knows nothing has reached while it stood there — until the dash
ahead is predicted clear, then lets it go and stays out of the way for the rest of the
run (once the robot has left the refuge, stopping is no longer the safe choice: the
``iapf`` controller's people handling and the safety layer take over).

The dash is predicted as the robot driving straight along the field's direction at full
speed (reached within its acceleration limit) for ``horizon`` seconds; each tracked
obstacle moves on at its tracked velocity, its disc grown by ``sigmas`` standard
deviations of its position uncertainty at that time
(:func:`~iapf.online.controllers.people.position_sigma`) plus ``margin``. The dash is
clear when no grown disc touches the robot's circumscribed disc at the same time
(:func:`dash_gap` > 0); standing is safe when none touches it at the refuge either
(the gate then waits; else it lets the robot go, since staying is no better).

A tracker needs some scans to tell what moves, and two obstacles that start side by side
are one cluster too wide for a person until they part. So the gate also watches the scan
itself: while the robot stands at its refuge, a beam within ``watch_angle`` of its
heading whose range changed by more than ``WATCH_STEP`` since the last scan, within
``watch`` metres and not on a track, is something moving just ahead that the tracker
cannot follow yet: the gate waits (a still world's scans do not change, so it holds
nobody there), for at most ``WATCH_LIMIT`` seconds. For the first ``look`` seconds it
waits as well for motion anywhere within the dash's length (``v_max * horizon``), in any
direction: time for the tracker to confirm what moves near the way. On the first scan
(nothing to compare with yet) anything within that length counts as motion: one control
period. A robot in a still world, or with nothing near, is never held. Looking and
watching too hold the robot only while standing is safe.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..robot import RobotModel
from .people import position_sigma

__all__ = ["dash_gap", "PassageGate"]

Vec = NDArray[np.float64]
STEP = 0.1  # seconds between the predicted instants
WATCH_STEP = 0.05  # metres a range must change between two scans to count as motion
WATCH_LIMIT = 5.0  # seconds from the first call after which the watch holds no more


def _sigmas(cov: Vec, times: Vec) -> Vec:
    """``(N, T)``: each track's position standard deviation at each time."""
    out = np.empty((len(cov), len(times)))
    for i in range(len(cov)):
        for k, t in enumerate(times):
            out[i, k] = position_sigma(cov[i], float(t))
    return out


def dash_gap(
    xy: tuple[float, float],
    heading: tuple[float, float],
    speed: float,
    v_max: float,
    a_max: float,
    reach: float,
    people: tuple[Vec, Vec, Vec, Vec],
    horizon: float,
    sigmas: float = 1.0,
) -> float:
    """The least gap (m) over ``horizon`` seconds between a robot of circumscribed radius
    ``reach`` dashing from ``xy`` along the unit ``heading`` (from ``speed`` to ``v_max``
    at ``a_max``; ``v_max`` 0: standing) and the tracked ``people`` (positions, velocities,
    covariances, radii) moving on at their velocities, each disc grown by ``sigmas`` of its
    uncertainty; ``inf`` without people.

    Examples
    --------
    >>> one = (np.array([[5.0, 0.0]]), np.array([[-1.0, 0.0]]), np.zeros((1, 4, 4)),
    ...        np.array([0.5]))
    >>> round(dash_gap((0.0, 0.0), (1.0, 0.0), 0.0, 2.0, 1e9, 0.3, one, 3.0), 6)  # met head-on
    -0.8
    >>> round(dash_gap((0.0, 0.0), (1.0, 0.0), 0.0, 0.0, 1e9, 0.3, one, 3.0), 6)  # standing
    1.2
    """
    pos, vel, cov, rad = people
    if len(pos) == 0:
        return math.inf
    times = np.arange(0.0, horizon + 1e-9, STEP)
    v = np.minimum(speed + a_max * times, v_max) if v_max > speed else np.full_like(times, v_max)
    # distance covered: the speed's integral (trapezoids between the instants)
    s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * STEP)])
    rx, ry = xy[0] + heading[0] * s, xy[1] + heading[1] * s
    px = pos[:, :1] + vel[:, :1] * times[None, :]
    py = pos[:, 1:] + vel[:, 1:] * times[None, :]
    grow = sigmas * _sigmas(cov, times) if sigmas > 0 else 0.0
    gap = np.hypot(px - rx[None, :], py - ry[None, :]) - rad[:, None] - reach - grow
    return float(gap.min())


class PassageGate:
    """Hold the robot at its refuge until its dash is predicted clear (module docstring).

    Parameters
    ----------
    robot : RobotModel
    horizon : float
        Seconds of the predicted dash (0: the gate is off).
    margin : float
        Metres kept between the robot's circumscribed disc and a grown obstacle.
    refuge : float
        Metres from where the run began within which the robot may still wait.
    look : float
        Seconds the robot may wait at the start while something within the dash's length
        moves (a beam's range changes between scans): a tracker needs a few scans to
        tell what moves and how fast. In a still world it does not wait.
    sigmas : float
        Standard deviations of a track's uncertainty its disc grows by.
    watch : float
        Metres ahead within which a changing range holds the robot (0: not watched).
    watch_angle : float
        Radians either side of the heading the watch covers.
    patience : float
        Seconds from the first call after which the gate holds no more: a robot that
        stands longer than a progress checker allows (Nav2's 10 s) ends its run as stuck,
        and going is then the better chance.

    Examples
    --------
    >>> gate = PassageGate(RobotModel(v_max=2.0, a_max=100.0), 2.0, 0.1, 0.5)
    >>> near = (np.array([[3.0, 0.0]]), np.array([[0.0, 0.0]]), np.zeros((1, 4, 4)),
    ...         np.array([0.5]))
    >>> gate.wait((0.0, 0.0), 0.0, (1.0, 0.0), near)  # it stands in the way: wait
    True
    >>> gate.wait((0.0, 0.0), 0.0, (0.0, 1.0), near)  # the way up is clear: go
    False
    >>> gate.wait((0.6, 0.0), 0.0, (1.0, 0.0), near)  # out of its refuge: never held again
    False
    >>> gate.wait((0.0, 0.0), 0.0, (1.0, 0.0), near), gate.waited
    (False, 1)
    """

    def __init__(
        self,
        robot: RobotModel,
        horizon: float,
        margin: float,
        refuge: float,
        look: float = 0.0,
        sigmas: float = 1.0,
        watch: float = 0.0,
        watch_angle: float = 1.0,
        patience: float = math.inf,
    ) -> None:
        self.robot, self.horizon, self.margin = robot, float(horizon), float(margin)
        self.refuge, self.look, self.sigmas = float(refuge), float(look), float(sigmas)
        self.watch, self.watch_angle = float(watch), float(watch_angle)
        self.patience = float(patience)
        self.reset()

    def reset(self) -> None:
        """Forget the refuge and the departure (a new run)."""
        self.home: tuple[float, float] | None = None
        self.since = 0.0
        self.gone = False
        self.last: Vec | None = None
        self.last_angles: Vec | None = None
        self.waited = 0

    def wait(
        self,
        xy: tuple[float, float],
        speed: float,
        heading: tuple[float, float],
        people: tuple[Vec, Vec, Vec, Vec],
        now: float = 0.0,
        ranges: Vec | None = None,
        bearings: Vec | None = None,
        angles: Vec | None = None,
    ) -> bool:
        """Whether the robot at ``xy`` (moving at ``speed``) at time ``now``, about to dash
        along the unit ``heading``, should wait: it is still at its refuge and either still
        looking (``look`` seconds since its first call) while the scan's ``ranges`` at
        ``bearings`` (relative to ``heading``) show motion within the dash's length, or it
        stands and they show motion ahead within ``watch``, or the dash is not clear and
        standing there is. ``angles``, the beams' ascending directions in the world
        frame, let a robot that turns in place compare each beam with the last scan's
        beams beside the same direction (without them, beam by beam). Once it leaves its
        refuge, it is never held again."""
        if self.gone or self.horizon <= 0:
            return False
        if self.home is None:
            self.home, self.since = (float(xy[0]), float(xy[1])), float(now)
        if math.hypot(xy[0] - self.home[0], xy[1] - self.home[1]) > self.refuge:
            self.gone = True
            return False
        if now - self.since >= self.patience:
            return False
        m = self.robot
        reach = m.circumscribed_radius + self.margin
        stay = dash_gap(xy, heading, 0.0, 0.0, m.a_max, reach, people, self.horizon, self.sigmas)
        near, ahead = self._motion(speed, ranges, bearings, angles, m.v_max * self.horizon)
        moving = near and now - self.since < WATCH_LIMIT
        looking = now - self.since < self.look and ahead
        if stay <= 0:  # standing is no refuge: go
            return False
        if looking or moving:
            self.waited += 1
            return True
        go = dash_gap(
            xy, heading, speed, m.v_max, m.a_max, reach, people, self.horizon, self.sigmas
        )
        hold = go <= 0
        self.waited += hold
        return hold

    def _motion(
        self,
        speed: float,
        ranges: Vec | None,
        bearings: Vec | None,
        angles: Vec | None,
        dash: float,
    ) -> tuple[bool, bool]:
        """Whether a beam changed its range since the last scan (the robot standing): one
        ahead within ``watch`` metres, and one within the ``dash``'s length. On the first scan
        nothing is known yet: motion counts as seen where anything lies within the dash
        (a robot with nothing ahead goes at once)."""
        if ranges is None or bearings is None or (self.watch <= 0 and self.look <= 0):
            return False, False
        far = max(self.watch, dash)
        now = np.where(np.isfinite(ranges), np.minimum(ranges, far + 1.0), 0.0)
        turned = np.asarray(angles if angles is not None else np.arange(len(now)), np.float64)
        last, last_angles = self.last, self.last_angles
        self.last, self.last_angles = now, turned
        if speed > 1e-3:
            return False, False
        if last is None or last_angles is None or len(last) != len(now):
            return False, bool(np.any((now > 0) & (now <= dash)))
        change, before = _changed(now, turned, last, last_angles, angles is not None)
        ahead = np.abs(bearings) <= self.watch_angle
        near = ahead & (now > 0) & ((now <= self.watch) | (before <= self.watch))
        within = (now > 0) & ((now <= dash) | (before <= dash))
        return bool(self.watch > 0 and np.any(change & near)), bool(np.any(change & within))


def _changed(
    now: Vec, angles: Vec, last: Vec, last_angles: Vec, turning: bool
) -> tuple[NDArray[np.bool_], Vec]:
    """Which beams of ``now`` changed by more than ``WATCH_STEP`` since ``last``, and the
    last range beside each: with ``turning``, a beam is compared with the two last beams
    on either side of its direction (the nearer in range; a beam outside the last scan's
    field has not changed), else with the beam of the same index."""
    if not turning:
        return np.abs(now - last) > WATCH_STEP, last
    shift = angles[0] - last_angles[0]
    turn = (shift + math.pi) % (2 * math.pi) - math.pi  # the turn, whatever the wrap
    at = angles - shift + turn  # each beam's direction in the last scan's numbers
    k = np.searchsorted(last_angles, at)
    inside = (k > 0) & (k < len(last_angles))
    k = np.clip(k, 1, len(last_angles) - 1)
    lo, hi = last[k - 1], last[k]
    before = np.where(np.abs(now - lo) <= np.abs(now - hi), lo, hi)
    return inside & (np.abs(now - before) > WATCH_STEP), np.where(inside, before, now)
