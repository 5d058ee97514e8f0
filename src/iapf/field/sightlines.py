"""Thinning a path by line of sight in bounded work.

The exact rule (:func:`iapf.field.targets.thin_by_sight`): from each kept point, keep the farthest
later point in sight, found by scanning back from the path's end. Its cost is quadratic in
the points, and each sight line looks at every obstacle part in its bounding box, so a path
through a maze of 4,000 x 4,000 cells took hours. :func:`thin_bounded` follows the exact rule
while the parts it has looked at stay within a budget (:data:`iapf.limits.MAX_SIGHT_WORK`:
every path of an ordinary map stays well within it, and is thinned exactly as before), then
gallops: from each kept point it doubles the reach while the point there is in sight and
halves back to the last one in sight, O(log n) sight lines per kept point. Every kept
segment is in sight (or joins neighbours) either way; galloping may keep more points.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from ..nrtfree import inlined, refcount_free
from ..world.packed import Packed
from ..world.queries import part_buffer, segment_blocker_in

__all__ = ["thin_bounded"]


@inlined
def _bucket(v: float, origin: float, size: float, n: int) -> int:
    return min(max(int((v - origin) / size), 0), n - 1)


@inlined
def _work(w: Packed, ax: float, ay: float, bx: float, by: float, clearance: float) -> int:
    """Obstacle parts listed in the buckets a sight line's box covers: what it costs."""
    c0 = _bucket(min(ax, bx) - clearance, w.x0, w.bucket, w.nbx)
    c1 = _bucket(max(ax, bx) + clearance, w.x0, w.bucket, w.nbx)
    r0 = _bucket(min(ay, by) - clearance, w.y0, w.bucket, w.nby)
    r1 = _bucket(max(ay, by) + clearance, w.y0, w.bucket, w.nby)
    total = 1
    for r in range(r0, r1 + 1):
        total += w.bstart[r * w.nbx + c1 + 1] - w.bstart[r * w.nbx + c0]
    return total


@inlined
def _sees(
    w: Packed,
    p: NDArray[np.float64],
    i: int,
    j: int,
    clearance: float,
    buf: NDArray[np.int64],
    hint: NDArray[np.int64],
) -> bool:
    """Whether the segment i-j keeps ``clearance``; ``hint[0]`` is the part that blocked
    the last sight line that was blocked (tried first), and is updated."""
    x0, y0, x1, y1 = p[i, 0], p[i, 1], p[j, 0], p[j, 1]
    blocker = segment_blocker_in(w, x0, y0, x1, y1, clearance, hint[0], buf)
    if blocker < 0:
        return True
    hint[0] = blocker
    return False


@refcount_free
def _gallop(
    w: Packed,
    p: NDArray[np.float64],
    i: int,
    clearance: float,
    buf: NDArray[np.int64],
    hint: NDArray[np.int64],
) -> int:
    """A far point in sight of ``i``: doubling steps, then bisection (``i + 1`` at least)."""
    last = len(p) - 1
    good = i + 1
    step = 1
    bad = -1
    while good < last:
        j = min(i + 2 * step, last)
        if _sees(w, p, i, j, clearance, buf, hint):
            good = j
            step *= 2
        else:
            bad = j
            break
    if bad > 0:
        lo, hi = good, bad
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if _sees(w, p, i, mid, clearance, buf, hint):
                lo = mid
            else:
                hi = mid
        good = lo
    return good


@numba.njit(cache=True)
def thin_bounded(
    w: Packed, points: NDArray[np.float64], clearance: float, budget: float
) -> NDArray[np.int64]:
    """Indices of the points kept, first and last among them (see the module docstring)."""
    last = len(points) - 1
    kept = [0]
    # not the literal 0: numba would compile _gallop for it too
    i: int = np.int64(0)  # type: ignore[assignment]
    spent = 0.0
    buf = part_buffer(w)
    hint = np.full(1, -1, dtype=np.int64)
    while i < last:
        j = last
        found = False
        while spent <= budget:
            if j <= i + 1:
                found = True
                break
            spent += _work(w, points[i, 0], points[i, 1], points[j, 0], points[j, 1], clearance)
            if _sees(w, points, i, j, clearance, buf, hint):
                found = True
                break
            j -= 1
        if not found:  # over budget: the rest of the path gallops
            j = _gallop(w, points, i, clearance, buf, hint)
        kept.append(j)
        i = j
    return np.array(kept, dtype=np.int64)
