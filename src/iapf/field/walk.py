"""The compiled stepping loop: fixed steps along the resultant force, until an event.

:func:`walk` runs iterations ``k0 + 1 .. k_max`` of one run and stops at the first event:
the goal reached, a collision, a trap (the position barely moved over the last ``t``
steps, or the force vanished) or the iteration limit. The caller (:mod:`iapf.field.simulate`)
owns everything that is not a step: planning targets, answering traps, building results.

The improved method is attracted to a point that slides along the *chain* of its targets
(the polyline from where the targets were planned, through every target, to the goal),
``lookahead`` metres ahead of the robot's progress along it, and its steps are guarded:
a step whose swept disc would touch an obstacle is shortened to one that keeps clear.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from ..nrtfree import inlined, refcount_free
from ..world.packed import Packed
from ..world.queries import (
    clearance_in,
    found_buffer,
    packed_near_sides,
    part_buffer,
    segment_clearance_in,
)
from .chain import chain_carrot, chain_progress
from .forces import SIDE, SIDE_COLUMNS, resultant

__all__ = [
    "Motion",
    "walk",
    "force_at",
    "force_once",
    "LIMIT",
    "REACHED",
    "COLLIDED",
    "TRAPPED",
]

Vec = NDArray[np.float64]

LIMIT, REACHED, COLLIDED, TRAPPED = 0, 1, 2, 3

# The slots of the ``state`` array that :func:`walk` reads and writes back (its docstring)
STEP, MAX_STEPS, CHECK_FROM, PATH_LEN, FORCES_LEN, VERTEX, TARGETS_REACHED, TARGET_BASE = range(8)
STATE_SLOTS = 8
SETTLE_EVALS = 2
REVERSAL_COS = -0.866
"""A sub-step that turns the robot back by more than 150 degrees is a trap: the field
oscillates about a minimum."""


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
    lookahead: float
    settle: bool
    interval: int
    trap_radius: float
    guard: bool
    substeps: int
    ramp: float


class _Scratch(NamedTuple):
    ids: NDArray[np.int64]
    dist: Vec
    qx: Vec
    qy: Vec
    weight: Vec
    sides: Vec  # the sides chosen at this step, per near point
    parts: NDArray[np.int64]  # the candidate parts of a query
    found: Vec  # their distances and nearest points


@numba.njit(cache=True)
def _scratch(w: Packed) -> _Scratch:
    m = 2 * max(w.obstacles, 1)  # each obstacle's nearest point and its other side
    return _Scratch(
        np.empty(m, dtype=np.int64),
        np.empty(m),
        np.empty(m),
        np.empty(m),
        np.empty(m),
        np.empty(m),
        part_buffer(w),
        found_buffer(w),
    )


@inlined
def _near(w: Packed, m: Motion, s: _Scratch, x: float, y: float) -> tuple[int, int, float]:
    """The near points into ``s`` (see :func:`~iapf.world.queries.packed_near_sides`) and the gap
    between the robot's boundary and the nearest of them (``rho0`` when none is in reach)."""
    main, k = packed_near_sides(
        w, x, y, m.rho0 + m.radius, s.ids, s.dist, s.qx, s.qy, s.weight, s.parts, s.found
    )
    gap = m.rho0
    for j in range(main):
        gap = min(gap, s.dist[j] - m.radius)
    return main, k, gap


@inlined
def _field(
    m: Motion,
    s: _Scratch,
    main: int,
    k: int,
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
    """The resultant force at (x, y) from the near points that :func:`_near` found."""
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
        m.ramp,
        s.ids,
        s.dist,
        s.qx,
        s.qy,
        s.weight,
        main,
        k,
        sides,
        memory,
        remember,
        s.sides,
    )


@refcount_free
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
    main, k, _ = _near(w, m, s, x, y)
    return _field(m, s, main, k, x, y, tx, ty, gx, gy, sides, memory, remember)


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


@inlined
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


@inlined
def _passes_within(
    ax: float, ay: float, bx: float, by: float, px: float, py: float, tol: float
) -> bool:
    dx, dy = bx - ax, by - ay
    t = min(max(((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy), 0.0), 1.0)
    return math.hypot(ax + t * dx - px, ay + t * dy - py) <= tol


GUARD_BISECTIONS = 12


@inlined
def _guard(
    w: Packed, m: Motion, s: _Scratch, x: float, y: float, nx_: float, ny_: float
) -> tuple[float, float]:
    """The step from (x, y) towards (nx_, ny_), shortened until its swept disc keeps clear.

    The robot keeps a gap of ``min(length / 100, half its clearance now)`` beyond its radius
    (so it is never left touching an obstacle); the longest such part of the step is found
    by bisection (the clearance of a segment can only fall as it grows). The start of the
    step is clear, so the result always is.
    """
    h = math.hypot(nx_ - x, ny_ - y)
    now = clearance_in(w, x, y, m.radius + 2.0 * h, s.parts)
    gap = min(0.01 * h, 0.5 * (now - m.radius))
    keep = m.radius + gap
    if segment_clearance_in(w, x, y, nx_, ny_, keep + 1e-9, s.parts) >= keep:
        return nx_, ny_
    lo, hi = 0.0, 1.0
    for _ in range(GUARD_BISECTIONS):
        mid = 0.5 * (lo + hi)
        px, py = x + mid * (nx_ - x), y + mid * (ny_ - y)
        if segment_clearance_in(w, x, y, px, py, keep + 1e-9, s.parts) >= keep:
            lo = mid
        else:
            hi = mid
    return x + lo * (nx_ - x), y + lo * (ny_ - y)


@inlined
def _forget(sides: Vec, memory: NDArray[np.int64]) -> None:
    for j in range(memory[0]):
        sides[memory[1 + j], SIDE] = 0.0
    memory[0] = 0


@refcount_free
def _substep(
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
) -> tuple[float, float, float, float, bool, bool, float]:
    """One sub-step of ``step / substeps`` metres along the force at (x, y), settled and
    guarded: ``(x', y', fx, fy, moved, clear, gap)``; not moved when the force vanished or
    the guard left no room; clear when the step is known to keep clear of every obstacle (no
    obstacle within its length of the robot, or the guard checked it); ``gap`` the robot's
    clearance at (x, y) beyond its radius, up to ``rho0``."""
    main, k, gap = _near(w, m, s, x, y)
    fx, fy = _field(m, s, main, k, x, y, tx, ty, gx, gy, sides, memory, remember)
    norm = math.hypot(fx, fy)
    if not (norm > 1e-12) or not math.isfinite(norm):
        return x, y, fx, fy, False, True, gap
    h = m.step / m.substeps
    nx_, ny_ = x + h * fx / norm, y + h * fy / norm
    if m.improved and m.settle and k > 0:
        nx_, ny_ = _settle(w, m, s, x, y, nx_, ny_, fx, fy, tx, ty, gx, gy, sides, memory)
    clear = gap > h * (1.0 + 1e-9)  # the settled step keeps the length h
    if m.guard and not clear:
        nx_, ny_ = _guard(w, m, s, x, y, nx_, ny_)
        clear = True
    return nx_, ny_, fx, fy, not (nx_ == x and ny_ == y), clear, gap


@inlined
def _chord_clear(
    w: Packed,
    m: Motion,
    s: _Scratch,
    ax: float,
    ay: float,
    bx: float,
    by: float,
    low: float,
    travelled: float,
    last: float,
) -> bool:
    """Whether the recorded segment from the step's start (ax, ay) to (bx, by) keeps the
    robot clear, ``low`` being the least gap at the sub-steps' starts so far, ``travelled``
    the length of the moves to (bx, by) and ``last`` that of the last of them. A point of
    the chord lies within ``travelled / 2`` of one of its ends; the start's gap is at least
    ``low`` and the end's at least ``low - last`` (it is ``last`` from a start whose gap is
    known), so most chords need no query."""
    if low - last > 0.5 * travelled * (1.0 + 1e-9):
        return True
    return segment_clearance_in(w, ax, ay, bx, by, m.radius + 1e-9, s.parts) > m.radius


@numba.njit(cache=True)
def walk(
    w: Packed,
    m: Motion,
    gx: float,
    gy: float,
    chain: Vec,
    cum: Vec,
    state: NDArray[np.int64],
    progress: Vec,
    path: Vec,
    forces: Vec,
    attraction: Vec,
    target_of: NDArray[np.int64],
    sides: Vec,
    memory: NDArray[np.int64],
) -> int:
    """Step until an event; returns LIMIT, REACHED, COLLIDED or TRAPPED.

    ``state`` = ``[k, k_max, check_from, path_len, forces_len, vertex, reached, base]`` is
    read and written back: ``k`` the last iteration done, ``vertex`` the first vertex of
    ``chain`` not yet passed. ``chain`` (``(K, 2)``, the goal last) is the polyline the
    attraction point slides along, ``cum`` its cumulative lengths, and ``progress[0]`` the
    robot's arc length along it; a chain of one point is the goal alone. An iteration moves
    ``step`` along the field in ``substeps`` equal sub-steps and records where it ends.
    ``path`` has room for ``k_max + 1`` rows, ``forces``, ``attraction`` and ``target_of``
    for ``k_max``: at the start of step ``i``, ``forces[i]`` is the resultant force,
    ``attraction[i]`` the point it attracts to and ``target_of[i]`` the target that point
    heads for, as an index into the run's list of all targets (``base + vertex - 1``), or
    -1 when the run has no targets.
    """
    s = _scratch(w)
    # True, but as a run-time value: a literal constant would compile every kernel it
    # reaches a second time for the probes' False
    remember = m.interval > 0
    k, k_max, check_from = state[0], state[1], state[2]
    n, nf, vi, reached, base = state[3], state[4], state[5], state[6], state[7]
    sigma = progress[0]
    window = 2.0 * (m.lookahead + m.step)
    last = len(chain) - 1
    x, y = path[n - 1, 0], path[n - 1, 1]
    hx, hy = 0.0, 0.0
    code = LIMIT
    while k < k_max:
        k += 1
        stuck = False
        moved = False
        # the path records where each step ends: a step ends early rather than record a
        # chord that cuts a corner its sub-steps went round
        ax, ay = x, y
        low = np.inf
        travelled = 0.0
        for j in range(m.substeps):
            sigma = chain_progress(chain, cum, x, y, sigma, window)
            while vi < last and cum[vi] <= sigma:
                vi += 1
                if vi > 1:
                    reached += 1
                # a side was chosen to reach the old target; the next may lie the other way
                _forget(sides, memory)
            tx, ty, ahead = chain_carrot(chain, cum, x, y, sigma, m.lookahead)
            nx_, ny_, fx, fy, ok, clear, gap = _substep(
                w, m, s, x, y, tx, ty, gx, gy, sides, memory, remember
            )
            low = min(low, gap)
            dx, dy = nx_ - x, ny_ - y
            if ok and m.improved and (dx * hx + dy * hy) < REVERSAL_COS * math.hypot(dx, dy):
                ok = False  # the field turned the robot back: it oscillates about a minimum
            if not ok:
                stuck = True
                break
            hl = math.hypot(dx, dy)
            hx, hy = dx / hl, dy / hl
            if j == 0:
                forces[nf, 0] = fx
                forces[nf, 1] = fy
                attraction[nf, 0] = tx
                attraction[nf, 1] = ty
                target_of[nf] = base + ahead - 1 if base >= 0 else -1
                nf += 1
            moved = True
            if not clear and segment_clearance_in(w, x, y, nx_, ny_, m.radius + 1e-9, s.parts) <= (
                m.radius
            ):
                x, y = nx_, ny_
                code = COLLIDED
                break
            if _passes_within(x, y, nx_, ny_, gx, gy, m.tolerance) and (
                segment_clearance_in(w, x, y, gx, gy, m.radius + 1e-9, s.parts) > m.radius
            ):
                # the robot stops at the goal on its way through the tolerance disc (the
                # straight move to the goal must be clear too: the step's end is not it)
                leg = math.hypot(gx - x, gy - y)
                if j > 0 and not _chord_clear(w, m, s, ax, ay, gx, gy, low, travelled + leg, leg):
                    break  # the step ends here; the next one starts with the move to the goal
                x, y = gx, gy
                code = REACHED
                break
            if j > 0 and not _chord_clear(w, m, s, ax, ay, nx_, ny_, low, travelled + hl, hl):
                break  # the step ends at (x, y), whose chord was clear
            travelled += hl
            x, y = nx_, ny_
        if moved:
            path[n, 0] = x
            path[n, 1] = y
            n += 1
        if code != LIMIT:
            break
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
    state[0], state[3], state[4], state[5], state[6] = k, n, nf, vi, reached
    progress[0] = sigma
    return code
