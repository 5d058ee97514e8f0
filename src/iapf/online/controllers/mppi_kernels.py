"""The kernels of ``mppi``: rollouts, critics and the update of Nav2's MPPI controller.

Each function follows one piece of ``nav2_mppi_controller`` (github:ros-navigation/navigation2,
Apache-2.0): the motion models' ``predict`` and the optimizer's ``integrateStateVelocities``
(:func:`rollout`), the critics of ``src/critics/*.cpp`` (one function each, adding its cost
to ``costs``), the optimizer's ``updateControlSequence`` (:func:`softmax_update`) with
``utils::savitskyGolayFilter`` (:func:`savitzky_golay`) and
``applyControlSequenceConstraints`` (:func:`constrain_sequence`). Arrays are ``(B, T)``:
``B`` sampled sequences of ``T`` steps; controls ``(B, T, 3)`` hold ``vx, vy, wz``.
The people critic (:func:`people_critic`) is ours: Nav2 has none.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from .points import DistanceGrid, grid_clearance

__all__ = [
    "rollout",
    "integrate_sequence",
    "constraint_critic",
    "cost_critic",
    "goal_critic",
    "goal_angle_critic",
    "furthest_reached",
    "path_align_critic",
    "path_follow_critic",
    "path_angle_critic",
    "prefer_forward_critic",
    "people_critic",
    "inflation_cost",
    "clear_of",
    "softmax_update",
    "savitzky_golay",
    "constrain_sequence",
]

Vec = NDArray[np.float64]
Flags = NDArray[np.bool_]
LETHAL, INSCRIBED = 254.0, 253.0  # nav2_costmap_2d's cost values


@numba.njit(cache=True)
def _term(cost: float, weight: float, power: int) -> float:
    """A critic's term as Nav2 forms it: ``(cost * weight) ** power`` (power 1: no power)."""
    c = cost * weight
    return c**power if power > 1 else c


@numba.njit(cache=True)
def _angle(a: float) -> float:
    """``a`` in ``(-pi, pi]`` (``utils::normalize_angles``, up to the end kept)."""
    return math.pi - (math.pi - a) % (2.0 * math.pi)


@numba.njit(cache=True)
def _accel(last: float, want: float, up: float, down: float) -> float:
    """``want`` within the velocity change one step allows from ``last``: speeding up by
    at most ``up``, slowing down by at most ``down`` (``utils::clampVelocityByAccel``)."""
    if last > 0.0:
        return min(max(want, last - down), last + up)
    return min(max(want, last - up), last + down)


@numba.njit(cache=True)
def _turn(c: float, s: float, a: float) -> tuple[float, float]:
    """``(cos, sin)`` of an angle rotated by ``a`` (a series below 0.3 rad: its error is
    under 1e-8 of the rotation, a twentieth of the cost of the trigonometric calls)."""
    if abs(a) < 0.3:
        a2 = a * a
        ca = 1.0 - a2 / 2.0 * (1.0 - a2 / 12.0 * (1.0 - a2 / 30.0 * (1.0 - a2 / 56.0)))
        sa = a * (1.0 - a2 / 6.0 * (1.0 - a2 / 20.0 * (1.0 - a2 / 42.0 * (1.0 - a2 / 72.0))))
    else:
        ca, sa = math.cos(a), math.sin(a)
    return c * ca - s * sa, s * ca + c * sa


@numba.njit(cache=True)
def rollout(
    pose: Vec,
    speed: Vec,
    noise: Vec,
    sequence: Vec,
    dt: float,
    accel: Vec,
    holonomic: bool,
    controls: Vec,
    v: Vec,
    xyt: Vec,
    lengths: Vec,
) -> None:
    """The sampled ``controls = sequence + noise`` ``(B, T, 3)``, their velocities ``v``
    and poses ``xyt`` ``(B, T, 3)`` from ``pose`` at ``speed`` (``(3,)``, robot frame), and
    each trajectory's length from its first point to its last, ``lengths`` ``(B,)``.

    Step 0 moves at ``speed``; step ``t`` at ``controls[:, t - 1]`` within the acceleration
    limits ``accel = [a_max, alpha_max]`` of one step of ``dt`` from step ``t - 1`` (the
    motion models' ``predict``; no speed limit: the constraint critic prices it). A
    holonomic robot's ``(vx, vy)`` change is limited in norm (our robot's limit; Nav2 limits
    each axis). Each pose moves along the heading of the step before, which turns by
    ``wz dt`` (``integrateStateVelocities``).
    """
    B, T = noise.shape[0], noise.shape[1]
    up, turn = accel[0] * dt, accel[1] * dt
    c0, s0 = math.cos(pose[2]), math.sin(pose[2])
    for b in range(B):
        for t in range(T):
            for a in range(3):
                controls[b, t, a] = sequence[t, a] + noise[b, t, a]
        vx, vy, wz = speed[0], speed[1] if holonomic else 0.0, speed[2]
        x, y, yaw = pose[0], pose[1], pose[2]
        c, s = c0, s0
        length = 0.0
        for t in range(T):
            if t > 0:
                cx, cy, cw = controls[b, t - 1, 0], controls[b, t - 1, 1], controls[b, t - 1, 2]
                if holonomic:
                    dx, dy = cx - vx, cy - vy
                    n = math.sqrt(dx * dx + dy * dy)
                    if n > up:
                        dx, dy = dx * up / n, dy * up / n
                    vx, vy = vx + dx, vy + dy
                else:
                    vx = _accel(vx, cx, up, up)
                wz = min(max(cw, wz - turn), wz + turn)
                length += math.sqrt(vx * vx + vy * vy) * dt
            x += (vx * c - vy * s) * dt
            y += (vx * s + vy * c) * dt
            yaw += wz * dt
            c, s = _turn(c, s, wz * dt)
            v[b, t, 0], v[b, t, 1], v[b, t, 2] = vx, vy, wz
            xyt[b, t, 0], xyt[b, t, 1], xyt[b, t, 2] = x, y, yaw
        lengths[b] = length


@numba.njit(cache=True)
def integrate_sequence(pose: Vec, sequence: Vec, dt: float) -> Vec:
    """The poses ``(T, 3)`` of a control sequence ``(T, 3)`` driven as it is (the
    optimal trajectory of ``getOptimizedTrajectory``)."""
    out = np.empty((sequence.shape[0], 3))
    x, y, yaw = pose[0], pose[1], pose[2]
    for t in range(sequence.shape[0]):
        c, s = math.cos(yaw), math.sin(yaw)
        x += (sequence[t, 0] * c - sequence[t, 1] * s) * dt
        y += (sequence[t, 0] * s + sequence[t, 1] * c) * dt
        yaw += sequence[t, 2] * dt
        out[t, 0], out[t, 1], out[t, 2] = x, y, yaw
    return out


@numba.njit(cache=True)
def constraint_critic(
    v: Vec,
    dt: float,
    vx_max: float,
    vx_min: float,
    holonomic: bool,
    weight: float,
    power: int,
    costs: Vec,
) -> None:
    """ConstraintCritic: ``weight * sum_t excess * dt``, the excess of ``vx`` over
    ``[vx_min, vx_max]`` (a holonomic robot: of its speed ``|(vx, vy)|`` over ``vx_max``)."""
    for b in range(v.shape[0]):
        excess = 0.0
        for t in range(v.shape[1]):
            if holonomic:
                excess += max(math.hypot(v[b, t, 0], v[b, t, 1]) - vx_max, 0.0)
            else:
                excess += max(v[b, t, 0] - vx_max, 0.0) + max(vx_min - v[b, t, 0], 0.0)
        costs[b] += _term(excess * dt, weight, power)


@numba.njit(cache=True)
def inflation_cost(d: float, inscribed: float, inflation_radius: float, scaling: float) -> float:
    """The cost of Nav2's inflation layer at distance ``d`` from the nearest obstacle:
    253 within ``inscribed`` (``INSCRIBED_INFLATED_OBSTACLE``), else
    ``floor(252 exp(-scaling (d - inscribed)))`` below ``inflation_radius``, 0 from it on."""
    if d <= inscribed:
        return INSCRIBED
    if d >= inflation_radius:
        return 0.0
    return math.floor(252.0 * math.exp(-scaling * (d - inscribed)))


@numba.njit(cache=True)
def clear_of(grid: DistanceGrid, points: Vec, radius: float) -> Flags:
    """Whether each of ``points`` ``(K, 2+)`` lies farther than ``radius`` from every hit
    (not in the costmap's lethal or inscribed cells)."""
    out = np.empty(points.shape[0], dtype=np.bool_)
    for i in range(points.shape[0]):
        out[i] = grid_clearance(grid, points[i, 0], points[i, 1]) > radius
    return out


@numba.njit(cache=True)
def cost_critic(
    xyt: Vec,
    grid: DistanceGrid,
    inscribed: float,
    inflation_radius: float,
    scaling: float,
    step: int,
    near_goal: bool,
    weight: float,
    power: int,
    critical_cost: float,
    near_collision_cost: float,
    collision_cost: float,
    costs: Vec,
    collides: Flags,
) -> bool:
    """CostCritic over the costmap the scan's points make (:func:`inflation_cost` of the
    distance to the nearest hit, from ``grid``), every ``step``-th point: a point in
    collision (the centre within ``inscribed``) makes the trajectory cost
    ``collision_cost``; at or above ``near_collision_cost`` it adds ``critical_cost``; else
    the point's cost (not ``near_goal``). The sum is weighted by ``weight / 254`` over the
    points evaluated. True when every trajectory collides (``fail_flag``)."""
    B, T = xyt.shape[0], xyt.shape[1]
    n = (T - 1) // step + 1
    all_collide = True
    w = weight / 254.0 / n
    for b in range(B):
        total = 0.0
        collides[b] = False
        for t in range(0, T, step):
            d = grid_clearance(grid, xyt[b, t, 0], xyt[b, t, 1])
            c = inflation_cost(d, inscribed, inflation_radius, scaling)
            if c < 1.0:
                continue
            if c >= INSCRIBED:
                total = collision_cost
                collides[b] = True
                break
            if c >= near_collision_cost:
                total += critical_cost
            elif not near_goal:
                total += c
        all_collide &= collides[b]
        costs[b] += _term(total, w, power)
    return all_collide


@numba.njit(cache=True)
def goal_critic(xyt: Vec, gx: float, gy: float, weight: float, power: int, costs: Vec) -> None:
    """GoalCritic: ``weight`` times the mean distance of a trajectory's points to the goal."""
    T = xyt.shape[1]
    for b in range(xyt.shape[0]):
        s = 0.0
        for t in range(T):
            s += math.hypot(xyt[b, t, 0] - gx, xyt[b, t, 1] - gy)
        costs[b] += _term(s / T, weight, power)


@numba.njit(cache=True)
def goal_angle_critic(xyt: Vec, goal_yaw: float, weight: float, power: int, costs: Vec) -> None:
    """GoalAngleCritic: ``weight`` times the mean ``|yaw - goal_yaw|`` (wrapped)."""
    T = xyt.shape[1]
    for b in range(xyt.shape[0]):
        s = 0.0
        for t in range(T):
            s += abs(_angle(goal_yaw - xyt[b, t, 2]))
        costs[b] += _term(s / T, weight, power)


@numba.njit(cache=True)
def furthest_reached(xyt: Vec, lengths: Vec, path: Vec, along: Vec) -> int:
    """The furthest path point any trajectory reaches (``findPathFurthestReachedPoint``):
    for each, the path point nearest its end among those no farther along the path than
    the trajectory is long (``lengths``, from :func:`rollout`)."""
    B, T, K = xyt.shape[0], xyt.shape[1], path.shape[0]
    best = 0
    for b in range(B):
        reach = min(int(np.searchsorted(along, lengths[b])), K - 1)
        ex, ey = xyt[b, T - 1, 0], xyt[b, T - 1, 1]
        near, near_d = 0, np.inf
        for k in range(reach + 1):
            d = (path[k, 0] - ex) ** 2 + (path[k, 1] - ey) ** 2
            if d < near_d:
                near, near_d = k, d
        best = max(best, near)
        if best == K - 1:
            break
    return best


@numba.njit(cache=True)
def _closest_along(along: Vec, dist: float, start: int, size: int) -> int:
    """``utils::findClosestPathPt``: the point among the first ``size`` whose arc length
    is nearest ``dist``, searching from ``start``."""
    prev = along[start] if start != 0 else 0.0
    for i in range(start + 1, size):
        if along[i] > dist:
            if dist - prev < along[i] - dist:
                return i - 1
            return i
        prev = along[i]
    return size - 1


@numba.njit(cache=True)
def path_align_critic(
    xyt: Vec,
    path: Vec,
    along: Vec,
    valid: Flags,
    furthest: int,
    offset: int,
    max_occupancy: float,
    step: int,
    weight: float,
    power: int,
    costs: Vec,
) -> bool:
    """PathAlignCritic: the mean distance from every ``step``-th point of a trajectory to
    the path point as far along the path as the trajectory has come, counting only valid
    (collision-free) path points, up to the furthest reached; off while the furthest
    reached is below ``offset`` or when more than ``max_occupancy`` of those points (and
    more than 2) are invalid. True when it applied."""
    count = furthest
    if count < offset:
        return False
    invalid = 0.0
    for i in range(count):
        if not valid[i]:
            invalid += 1.0
        if invalid / count > max_occupancy and invalid > 2.0:
            return False
    B, T = xyt.shape[0], xyt.shape[1]
    for b in range(B):
        total, samples, travelled, pt = 0.0, 0, 0.0, np.int64(0)  # (not a literal 0: one compile)
        px, py = xyt[b, 0, 0], xyt[b, 0, 1]
        for t in range(step, T, step):
            x, y = xyt[b, t, 0], xyt[b, t, 1]
            travelled += math.hypot(x - px, y - py)
            px, py = x, y
            pt = _closest_along(along, travelled, pt, count)  # type: ignore[assignment, arg-type]
            if valid[pt]:
                total += math.hypot(path[pt, 0] - x, path[pt, 1] - y)
                samples += 1
        costs[b] += _term(total / samples if samples > 0 else 0.0, weight, power)
    return True


@numba.njit(cache=True)
def path_follow_critic(
    xyt: Vec, path: Vec, valid: Flags, furthest: int, offset: int, weight: float, power: int,
    costs: Vec,
) -> None:  # fmt: skip
    """PathFollowCritic: ``weight`` times the distance from a trajectory's end to the path
    point ``offset`` past the furthest reached (or the first valid one after it)."""
    last = path.shape[0] - 1
    k = min(furthest + offset, last)
    while k < last - 1 and not valid[k]:
        k += 1
    T = xyt.shape[1]
    for b in range(xyt.shape[0]):
        d = math.hypot(xyt[b, T - 1, 0] - path[k, 0], xyt[b, T - 1, 1] - path[k, 1])
        costs[b] += _term(d, weight, power)


@numba.njit(cache=True)
def path_angle_critic(
    xyt: Vec,
    pose: Vec,
    path: Vec,
    furthest: int,
    offset: int,
    max_angle: float,
    weight: float,
    power: int,
    costs: Vec,
) -> bool:
    """PathAngleCritic (forward preference): when the path point ``offset`` past the
    furthest reached lies more than ``max_angle`` off the robot's heading, ``weight`` times
    the angle between a trajectory's end heading and the direction from its end to that
    point. True when it applied."""
    k = min(furthest + offset, path.shape[0] - 1)
    gx, gy = path[k, 0], path[k, 1]
    if abs(_angle(pose[2] - math.atan2(gy - pose[1], gx - pose[0]))) < max_angle:
        return False
    T = xyt.shape[1]
    for b in range(xyt.shape[0]):
        to = math.atan2(gy - xyt[b, T - 1, 1], gx - xyt[b, T - 1, 0])
        costs[b] += _term(abs(_angle(to - xyt[b, T - 1, 2])), weight, power)
    return True


@numba.njit(cache=True)
def prefer_forward_critic(v: Vec, dt: float, weight: float, power: int, costs: Vec) -> None:
    """PreferForwardCritic: ``weight * sum_t max(-vx, 0) dt``."""
    for b in range(v.shape[0]):
        s = 0.0
        for t in range(v.shape[1]):
            s += max(-v[b, t, 0], 0.0) * dt
        costs[b] += _term(s, weight, power)


@numba.njit(cache=True)
def people_critic(
    xyt: Vec,
    people: Vec,
    reach: Vec,
    step: int,
    influence: float,
    scaling: float,
    critical_cost: float,
    weight: float,
    power: int,
    costs: Vec,
) -> None:
    """Ours (Nav2 has no critic of people): the CostCritic's pricing of a costmap of the
    people where each is predicted at each step. ``people`` ``(T, N, 2)`` are the predicted
    centres at the time of each trajectory point and ``reach`` ``(T, N)`` the distance
    below which the robot's centre overlaps the person (radii plus the grown uncertainty).
    Every ``step``-th point whose gap ``g = |p - c| - reach`` to a person is negative (a
    predicted overlap) adds ``critical_cost``; a gap within ``influence`` adds
    ``252 exp(-scaling g)`` (the inflation layer's decay). Weighted by ``weight / 254`` over
    the points evaluated, as the CostCritic."""
    B, T, N = xyt.shape[0], xyt.shape[1], people.shape[1]
    if N == 0:
        return
    n = (T - 1) // step + 1
    w = weight / 254.0 / n
    for b in range(B):
        total = 0.0
        for t in range(0, T, step):
            worst = 0.0
            x, y = xyt[b, t, 0], xyt[b, t, 1]
            for k in range(N):
                dx, dy = x - people[t, k, 0], y - people[t, k, 1]
                far = reach[t, k] + influence
                d2 = dx * dx + dy * dy
                if d2 > far * far:  # beyond the influence: no sqrt, no exp
                    continue
                g = math.sqrt(d2) - reach[t, k]
                if g < 0.0:
                    worst = critical_cost
                    break
                worst = max(worst, 252.0 * math.exp(-scaling * g))
            total += worst
        costs[b] += _term(total, w, power)


@numba.njit(cache=True)
def softmax_update(
    costs: Vec, controls: Vec, sequence: Vec, std: Vec, gamma: float, temperature: float,
    holonomic: bool,
) -> Vec:  # fmt: skip
    """``updateControlSequence``: add the control cost ``gamma / std^2 * sum_t (u_b - u) u``
    of each axis (``vx``; ``wz`` when its std is > 0; ``vy`` when holonomic) to ``costs``,
    weight each sampled sequence by ``exp(-(cost - min) / temperature)`` normalised, and
    return the weighted mean of ``controls`` ``(B, T, 3)``: the new sequence ``(T, 3)``."""
    B, T = controls.shape[0], controls.shape[1]
    axes = (0, 2, 1)
    for a in axes:
        if (a == 1 and not holonomic) or (a == 2 and std[2] <= 0.0):
            continue
        g = gamma / (std[a] * std[a])
        for b in range(B):
            s = 0.0
            for t in range(T):
                s += (controls[b, t, a] - sequence[t, a]) * sequence[t, a]
            costs[b] += g * s
    low = costs.min()
    weights = np.exp(-(costs - low) / temperature)
    weights /= weights.sum()
    out = np.zeros((T, 3))
    for b in range(B):
        wb = weights[b]
        if wb == 0.0:
            continue
        for t in range(T):
            for a in range(3):
                out[t, a] += wb * controls[b, t, a]
    if not holonomic:
        out[:, 1] = 0.0
    return out


@numba.njit(cache=True)
def savitzky_golay(sequence: Vec, history: Vec, order: int, offset: int) -> None:
    """``utils::savitskyGolayFilter``: smooth each axis of ``sequence`` ``(T, 3)`` in place
    with a 9-point window (quadratic coefficients ``[-21, 14, 39, 54, 59, 54, 39, 14, -21] /
    231``; ``order`` 1: a moving average), the last 4 commands ``history`` ``(4, 3)``
    before it and its last point repeated after it; the last point is kept. Then the
    history takes the point ``offset`` (the command sent)."""
    if order == 1:
        f = np.full(9, 1.0 / 9.0)
    else:
        f = np.array([-21.0, 14.0, 39.0, 54.0, 59.0, 54.0, 39.0, 14.0, -21.0]) / 231.0
    n = sequence.shape[0] - 1
    if n < 20:
        return
    raw = sequence.copy()
    window = np.empty(9)
    for a in range(3):
        for i in range(4):
            window[i] = history[i, a]
        for i in range(5):
            window[4 + i] = raw[i, a]
        for idx in range(n):
            s = 0.0
            for i in range(9):
                s += window[i] * f[i]
            sequence[idx, a] = s
            for i in range(8):
                window[i] = window[i + 1]
            window[8] = raw[idx + 5, a] if idx + 5 < n else raw[n, a]
    for i in range(3):
        history[i, :] = history[i + 1, :]
    history[3, :] = sequence[offset, :]


@numba.njit(cache=True)
def constrain_sequence(
    sequence: Vec,
    speed: Vec,
    limits: Vec,
    first_dt: float,
    dt: float,
    holonomic: bool,
    pin: bool,
) -> None:
    """``applyControlSequenceConstraints``: clip ``sequence`` ``(T, 3)`` in place to the
    speed limits ``limits = [vx_max, vx_min, wz_max, a_max, alpha_max]`` (a holonomic
    robot: its speed to ``vx_max``) and each step to the change the accelerations allow
    from the step before (``first_dt`` for the first, from ``speed``; ``dt`` after); with
    ``pin`` (the sequence shifts) its first point is ``speed`` itself."""
    vx, vy, wz = speed[0], speed[1] if holonomic else 0.0, speed[2]
    if pin:
        sequence[0, 0], sequence[0, 1], sequence[0, 2] = vx, vy, wz
    h = first_dt
    for t in range(sequence.shape[0]):
        if t == 1:
            h = dt
        up, turn = limits[3] * h, limits[4] * h
        if holonomic:
            cx, cy = sequence[t, 0], sequence[t, 1]
            n = math.hypot(cx, cy)
            if n > limits[0]:
                cx, cy = cx * limits[0] / n, cy * limits[0] / n
            dx, dy = cx - vx, cy - vy
            n = math.hypot(dx, dy)
            if n > up:
                dx, dy = dx * up / n, dy * up / n
            vx, vy = vx + dx, vy + dy
        else:
            vx = _accel(vx, min(max(sequence[t, 0], limits[1]), limits[0]), up, up)
            vy = 0.0
        wz = min(max(min(max(sequence[t, 2], -limits[2]), limits[2]), wz - turn), wz + turn)
        sequence[t, 0], sequence[t, 1], sequence[t, 2] = vx, vy, wz
