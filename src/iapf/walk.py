"""The compiled stepping loop: fixed steps along the resultant force, until an event.

:func:`walk` runs iterations ``k0 + 1 .. k_max`` of one run and stops at the first event:
the goal reached, a collision, a trap (the position barely moved over the last ``t``
steps, or the force vanished) or the iteration limit. The caller (:mod:`iapf.simulate`)
owns everything that is not a step: planning targets, answering traps, building results.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from .fields import SIDE, SIDE_COLUMNS, resultant
from .packed import Packed, packed_near, packed_segment_clearance

__all__ = ["Motion", "walk", "force_at", "force_once", "LIMIT", "REACHED", "COLLIDED", "TRAPPED"]

Vec = NDArray[np.float64]

LIMIT, REACHED, COLLIDED, TRAPPED = 0, 1, 2, 3
SETTLE_EVALS = 8


class Motion(NamedTuple):
    """The parameters of a run, as the kernels take them."""

    improved: bool
    xi: float
    eta: float
    rho0: float
    n: float
    radius: float
    rho_g_to_goal: bool
    step: float
    tolerance: float
    switch: float
    settle: bool
    interval: int
    trap_radius: float


class _Scratch(NamedTuple):
    ids: NDArray[np.int64]
    dist: Vec
    qx: Vec
    qy: Vec


@numba.njit(cache=True)
def _scratch(w: Packed) -> _Scratch:
    m = max(w.obstacles, 1)
    return _Scratch(np.empty(m, dtype=np.int64), np.empty(m), np.empty(m), np.empty(m))


@numba.njit(cache=True)
def _force(
    w: Packed,
    m: Motion,
    s: _Scratch,
    x: float,
    y: float,
    tx: float,
    ty: float,
    gx: float,
    gy: float,
    sides: Vec,
    memory: NDArray[np.int64],
    remember: bool,
) -> tuple[float, float]:
    k = packed_near(w, x, y, m.rho0 + m.radius, s.ids, s.dist, s.qx, s.qy)
    rx, ry = (gx, gy) if m.rho_g_to_goal else (tx, ty)
    return resultant(
        x,
        y,
        tx,
        ty,
        rx,
        ry,
        m.improved,
        m.xi,
        m.eta,
        m.rho0,
        m.n,
        m.radius,
        s.ids,
        s.dist,
        s.qx,
        s.qy,
        k,
        sides,
        memory,
        remember,
    )


@numba.njit(cache=True)
def force_once(
    w: Packed,
    m: Motion,
    x: float,
    y: float,
    tx: float,
    ty: float,
    gx: float,
    gy: float,
    sides: Vec,
    memory: NDArray[np.int64],
    remember: bool,
) -> tuple[float, float]:
    """The resultant force at one point, with the side memory (see :func:`walk`)."""
    return _force(w, m, _scratch(w), x, y, tx, ty, gx, gy, sides, memory, remember)


@numba.njit(cache=True)
def force_at(w: Packed, m: Motion, points: Vec, tx: float, ty: float, gx: float, gy: float) -> Vec:
    """The resultant force at each of ``points`` (``(N, 2)``), no side memory kept."""
    s = _scratch(w)
    probe = m.interval < 0  # False, but not a literal: see walk()
    sides = np.zeros((max(w.obstacles, 1), SIDE_COLUMNS))
    memory = np.zeros(max(w.obstacles, 1) + 1, dtype=np.int64)
    out = np.empty_like(points)
    for i in range(len(points)):
        fx, fy = _force(w, m, s, points[i, 0], points[i, 1], tx, ty, gx, gy, sides, memory, probe)
        out[i, 0] = fx
        out[i, 1] = fy
    return out


@numba.njit(cache=True)
def _settle(
    w: Packed,
    m: Motion,
    s: _Scratch,
    x: float,
    y: float,
    nx_: float,
    ny_: float,
    fx: float,
    fy: float,
    tx: float,
    ty: float,
    gx: float,
    gy: float,
    sides: Vec,
    memory: NDArray[np.int64],
) -> tuple[float, float]:
    """Stop a fixed step from overshooting the field's equilibrium across the way.

    Across the direction to the target, a stiff field (a narrow corridor, where the
    improved repulsion is scaled by ``rho_g**n``) makes a fixed step jump past the line
    where the sideways force vanishes, so the robot zig-zags. When the sideways force at
    the end of the step has the opposite sign to the one at its start, the sideways part
    of the step is cut to that line by Illinois regula falsi (a few probes, which do not
    touch the side memory), and the step keeps its length by going further along.
    """
    ux, uy = tx - x, ty - y
    dist = math.hypot(ux, uy)
    if dist <= 0.0:
        return nx_, ny_
    ux, uy = ux / dist, uy / dist
    px, py = -uy, ux  # across the way
    dx, dy = nx_ - x, ny_ - y
    step = math.hypot(dx, dy)
    forward = 1.0 if dx * ux + dy * uy >= 0.0 else -1.0
    lo, f_lo = 0.0, fx * px + fy * py
    hi = dx * px + dy * py
    probe = m.interval < 0  # False, but not a literal: see walk()
    hx, hy = _force(w, m, s, nx_, ny_, tx, ty, gx, gy, sides, memory, probe)
    f_hi = hx * px + hy * py
    if f_lo * f_hi >= 0.0:
        return nx_, ny_
    kept_lo = False
    for _ in range(SETTLE_EVALS):
        mid = hi - f_hi * (hi - lo) / (f_hi - f_lo)
        along = forward * math.sqrt(max(step * step - mid * mid, 0.0))
        qx, qy = _force(
            w,
            m,
            s,
            x + mid * px + along * ux,
            y + mid * py + along * uy,
            tx,
            ty,
            gx,
            gy,
            sides,
            memory,
            probe,
        )
        f_mid = qx * px + qy * py
        if f_mid * f_hi < 0.0:
            lo, f_lo = hi, f_hi
            kept_lo = False
        else:
            if kept_lo:
                f_lo *= 0.5  # the Illinois step: stop the same end being kept for ever
            kept_lo = True
        hi, f_hi = mid, f_mid
        if f_mid == 0.0:
            break
    along = forward * math.sqrt(max(step * step - hi * hi, 0.0))
    return x + hi * px + along * ux, y + hi * py + along * uy


@numba.njit(cache=True)
def _passes_within(
    ax: float, ay: float, bx: float, by: float, px: float, py: float, tol: float
) -> bool:
    dx, dy = bx - ax, by - ay
    t = min(max(((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy), 0.0), 1.0)
    return math.hypot(ax + t * dx - px, ay + t * dy - py) <= tol


@numba.njit(cache=True)
def _forget(sides: Vec, memory: NDArray[np.int64]) -> None:
    for j in range(memory[0]):
        sides[memory[1 + j], SIDE] = 0.0
    memory[0] = 0


@numba.njit(cache=True)
def walk(
    w: Packed,
    m: Motion,
    gx: float,
    gy: float,
    targets: Vec,
    state: NDArray[np.int64],
    path: Vec,
    forces: Vec,
    target_of: NDArray[np.int64],
    sides: Vec,
    memory: NDArray[np.int64],
) -> int:
    """Step until an event; returns LIMIT, REACHED, COLLIDED or TRAPPED.

    ``state`` = ``[k, k_max, check_from, path_len, forces_len, target, reached, base]`` is
    read and written back: ``k`` the last iteration done, ``target`` the index in
    ``targets`` of the current target. ``path`` and ``forces`` have room for ``k_max + 1``
    and ``k_max`` rows; ``target_of[i]`` receives the target of step ``i`` as an index into
    the run's list of all targets (``base + target``), or -1 when the run has no targets.
    """
    s = _scratch(w)
    # True, but as a run-time value: a literal constant would compile every kernel it
    # reaches a second time for the probes' False
    remember = m.interval > 0
    k, k_max, check_from = state[0], state[1], state[2]
    n, nf, ti, reached, base = state[3], state[4], state[5], state[6], state[7]
    x, y = path[n - 1, 0], path[n - 1, 1]
    code = LIMIT
    while k < k_max:
        k += 1
        while (
            ti < len(targets) - 1 and math.hypot(x - targets[ti, 0], y - targets[ti, 1]) <= m.switch
        ):
            ti += 1
            reached += 1
            # a side was chosen to reach the old target; the new one may lie the other way
            _forget(sides, memory)
        tx, ty = targets[ti, 0], targets[ti, 1]
        fx, fy = _force(w, m, s, x, y, tx, ty, gx, gy, sides, memory, remember)
        norm = math.hypot(fx, fy)
        stuck = not (norm > 1e-12) or not math.isfinite(norm)
        if not stuck:
            nx_, ny_ = x + m.step * fx / norm, y + m.step * fy / norm
            if m.improved and m.settle:
                nx_, ny_ = _settle(w, m, s, x, y, nx_, ny_, fx, fy, tx, ty, gx, gy, sides, memory)
            forces[nf, 0] = fx
            forces[nf, 1] = fy
            target_of[nf] = base + ti if base >= 0 else -1
            nf += 1
            if packed_segment_clearance(w, x, y, nx_, ny_, m.radius + 1e-9) <= m.radius:
                path[n, 0] = nx_
                path[n, 1] = ny_
                n += 1
                code = COLLIDED
                break
            if _passes_within(x, y, nx_, ny_, gx, gy, m.tolerance) and (
                packed_segment_clearance(w, x, y, gx, gy, m.radius + 1e-9) > m.radius
            ):
                # the robot stops at the goal on its way through the tolerance disc (the
                # straight move to the goal must be clear too: the step's end is not it)
                x, y = gx, gy
                path[n, 0] = x
                path[n, 1] = y
                n += 1
                code = REACHED
                break
            x, y = nx_, ny_
            path[n, 0] = x
            path[n, 1] = y
            n += 1
        due = (k - check_from) % m.interval == 0 and k - check_from >= m.interval
        if stuck or (
            due
            and math.hypot(
                path[n - 1, 0] - path[n - 1 - m.interval, 0],
                path[n - 1, 1] - path[n - 1 - m.interval, 1],
            )
            < m.trap_radius
        ):
            code = TRAPPED
            break
    state[0], state[3], state[4], state[5], state[6] = k, n, nf, ti, reached
    return code
