"""People from the laser: person-sized clusters followed by constant-velocity Kalman filters.

Each scan's clusters (:func:`~iapf.online.controllers.common.scan_clusters`) no wider than
``max_size`` are the measurements: a disc seen from afar shows its near half, whose hits
lie on average ``pi / 4`` of a radius nearer the sensor than its centre, so the centre is
the hits' centroid pushed that far along the bearing, with the radius half the cluster's
span; the measurement noise grows with the span (a wide cluster's centroid moves as
more or less of it is seen). Each track is a Kalman filter of the state ``(x, y, vx, vy)``
with constant velocity and white acceleration noise of spectral density ``accel_noise``
(Bar-Shalom, Li and Kirubarajan 2001, "Estimation with Applications to Tracking and
Navigation", §6.2: the continuous white noise acceleration model). Clusters are assigned
to tracks by global nearest neighbour: the assignment of least total squared Mahalanobis
distance (an exact rectangular assignment, :func:`iapf.online.assignment.assign`, the
problem that ``scipy.optimize.linear_sum_assignment`` solves), each pair within the
chi-square gate
``gate``. A cluster that no track takes starts a tentative track, confirmed after
``confirm_hits`` scans, dropped after two scans unseen; a confirmed track is kept through
an occlusion (predicted, its covariance growing) and dropped ``timeout`` seconds after it
was last seen — or ``hidden_timeout`` seconds when its predicted place is one the laser
cannot see (outside its field of view, as behind a 270-degree laser, beyond its reach, or
behind a nearer hit) and they are not walking away from the robot: a person who walked
into the blind zone behind the robot is still there, and forgetting them after a second
is how a robot backs into them, or is caught up from behind.

A post's centroid drifts as the robot's viewpoint changes, and a track lost behind an
obstacle may take up another one's cluster; a person walks on. A track becomes a person
once, in one run of sightings (a scan unseen ends it; one seen in part counts not), its speed
has been above ``min_speed`` (and below ``max_speed``) and significant (its velocity's
squared Mahalanobis distance from zero above ``speed_gate``) for ``moving_scans`` scans
and it has walked ``min_travel`` metres; it stays one when the person stops. No cluster is
taken by a track further than a walk at ``max_speed`` since it was last seen allows.
Only people are handed on (:class:`~iapf.online.messages.Tracks`): static posts, table
legs and BARN's cylinders are followed too (so that a person passing one is not mistaken
for it) but never reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numba
import numpy as np
from numpy.typing import NDArray

from .assignment import assign_gated
from .controllers.base import check_params
from .messages import Scan, Tracks, sensor_pose
from .ranges import Range

__all__ = ["TrackerParams", "PeopleTracker", "cv_process_noise"]

Vec = NDArray[np.float64]
CAPACITY = 256  # tracks followed at once (people and static clusters)
BIG = 1e12  # the cost of a pair outside the gate (as the assignment takes it)
JUMP_SLACK = 0.3  # metres a cluster's centre may jump beyond a walk at max_speed


@dataclass(frozen=True)
class TrackerParams:
    """Parameters of the laser people tracker (see the module docstring).

    Examples
    --------
    >>> p = TrackerParams()
    >>> p.gate, p.confirm_hits, p.timeout
    (9.21, 3, 1.0)
    """

    max_size: float = 1.0
    cluster_gap: float = 0.3
    reach: float = 10.0
    min_bulge: float = 0.15
    accel_noise: float = 0.25
    sigma_min: float = 0.03
    sigma_span: float = 0.05
    gate: float = 9.21  # chi-square, 2 degrees of freedom, 99 %
    confirm_hits: int = 3
    timeout: float = 1.0
    hidden_timeout: float = 2.0
    min_speed: float = 0.25
    speed_gate: float = 4.0
    moving_scans: int = 4
    speed_sigma: float = 1.5
    max_speed: float = 2.5
    min_travel: float = 0.4
    min_radius: float = 0.1
    max_radius: float = 0.5

    RANGES: ClassVar[dict[str, Range]] = {
        "max_size": Range(0.05, 10.0, unit="m"),
        "cluster_gap": Range(0.01, 10.0, unit="m"),
        "reach": Range(0.1, 100.0, unit="m"),
        "min_bulge": Range(0.0, 1.0),
        "accel_noise": Range(1e-6, 1e3),
        "sigma_min": Range(1e-4, 10.0, unit="m"),
        "sigma_span": Range(0.0, 10.0),
        "gate": Range(0.1, 1e3),
        "confirm_hits": Range(1, 1000, integer=True),
        "timeout": Range(0.0, 60.0, unit="s"),
        "hidden_timeout": Range(0.0, 60.0, unit="s"),
        "min_speed": Range(0.0, 10.0, unit="m/s"),
        "speed_gate": Range(0.0, 1e3),
        "moving_scans": Range(1, 1000, integer=True),
        "speed_sigma": Range(1e-3, 100.0, unit="m/s"),
        "max_speed": Range(0.01, 100.0, unit="m/s"),
        "min_travel": Range(0.0, 100.0, unit="m"),
        "min_radius": Range(0.0, 5.0, unit="m"),
        "max_radius": Range(0.0, 5.0, unit="m"),
    }

    def __post_init__(self) -> None:
        check_params(self, "tracker.")


@numba.njit(cache=True)
def cv_process_noise(dt: float, q: float) -> Vec:
    """The process noise ``(4, 4)`` of the state ``(x, y, vx, vy)`` over ``dt`` seconds
    for white acceleration of spectral density ``q`` (m^2/s^3) on each axis.

    Examples
    --------
    >>> cv_process_noise(1.0, 3.0)[[0, 0, 2], [0, 2, 2]].tolist()  # q/3, q/2, q
    [1.0, 1.5, 3.0]
    """
    out = np.zeros((4, 4))
    a, b, c = q * dt**3 / 3.0, q * dt**2 / 2.0, q * dt
    for k in range(2):
        out[k, k], out[k, k + 2], out[k + 2, k], out[k + 2, k + 2] = a, b, b, c
    return out


@numba.njit(cache=True)
def _inverse2(a: float, b: float, c: float) -> tuple[float, float, float]:
    """The inverse of the symmetric matrix ``[[a, b], [b, c]]`` as its three entries."""
    det = a * c - b * b
    if det <= 1e-300:
        return 1e300, 0.0, 1e300
    return c / det, -b / det, a / det


@numba.njit(cache=True)
def _step(
    x: Vec,
    cov: Vec,
    meta: NDArray[np.int64],
    last: Vec,
    radius: Vec,
    n: int,
    next_id: int,
    z: Vec,
    sig2: Vec,
    rad: Vec,
    t: float,
    dt: float,
    q: float,
    gate: float,
    confirm: int,
    timeout: float,
    hidden: NDArray[np.bool_],
    hidden_timeout: float,
    min_speed: float,
    speed_gate: float,
    moving_scans: int,
    v0: float,
    max_speed: float,
    origin: Vec,
    min_travel: float,
) -> tuple[int, int]:
    """One scan: predict, assign, update, start, drop; in place. ``meta`` columns: id,
    hits, scans unseen in a row, moving scans in a row, person (0/1). Returns the number
    of tracks and the next id."""
    k = len(z)
    if dt > 0.0:
        qm = cv_process_noise(dt, q)
        for i in range(n):
            x[i, 0] += dt * x[i, 2]
            x[i, 1] += dt * x[i, 3]
            p = cov[i]
            # F P F' with F = [[I, dt I], [0, I]]
            for r in range(2):
                for col in range(4):
                    p[r, col] += dt * p[r + 2, col]
            for r in range(4):
                for col in range(2):
                    p[r, col] += dt * p[r, col + 2]
            for r in range(4):
                for col in range(4):
                    p[r, col] += qm[r, col]
    cost = np.empty((n, k))
    for i in range(n):
        for j in range(k):
            a, b, c = _inverse2(cov[i, 0, 0] + sig2[j], cov[i, 0, 1], cov[i, 1, 1] + sig2[j])
            ex, ey = z[j, 0] - x[i, 0], z[j, 1] - x[i, 1]
            d2 = a * ex * ex + 2.0 * b * ex * ey + c * ey * ey
            # no one walks faster than max_speed since the track was last seen
            far = math.hypot(ex, ey) > max_speed * (t - last[i]) + JUMP_SLACK
            cost[i, j] = d2 if d2 <= gate and not far else BIG
    pair = assign_gated(cost, gate)
    taken = np.zeros(k, dtype=np.bool_)
    for i in range(n):
        j = pair[i]
        if j < 0 or cost[i, j] > gate:
            meta[i, 2] += 1
            meta[i, 3] = 0  # a run of sightings that walked is broken
            continue
        taken[j] = True
        p = cov[i]
        a, b, c = _inverse2(p[0, 0] + sig2[j], p[0, 1], p[1, 1] + sig2[j])
        ex, ey = z[j, 0] - x[i, 0], z[j, 1] - x[i, 1]
        gain = np.empty((4, 2))  # K = P H' S^-1
        for r in range(4):
            gain[r, 0] = p[r, 0] * a + p[r, 1] * b
            gain[r, 1] = p[r, 0] * b + p[r, 1] * c
        for r in range(4):
            x[i, r] += gain[r, 0] * ex + gain[r, 1] * ey
        hp = p[:2].copy()  # P <- P - K H P
        for r in range(4):
            for c2 in range(4):
                p[r, c2] -= gain[r, 0] * hp[0, c2] + gain[r, 1] * hp[1, c2]
        for r in range(4):  # symmetric against rounding
            for c2 in range(r + 1, 4):
                s = 0.5 * (p[r, c2] + p[c2, r])
                p[r, c2], p[c2, r] = s, s
        meta[i, 2] = 0
        last[i] = t
        if rad[j] < 0.0:  # seen in part only (see _measurements): it confirms nothing
            continue
        meta[i, 1] += 1
        radius[i] = max(rad[j], 0.9 * radius[i] + 0.1 * rad[j])
        vx, vy = x[i, 2], x[i, 3]
        speed = math.hypot(vx, vy)
        a, b, c = _inverse2(p[2, 2], p[2, 3], p[3, 3])
        significant = a * vx * vx + 2.0 * b * vx * vy + c * vy * vy > speed_gate
        if significant and min_speed < speed <= max_speed and meta[i, 1] >= confirm:
            if meta[i, 3] == 0:  # a run of sightings that walk starts here
                origin[i, 0], origin[i, 1] = x[i, 0], x[i, 1]
            meta[i, 3] += 1
            went = math.hypot(x[i, 0] - origin[i, 0], x[i, 1] - origin[i, 1]) >= min_travel
            if meta[i, 3] >= moving_scans and went:
                meta[i, 4] = 1
        else:
            meta[i, 3] = 0
    m = 0  # keep the tracks that live on, in order
    for i in range(n):
        confirmed = meta[i, 1] >= confirm
        limit = hidden_timeout if i < len(hidden) and hidden[i] else timeout
        if (confirmed and t - last[i] > limit) or (not confirmed and meta[i, 2] >= 2):
            continue
        if m != i:  # element by element: a row assignment compiles numba's shape checks
            for r in range(x.shape[1]):
                x[m, r] = x[i, r]
                for c2 in range(cov.shape[2]):
                    cov[m, r, c2] = cov[i, r, c2]
            for r in range(meta.shape[1]):
                meta[m, r] = meta[i, r]
            for r in range(origin.shape[1]):
                origin[m, r] = origin[i, r]
            last[m], radius[m] = last[i], radius[i]
        m += 1
    for j in range(k):
        if taken[j] or m >= len(x):
            continue
        x[m, 0], x[m, 1], x[m, 2], x[m, 3] = z[j, 0], z[j, 1], 0.0, 0.0
        cov[m] = 0.0
        cov[m, 0, 0], cov[m, 1, 1] = sig2[j], sig2[j]
        cov[m, 2, 2], cov[m, 3, 3] = v0 * v0, v0 * v0
        meta[m, 0], meta[m, 2], meta[m, 3], meta[m, 4] = next_id, 0, 0, 0
        meta[m, 1] = 1 if rad[j] > 0.0 else 0
        last[m], radius[m] = t, abs(rad[j])
        next_id += 1
        m += 1
    return m, next_id


@numba.njit(cache=True)
def _hidden(
    x: Vec,
    radius: Vec,
    dt: float,
    sx: float,
    sy: float,
    syaw: float,
    angle_min: float,
    inc: float,
    ranges: Vec,
    whole: bool,
    range_max: float,
) -> NDArray[np.bool_]:
    """Which tracks' places, predicted ``dt`` ahead, the scanner at ``(sx, sy, syaw)``
        cannot see, of those not walking away from it: outside the
        beams' field, beyond ``range_max``, or behind the hit of the beam towards them (nearer
        than their near edge). Someone walking away from where the robot is is no danger unseen
    (whether it drives after them the controller sees: they are then in front of it)."""
    n = len(x)
    out = np.zeros(n, dtype=np.bool_)
    b = len(ranges)
    for i in range(n):
        px, py = x[i, 0] + dt * x[i, 2] - sx, x[i, 1] + dt * x[i, 3] - sy
        if px * x[i, 2] + py * x[i, 3] > 0.0:
            continue  # going away
        d = math.hypot(px, py)
        if d - radius[i] > range_max:
            out[i] = True
            continue
        a = math.atan2(py, px) - syaw - angle_min
        a = a - 2.0 * math.pi * math.floor(a / (2.0 * math.pi))
        k = int(round(a / inc))
        if whole:
            k = k % b
        elif k >= b:
            out[i] = True
            continue
        r = ranges[k]
        if r < d - radius[i] - 0.1:
            out[i] = True
    return out


@numba.njit(cache=True)
def _measurements(
    x: float, y: float, yaw: float, ca: Vec, sa: Vec, ranges: Vec, whole_turn: bool,
    gap: float, reach: float, max_size: float, min_bulge: float, sigma_min: float,
    sigma_span: float, rmin: float, rmax: float,
) -> tuple[Vec, Vec, Vec]:  # fmt: skip
    """Centres, noise variances and radii of the person-sized clusters of a scan (module
    docstring): runs of beams whose hits lie within ``gap`` (plus the beams' spread) of
    the one before, no wider than ``max_size``, of three hits or more, within ``reach``,
    bulging towards the sensor by ``min_bulge`` of their span at least (a piece of wall
    is straight, a body round), and not cut by the edge of the field of view. One partly
    hidden behind something nearer has the noise of ``rmax`` and a negative radius."""
    b = len(ranges)
    z, sig2, rad = np.empty((b // 3 + 1, 2)), np.empty(b // 3 + 1), np.empty(b // 3 + 1)
    hx, hy = np.empty(b), np.empty(b)
    c, s = math.cos(yaw), math.sin(yaw)
    spread = abs(math.atan2(ca[0] * sa[1] - sa[0] * ca[1], ca[0] * ca[1] + sa[0] * sa[1]))
    for i in range(b):
        r = ranges[i]
        hx[i] = x + r * (c * ca[i] - s * sa[i]) if math.isfinite(r) else np.nan
        hy[i] = y + r * (s * ca[i] + c * sa[i]) if math.isfinite(r) else np.nan
    k, i = 0, 0
    while i < b:
        if not math.isfinite(ranges[i]):
            i += 1
            continue
        j = i  # the run i .. j
        while j + 1 < b and math.isfinite(ranges[j + 1]):
            step = math.hypot(hx[j + 1] - hx[j], hy[j + 1] - hy[j])
            if step > gap + 2.0 * ranges[j + 1] * spread:
                break
            j += 1
        first, last = i, j
        i = j + 1
        span = math.hypot(hx[last] - hx[first], hy[last] - hy[first])
        if last - first < 2 or span > max_size or span <= 0.0:
            continue
        if not whole_turn and (first == 0 or last == b - 1):
            continue
        if first == 0 and last == b - 1:
            continue
        mx, my, bulge = 0.0, 0.0, -np.inf
        ux, uy = (hx[last] - hx[first]) / span, (hy[last] - hy[first]) / span
        # the chord's normal towards the sensor
        nx, ny = -uy, ux
        if nx * (x - hx[first]) + ny * (y - hy[first]) < 0.0:
            nx, ny = -nx, -ny
        for m in range(first, last + 1):
            mx += hx[m]
            my += hy[m]
            bulge = max(bulge, nx * (hx[m] - hx[first]) + ny * (hy[m] - hy[first]))
        cnt = last - first + 1
        cx, cy = mx / cnt, my / cnt
        d = math.hypot(cx - x, cy - y)
        if bulge < min_bulge * span or d > reach or d <= 0.0:
            continue
        r = min(max(0.5 * span, rmin), rmax)
        push = 0.25 * math.pi * r / d
        z[k, 0], z[k, 1] = cx + push * (cx - x), cy + push * (cy - y)
        sd = max(sigma_min, sigma_span * span)
        sig2[k], rad[k] = sd * sd, r
        # a beam beside it that ends nearer: something in front hides part of it, whose
        # centroid then lies off its centre by up to a radius (and its span is short)
        before = first > 0 and ranges[first - 1] < ranges[first] - gap
        after = last < b - 1 and ranges[last + 1] < ranges[last] - gap
        if before or after:
            sig2[k], rad[k] = max(sd, rmax) ** 2, -r
        k += 1
        if k == len(z):
            break
    return z[:k], sig2[:k], rad[:k]


@numba.njit(cache=True)
def _gather(
    meta: NDArray[np.int64], x: Vec, cov: Vec, radius: Vec, n: int
) -> tuple[NDArray[np.int64], Vec, Vec, Vec, Vec]:
    """The confirmed tracks that walked, of the first ``n``: copies of their ids,
    positions, velocities, covariances and radii."""
    m = 0
    for i in range(n):
        m += meta[i, 4] == 1
    ids, pos, vel = np.empty(m, dtype=np.int64), np.empty((m, 2)), np.empty((m, 2))
    c, r = np.empty((m, 4, 4)), np.empty(m)
    k = 0
    for i in range(n):
        if meta[i, 4] == 1:
            ids[k] = meta[i, 0]
            pos[k, 0], pos[k, 1], vel[k, 0], vel[k, 1] = x[i, 0], x[i, 1], x[i, 2], x[i, 3]
            c[k] = cov[i]
            r[k] = radius[i]
            k += 1
    return ids, pos, vel, c, r


class PeopleTracker:
    """The people in view, from scan to scan (see the module docstring): :meth:`update`
    once per scan.

    Examples
    --------
    >>> from iapf.online.laser import Laser, sense
    >>> from iapf.world.shapes import ShapeWorld
    >>> world, laser, tracker = ShapeWorld((20.0, 20.0)), Laser(noise=0.0), PeopleTracker()
    >>> for k in range(40):   # a person walks across at 1 m/s, 4 m ahead
    ...     person = np.array([[6.0, 8.0 + 0.05 * k, 0.3]])
    ...     at = np.array([2.0, 10.0, 0.0])
    ...     scan = sense(world.arrays, person, at, laser, seed=0, step=k, time=0.05 * k)
    ...     tracks = tracker.update(at, scan)
    >>> len(tracks), tracks.velocity.round(1).tolist()
    (1, [[0.0, 1.0]])
    """

    def __init__(self, params: TrackerParams | None = None) -> None:
        self.params = TrackerParams() if params is None else params
        self.reset()

    def reset(self) -> None:
        """Forget every track."""
        self.x = np.zeros((CAPACITY, 4))
        self.cov = np.zeros((CAPACITY, 4, 4))
        self.meta = np.zeros((CAPACITY, 5), dtype=np.int64)
        self.last = np.zeros(CAPACITY)
        self.radius = np.zeros(CAPACITY)
        self.origin = np.zeros((CAPACITY, 2))  # where each track's walk was first seen
        self.count, self.next_id = 0, 0
        self.time: float | None = None

    def update(self, pose: Vec, scan: Scan) -> Tracks:
        """The people after ``scan``, taken by a robot at ``pose`` ``(x, y, yaw)``."""
        p = self.params
        ranges = np.ascontiguousarray(scan.ranges)
        whole = scan.angle_increment * len(ranges) >= 2.0 * math.pi - 1e-9
        pose = sensor_pose(scan, pose)  # the beams start at the scanner
        z, sig2, rad = _measurements(
            float(pose[0]), float(pose[1]), float(pose[2]), *scan.units(), ranges, whole,
            p.cluster_gap, p.reach, p.max_size, p.min_bulge, p.sigma_min, p.sigma_span,
            p.min_radius, p.max_radius,
        )  # fmt: skip
        dt = 0.0 if self.time is None else max(float(scan.time) - self.time, 0.0)
        n = self.count
        if n == 0:  # nobody to hide (and walls alone never compile the test)
            hidden = np.zeros(0, dtype=np.bool_)
        else:
            hidden = _hidden(
                self.x[:n], self.radius[:n], dt, float(pose[0]), float(pose[1]),
                float(pose[2]), scan.angle_min, scan.angle_increment, ranges, whole,
                scan.range_max,
            )  # fmt: skip
        return self.update_measurements(z, sig2, rad, scan.time, hidden)

    def update_measurements(
        self,
        centres: Vec,
        variances: Vec,
        radii: Vec,
        time: float,
        hidden: NDArray[np.bool_] | None = None,
    ) -> Tracks:
        """The people after one scan's measured ``centres`` ``(K, 2)`` (their noise
        ``variances`` ``(K,)`` m^2 per axis and ``radii`` ``(K,)``) at ``time`` seconds;
        ``hidden`` ``(count,)`` says which tracks' predicted places the laser cannot see
        (kept ``hidden_timeout`` unseen; default: none)."""
        p = self.params
        dt = 0.0 if self.time is None else max(float(time) - self.time, 0.0)
        self.time = float(time)
        if self.count == 0 and len(centres) == 0:  # no track, no sighting: nothing changes
            return self.tracks()  # (and a drive among walls alone never compiles the step)
        if hidden is None:
            hidden = np.zeros(0, dtype=np.bool_)
        self.count, self.next_id = _step(
            self.x, self.cov, self.meta, self.last, self.radius, self.count, self.next_id,
            np.ascontiguousarray(centres, dtype=np.float64).reshape(-1, 2),
            np.ascontiguousarray(variances, dtype=np.float64),
            np.ascontiguousarray(radii, dtype=np.float64),
            self.time, dt, p.accel_noise, p.gate, p.confirm_hits, p.timeout,
            np.ascontiguousarray(hidden, dtype=np.bool_), p.hidden_timeout, p.min_speed,
            p.speed_gate, p.moving_scans, p.speed_sigma, p.max_speed, self.origin, p.min_travel,
        )  # fmt: skip
        return self.tracks()

    def tracks(self) -> Tracks:
        """The people now (the confirmed tracks that walked), as one message."""
        ids, pos, vel, cov, rad = _gather(self.meta, self.x, self.cov, self.radius, self.count)
        return Tracks(ids, pos, vel, cov, rad, time=0.0 if self.time is None else self.time)
