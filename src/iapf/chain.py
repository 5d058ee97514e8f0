"""The chain of targets that the improved method's attraction point slides along.

A *chain* is a polyline ``(K, 2)`` from where the targets were planned, through every
target, to the goal, with ``cum`` its cumulative arc lengths (``cum[0] == 0``). The robot's
*progress* is the arc length of its nearest point on the chain (it never goes back), and
the attraction point is pure pursuit's look-ahead point: where the chain, followed from
the progress, leaves the circle of radius ``lookahead`` around the robot. As the robot
moves, that point moves continuously along the chain and round its corners, so the
attraction never jumps from one target to the next.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .nrtfree import inlined

__all__ = ["chain_lengths", "chain_progress", "chain_point", "chain_carrot"]

Vec = NDArray[np.float64]


def chain_lengths(chain: Vec) -> Vec:
    """Cumulative arc lengths of a chain, ``(K,)``, starting at 0.

    Examples
    --------
    >>> chain_lengths(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 6.0]])).tolist()
    [0.0, 5.0, 7.0]
    """
    steps = np.hypot(*np.diff(np.asarray(chain, np.float64).reshape(-1, 2), axis=0).T)
    return np.concatenate([[0.0], np.cumsum(steps)])


@inlined
def chain_progress(chain: Vec, cum: Vec, x: float, y: float, sigma: float, window: float) -> float:
    """Progress of (x, y) along the chain: the arc length of its nearest point in
    ``[sigma, sigma + window]`` (the earliest on ties), never less than ``sigma``."""
    best = np.inf
    out = sigma
    last = len(chain) - 1
    i = 0
    while i < last and cum[i + 1] <= sigma:
        i += 1
    while i < last and cum[i] <= sigma + window:
        ax, ay = chain[i, 0], chain[i, 1]
        dx, dy = chain[i + 1, 0] - ax, chain[i + 1, 1] - ay
        length = cum[i + 1] - cum[i]
        lo = max(sigma, cum[i]) - cum[i]
        hi = min(sigma + window, cum[i + 1]) - cum[i]
        t = ((x - ax) * dx + (y - ay) * dy) / length if length > 0.0 else 0.0
        t = min(max(t, lo), hi)
        f = t / length if length > 0.0 else 0.0
        d = math.hypot(x - ax - f * dx, y - ay - f * dy)
        if d < best:
            best = d
            out = cum[i] + t
        i += 1
    return max(out, sigma)


@inlined
def chain_point(chain: Vec, cum: Vec, s: float) -> tuple[float, float, int]:
    """The point at arc length ``s`` along the chain (clamped to its ends) and the index of
    the vertex that ends its segment."""
    last = len(chain) - 1
    if last == 0 or s >= cum[last]:
        return chain[last, 0], chain[last, 1], last
    i = 0
    while cum[i + 1] <= s:
        i += 1
    length = cum[i + 1] - cum[i]
    f = (s - cum[i]) / length if length > 0.0 else 1.0
    return (
        chain[i, 0] + f * (chain[i + 1, 0] - chain[i, 0]),
        chain[i, 1] + f * (chain[i + 1, 1] - chain[i, 1]),
        i + 1,
    )


@inlined
def chain_carrot(
    chain: Vec, cum: Vec, x: float, y: float, sigma: float, lookahead: float
) -> tuple[float, float, int]:
    """The attraction point: where the chain, followed from arc length ``sigma``, first
    leaves the circle of radius ``lookahead`` around (x, y) (pure pursuit's look-ahead
    point), or the chain's point at ``sigma`` when that lies outside the circle already,
    or the goal when the rest of the chain lies inside. With the index of the vertex that
    ends its segment."""
    last = len(chain) - 1
    px, py, i = chain_point(chain, cum, sigma)
    if last == 0 or math.hypot(px - x, py - y) >= lookahead:
        return px, py, i
    while i <= last:
        # leave the circle on segment (p -> chain[i]): solve |p + t (q - p) - x| = lookahead
        qx, qy = chain[i, 0], chain[i, 1]
        if math.hypot(qx - x, qy - y) >= lookahead:
            dx, dy = qx - px, qy - py
            ex, ey = px - x, py - y
            a = dx * dx + dy * dy
            b = 2.0 * (ex * dx + ey * dy)
            c = ex * ex + ey * ey - lookahead * lookahead
            t = (-b + math.sqrt(max(b * b - 4.0 * a * c, 0.0))) / (2.0 * a) if a > 0.0 else 1.0
            t = min(max(t, 0.0), 1.0)
            return px + t * dx, py + t * dy, i
        px, py = qx, qy
        i += 1
    return chain[last, 0], chain[last, 1], last
