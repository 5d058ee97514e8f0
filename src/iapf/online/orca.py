"""ORCA: Optimal Reciprocal Collision Avoidance for discs (J. van den Berg, S. J. Guy,
M. Lin, D. Manocha, "Reciprocal n-body collision avoidance", Robotics Research, ISRR
2009, Springer Tracts in Advanced Robotics 70, 2011), as the RVO2 library computes it.

Each agent picks its new velocity alone, from the positions and the present velocities
of its neighbours. A neighbour ``j`` forbids the velocities that would bring the two
discs into contact within ``time_horizon`` seconds (the velocity obstacle, a cone cut off
by a disc of radius ``(r_i + r_j) / tau`` around ``(p_j - p_i) / tau``). The smallest
change ``u`` of the relative velocity that leaves the velocity obstacle gives one
half-plane of permitted velocities: its boundary passes through ``v + u / 2`` (each agent
takes half of the avoidance, trusting the other to take the other half) perpendicular to
``u``. Static obstacles (zero velocity, full responsibility: the line passes through
``v + u``) are given points or discs with their own ``time_horizon_obst``. Overlapping
discs ask for the relative velocity that separates them within one ``time_step``.

The new velocity is the one nearest the preferred velocity inside every half-plane and
the ``max_speed`` disc: a randomised-incremental 2-d linear program (``linearProgram2``
of RVO2, which calls the 1-d program on a line, ``linearProgram1``). When the half-planes
leave no room (a dense crowd), RVO2's ``linearProgram3`` takes the velocity that least
violates the agents' half-planes (it minimises the largest distance by which one is
violated, a 3-d linear program projected to 2-d), while the obstacles' half-planes stay
hard. Neighbours are the ``max_neighbors`` nearest agents within ``neighbor_dist`` of the
agent's centre, and the static points within ``time_horizon_obst * max_speed`` of its
boundary, nearest first (RVO2's k-d tree queries give the same sets in the same order).

Why our own code and not a package: ``pyrvo`` (PyPI) binds the RVO2 C++ sources through
RVO2's simulator object, which owns the agents and the time step, and it requires the
ir-sim simulator (with matplotlib, scipy and shapely); CrowdNav's binding (Python-RVO2)
is built from source. The people of :mod:`iapf.online.pedestrians` step inside a compiled
kernel of the simulator, 100 times a simulated second, and the ``orca`` controller
solves one agent's program from the robot's tracks and scan: both call the same compiled
function here, a few microseconds an agent, with no simulator object to rebuild each
step (CrowdNav rebuilds one per person per step). This module imports nothing of iapf,
so the truth's people and the robot's controller share it without either reaching the
other. RVO2 itself is the reference of the tests: its velocities on 100 seeded scenes
(``tools/rvo2_reference.py``, run with pyrvo) agree with ours within 1e-5 m/s for 99 %
of the agents and within 1e-3 for all (RVO2 computes in float32), and its walk of six
people across CrowdNav's circle for 20 s with the ``orca`` people's within 1e-4 m.

Examples
--------
>>> import numpy as np
>>> alone = np.empty((0, 5))
>>> orca_velocity(0.0, 0.0, 0.0, 0.0, 0.3, 1.0, 2.0, 0.0, alone, -1, np.empty((0, 3)),
...               10.0, 10, 5.0, 5.0, 0.25)
(1.0, 0.0)
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "orca_velocity",
    "reciprocal_velocities",
    "agent_line",
    "linear_program",
    "EPSILON",
]

Vec = NDArray[np.float64]
EPSILON = 1e-5
"""RVO2's ``RVO_EPSILON``: lines this close to parallel are taken as parallel."""


@numba.njit(cache=True)
def _det(ax: float, ay: float, bx: float, by: float) -> float:
    return ax * by - ay * bx


@numba.njit(cache=True)
def agent_line(
    rpx: float,
    rpy: float,
    rvx: float,
    rvy: float,
    combined_radius: float,
    time_horizon: float,
    time_step: float,
    share: float,
) -> tuple[float, float, float, float]:
    """The ORCA half-plane against one disc: ``(ux, uy, dx, dy)``, the smallest change
    ``u`` of the relative velocity that leaves the velocity obstacle, and the direction
    ``d`` of the boundary line (the permitted side lies to its left).

    ``rp`` is the other's position less the agent's, ``rv`` the agent's velocity less
    the other's; the line passes through ``v + share * u`` (``share`` 0.5: reciprocal).

    Examples
    --------
    Closing at 0.8 m/s on a disc 1 m ahead (0.5 m of radii), 0.3 m/s too fast for a
    horizon of 1 s: the line asks for ``vx <= v - 0.15``, half of it.

    >>> agent_line(1.0, 0.0, 0.8, 0.0, 0.5, 1.0, 0.1, 0.5)
    (-0.30000000000000004, 0.0, 0.0, 1.0)
    """
    dist_sq = rpx * rpx + rpy * rpy
    r = combined_radius
    r_sq = r * r
    if dist_sq > r_sq:
        inv_tau = 1.0 / time_horizon
        wx, wy = rvx - inv_tau * rpx, rvy - inv_tau * rpy  # from the cut-off centre
        w_sq = wx * wx + wy * wy
        dot = wx * rpx + wy * rpy
        if dot < 0.0 and dot * dot > r_sq * w_sq:  # nearest the cut-off circle
            wl = math.sqrt(w_sq)
            nx, ny = wx / wl, wy / wl
            dx, dy = ny, -nx
            ux, uy = (r * inv_tau - wl) * nx, (r * inv_tau - wl) * ny
        else:  # nearest a leg
            leg = math.sqrt(dist_sq - r_sq)
            if _det(rpx, rpy, wx, wy) > 0.0:  # the left leg
                dx = (rpx * leg - rpy * r) / dist_sq
                dy = (rpx * r + rpy * leg) / dist_sq
            else:  # the right leg
                dx = -(rpx * leg + rpy * r) / dist_sq
                dy = -(-rpx * r + rpy * leg) / dist_sq
            along = rvx * dx + rvy * dy
            ux, uy = along * dx - rvx, along * dy - rvy
    else:  # overlapping: separate within one time step
        inv_dt = 1.0 / time_step
        wx, wy = rvx - inv_dt * rpx, rvy - inv_dt * rpy
        wl = math.hypot(wx, wy)
        if wl > 0.0:
            nx, ny = wx / wl, wy / wl
        else:  # the relative velocity at the centre: move straight apart
            d = math.sqrt(dist_sq)
            nx, ny = (-rpx / d, -rpy / d) if d > 0.0 else (1.0, 0.0)
        dx, dy = ny, -nx
        ux, uy = (r * inv_dt - wl) * nx, (r * inv_dt - wl) * ny
    return ux, uy, dx, dy


@numba.njit(cache=True)
def _lp1(
    lines: Vec, line_no: int, radius: float, optx: float, opty: float, direction_opt: bool
) -> tuple[bool, float, float]:
    """RVO2's ``linearProgram1``: the best point on line ``line_no`` within the speed
    disc and the half-planes of lines ``0 .. line_no - 1``; False when there is none."""
    px, py, dx, dy = lines[line_no, 0], lines[line_no, 1], lines[line_no, 2], lines[line_no, 3]
    dot = px * dx + py * dy
    disc = dot * dot + radius * radius - (px * px + py * py)
    if disc < 0.0:  # the speed disc lies wholly outside this half-plane
        return False, 0.0, 0.0
    s = math.sqrt(disc)
    t_left, t_right = -dot - s, -dot + s
    for i in range(line_no):
        denominator = _det(dx, dy, lines[i, 2], lines[i, 3])
        numerator = _det(lines[i, 2], lines[i, 3], px - lines[i, 0], py - lines[i, 1])
        if abs(denominator) <= EPSILON:  # (nearly) parallel
            if numerator < 0.0:
                return False, 0.0, 0.0
            continue
        t = numerator / denominator
        if denominator >= 0.0:  # line i bounds this one on the right
            t_right = min(t_right, t)
        else:
            t_left = max(t_left, t)
        if t_left > t_right:
            return False, 0.0, 0.0
    if direction_opt:
        t = t_right if optx * dx + opty * dy > 0.0 else t_left
    else:
        t = min(max(dx * (optx - px) + dy * (opty - py), t_left), t_right)
    return True, px + t * dx, py + t * dy


@numba.njit(cache=True)
def _lp2(
    lines: Vec, n: int, radius: float, optx: float, opty: float, direction_opt: bool
) -> tuple[int, float, float]:
    """RVO2's ``linearProgram2``: the point of the speed disc within the half-planes of
    lines ``0 .. n - 1`` nearest ``opt`` (or furthest along the unit direction ``opt``);
    returns the line it failed on (``n`` on success) and the point."""
    if direction_opt:
        rx, ry = optx * radius, opty * radius
    elif optx * optx + opty * opty > radius * radius:
        norm = math.hypot(optx, opty)
        rx, ry = optx / norm * radius, opty / norm * radius
    else:
        rx, ry = optx, opty
    for i in range(n):
        if _det(lines[i, 2], lines[i, 3], lines[i, 0] - rx, lines[i, 1] - ry) > 0.0:
            ok, qx, qy = _lp1(lines, i, radius, optx, opty, direction_opt)
            if not ok:
                return i, rx, ry
            rx, ry = qx, qy
    return n, rx, ry


@numba.njit(cache=True)
def _lp3(
    lines: Vec, n: int, n_obstacle: int, begin: int, radius: float, rx: float, ry: float
) -> tuple[float, float]:
    """RVO2's ``linearProgram3``: from line ``begin`` on, the velocity that minimises the
    largest violation of the agents' half-planes (the obstacles' lines, the first
    ``n_obstacle``, stay hard)."""
    proj = np.empty((n, 4))
    distance = 0.0
    for i in range(begin, n):
        dix, diy = lines[i, 2], lines[i, 3]
        if _det(dix, diy, lines[i, 0] - rx, lines[i, 1] - ry) > distance:
            m: int = np.int64(0)  # type: ignore[assignment]
            for j in range(n_obstacle):
                for q in range(4):  # (not a row from an array: numba's shape errors)
                    proj[m, q] = lines[j, q]
                m += 1
            for j in range(n_obstacle, i):
                djx, djy = lines[j, 2], lines[j, 3]
                determinant = _det(dix, diy, djx, djy)
                if abs(determinant) <= EPSILON:  # parallel
                    if dix * djx + diy * djy > 0.0:  # the same way: no new constraint
                        continue
                    qx = 0.5 * (lines[i, 0] + lines[j, 0])
                    qy = 0.5 * (lines[i, 1] + lines[j, 1])
                else:
                    t = (
                        _det(djx, djy, lines[i, 0] - lines[j, 0], lines[i, 1] - lines[j, 1])
                        / determinant
                    )
                    qx, qy = lines[i, 0] + t * dix, lines[i, 1] + t * diy
                ex, ey = djx - dix, djy - diy
                norm = math.hypot(ex, ey)
                proj[m, 0], proj[m, 1], proj[m, 2], proj[m, 3] = qx, qy, ex / norm, ey / norm
                m += 1
            fail, qx, qy = _lp2(proj, m, radius, -diy, dix, np.bool_(True))  # type: ignore[arg-type]
            # a failure here is floating-point error (the result is feasible by
            # construction): keep the last result, as RVO2 does
            if fail >= m:
                rx, ry = qx, qy
            distance = _det(dix, diy, lines[i, 0] - rx, lines[i, 1] - ry)
    return rx, ry


@numba.njit(cache=True)
def linear_program(
    lines: Vec, n: int, n_obstacle: int, radius: float, optx: float, opty: float
) -> tuple[float, float, bool]:
    """The velocity within the speed disc ``radius`` and the half-planes of the first
    ``n`` rows of ``lines`` (``px, py, dx, dy``: a point of the boundary and its
    direction, the permitted side to its left) nearest ``(optx, opty)``, and whether it
    satisfies them all; when none does, the least violating one (the first
    ``n_obstacle`` lines kept hard).

    Examples
    --------
    >>> import numpy as np
    >>> keep_left_of_x_half = np.array([[0.5, 0.0, 0.0, 1.0]])  # vx <= 0.5
    >>> linear_program(keep_left_of_x_half, 1, 0, 1.0, 1.0, 0.0)
    (0.5, 0.0, True)
    """
    fail, rx, ry = _lp2(lines, n, radius, optx, opty, np.bool_(False))  # type: ignore[arg-type]
    if fail < n:
        rx, ry = _lp3(lines, n, n_obstacle, fail, radius, rx, ry)
        return rx, ry, False
    return rx, ry, True


@numba.njit(cache=True)
def _nearest(d_sq: Vec, limit_sq: float, k: int) -> NDArray[np.int64]:
    """The indices of the (at most) ``k`` smallest ``d_sq`` below ``limit_sq``, nearest
    first (ties: the lower index first)."""
    order = np.argsort(d_sq, kind="mergesort")
    out = np.empty(min(k, len(d_sq)), dtype=np.int64)
    m = 0
    for i in order:
        if m == len(out) or d_sq[i] >= limit_sq:
            break
        out[m] = i
        m += 1
    return out[:m]


@numba.njit(cache=True)
def orca_velocity(
    px: float,
    py: float,
    vx: float,
    vy: float,
    radius: float,
    max_speed: float,
    prefx: float,
    prefy: float,
    agents: Vec,
    skip: int,
    statics: Vec,
    neighbor_dist: float,
    max_neighbors: int,
    time_horizon: float,
    time_horizon_obst: float,
    time_step: float,
) -> tuple[float, float]:
    """The ORCA velocity of one disc agent (centre ``p``, velocity ``v``, ``radius``).

    Parameters
    ----------
    px, py, vx, vy, radius, max_speed : float
        The agent: metres, m/s.
    prefx, prefy : float
        Its preferred velocity, m/s.
    agents : (K, 5) float64
        Rows ``x, y, vx, vy, radius`` of the agents that avoid it in turn (half the
        avoidance each); row ``skip`` is left out (the agent itself; -1: none).
    statics : (S, 3) float64
        Rows ``x, y, radius`` of static discs (points: radius 0) it avoids alone.
    neighbor_dist, max_neighbors : float, int
        The agents considered: the ``max_neighbors`` nearest within ``neighbor_dist``.
    time_horizon, time_horizon_obst : float
        Seconds for which the velocity is safe from the agents, from the static discs.
    time_step : float
        Seconds until the next decision (overlapping discs separate within it).

    Returns
    -------
    (vx, vy) : floats
        The new velocity, of speed at most ``max_speed``.

    Examples
    --------
    >>> import numpy as np
    >>> other = np.array([[2.0, 0.0, -1.0, 0.0, 0.3]])  # head on, 2 m away
    >>> vx, vy = orca_velocity(0.0, 0.0, 1.0, 0.0, 0.3, 1.0, 1.0, 0.0, other, -1,
    ...                        np.empty((0, 3)), 10.0, 10, 5.0, 5.0, 0.25)
    >>> vx < 1.0, vy != 0.0
    (True, True)
    """
    n_agents = len(agents)
    d_sq = np.empty(n_agents)
    for j in range(n_agents):
        d_sq[j] = (agents[j, 0] - px) ** 2 + (agents[j, 1] - py) ** 2
    if 0 <= skip < n_agents:
        d_sq[skip] = np.inf
    near = _nearest(d_sq, neighbor_dist * neighbor_dist, max_neighbors)
    s_sq = np.empty(len(statics))
    for j in range(len(statics)):  # by the gap between the boundaries
        gap = max(math.hypot(statics[j, 0] - px, statics[j, 1] - py) - statics[j, 2], 0.0)
        s_sq[j] = gap * gap
    reach = time_horizon_obst * max_speed + radius
    near_static = _nearest(s_sq, reach * reach, len(statics))
    lines = np.empty((len(near_static) + len(near), 4))
    # (np.int64, np.bool_: numba compiles a helper again for a literal)
    n: int = np.int64(0)  # type: ignore[assignment]
    inv_tau_obst = 1.0 / time_horizon_obst
    for j in near_static:
        rpx, rpy = statics[j, 0] - px, statics[j, 1] - py
        r = radius + statics[j, 2]
        covered = False
        for i in range(n):  # RVO2: a velocity obstacle already excluded by an obstacle line
            if (
                _det(
                    inv_tau_obst * rpx - lines[i, 0],
                    inv_tau_obst * rpy - lines[i, 1],
                    lines[i, 2],
                    lines[i, 3],
                )
                - inv_tau_obst * r
                >= -EPSILON
            ):
                covered = True
                break
        if covered:
            continue
        d = math.hypot(rpx, rpy)
        if d <= r:  # touching it: no velocity towards it (RVO2's rule at a vertex)
            lines[n, 0], lines[n, 1] = 0.0, 0.0
            lines[n, 2], lines[n, 3] = (-rpy / d, rpx / d) if d > 0.0 else (0.0, 1.0)
        else:
            ux, uy, dx, dy = agent_line(rpx, rpy, vx, vy, r, time_horizon_obst, time_step, 1.0)
            lines[n, 0], lines[n, 1], lines[n, 2], lines[n, 3] = vx + ux, vy + uy, dx, dy
        n += 1
    n_obstacle = n
    for j in near:
        ux, uy, dx, dy = agent_line(
            agents[j, 0] - px,
            agents[j, 1] - py,
            vx - agents[j, 2],
            vy - agents[j, 3],
            radius + agents[j, 4],
            time_horizon,
            time_step,
            0.5,
        )
        lines[n, 0], lines[n, 1], lines[n, 2], lines[n, 3] = vx + 0.5 * ux, vy + 0.5 * uy, dx, dy
        n += 1
    rx, ry, _ = linear_program(lines, n, n_obstacle, max_speed, prefx, prefy)
    return rx, ry


@numba.njit(cache=True)
def reciprocal_velocities(
    agents: Vec,
    max_speed: Vec,
    preferred: Vec,
    neighbor_dist: float,
    max_neighbors: int,
    time_horizon: float,
    time_step: float,
) -> Vec:
    """Every agent's ORCA velocity at once, each from the others' present velocities
    (one ``doStep`` of RVO2 before the positions move), ``(N, 2)``.

    ``agents`` are rows ``x, y, vx, vy, radius``; ``max_speed`` ``(N,)`` and
    ``preferred`` ``(N, 2)`` the agents' speed limits and preferred velocities.

    Examples
    --------
    >>> import numpy as np
    >>> two = np.array([[0.0, 0.0, 1.0, 0.0, 0.3], [5.0, 0.1, -1.0, 0.0, 0.3]])
    >>> reciprocal_velocities(two, np.ones(2), np.array([[1.0, 0.0], [-1.0, 0.0]]),
    ...                       10.0, 10, 5.0, 0.25).round(3).tolist()  # each turns aside
    [[0.99, -0.1], [-0.99, 0.1]]
    """
    n = len(agents)
    out = np.empty((n, 2))
    none = np.empty((0, 3))
    for i in range(n):
        out[i, 0], out[i, 1] = orca_velocity(
            agents[i, 0],
            agents[i, 1],
            agents[i, 2],
            agents[i, 3],
            agents[i, 4],
            max_speed[i],
            preferred[i, 0],
            preferred[i, 1],
            agents,
            i,
            none,
            neighbor_dist,
            max_neighbors,
            time_horizon,
            1.0,
            time_step,
        )
    return out
