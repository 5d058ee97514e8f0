"""Moving obstacles from the scans alone: person-sized clusters followed from scan to scan.

The robot cannot ask the world which obstacles walk; it can see that a small cluster of
hits (:func:`~iapf.online.controllers.common.scan_clusters`: seen from first to last hit no
wider than ``max_size``) is where a cluster of the last scan would have walked to. Each
track keeps its centroid and a velocity smoothed over the steps (an exponential filter
of weight ``smoothing``: one scan's centroid jitters by centimetres as the visible part of
a body changes). A track is moving once it has been followed for ``min_age`` scans at more
than ``min_speed``; static posts, table legs and BARN's cylinders stay below it (their
centroids drift only as the robot's viewpoint changes).

:func:`anticipate` moves an obstacle's nearest point to where it will be nearest the robot
within ``horizon`` seconds (the closest approach, were the robot to stand still): the
field of the controller then repels the robot from a person who comes at it before the
person is there, rather than braking in the person's way.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = ["Tracker", "anticipate"]

Vec = NDArray[np.float64]


class Tracker:
    """Tracks of person-sized clusters; :meth:`update` once per control step."""

    def __init__(
        self,
        dt: float,
        *,
        max_size: float = 0.9,
        gate: float = 0.3,
        window: int = 10,
        min_speed: float = 0.4,
        size_tolerance: float = 0.15,
    ) -> None:
        self.dt, self.max_size, self.gate = float(dt), max_size, gate
        self.window, self.min_speed, self.size_tolerance = int(window), min_speed, size_tolerance
        self.reset()

    def reset(self) -> None:
        self.centres = np.empty((0, self.window, 2))  # the last ``window`` centroids
        self.sizes = np.empty((0, self.window))
        self.age = np.empty(0, dtype=np.int64)
        self.ids = np.empty(0, dtype=np.int64)  # a track keeps its id while it is followed
        self.velocity = np.empty((0, 2))  # of each track: zero unless it is moving
        self._next_id = 0

    def positions(self) -> Vec:
        """The last centroid of each track, ``(T, 2)`` (as :attr:`ids` and :attr:`velocity`).

        >>> t = Tracker(0.05); _ = t.update(np.array([[1.0, 2.0]]), np.array([0.4]))
        >>> t.ids.tolist(), t.positions().tolist()
        ([0], [[1.0, 2.0]])
        """
        slot = (self.age - 1) % self.window
        return self.centres[np.arange(len(self.age)), slot]

    def update(self, centroids: Vec, sizes: Vec) -> Vec:
        """The velocity ``(K, 2)`` of each cluster of this scan: its track's, when it is
        moving, else zero. Clusters wider than ``max_size`` are not tracked."""
        self.centres, self.sizes, self.age, out, parent, self.velocity = _update(
            self.centres,
            self.sizes,
            self.age,
            np.ascontiguousarray(centroids, dtype=np.float64).reshape(-1, 2),
            np.ascontiguousarray(sizes, dtype=np.float64),
            self.dt,
            self.max_size,
            self.gate,
            self.min_speed,
            self.size_tolerance,
        )
        fresh = parent < 0
        ids = np.empty(len(parent), dtype=np.int64)
        ids[~fresh] = self.ids[parent[~fresh]]
        ids[fresh] = self._next_id + np.arange(int(fresh.sum()))
        self._next_id += int(fresh.sum())
        self.ids = ids
        return out


@numba.njit(cache=True)
def _update(
    centres: Vec,
    sizes: Vec,
    age: NDArray[np.int64],
    centroids: Vec,
    seen: Vec,
    dt: float,
    max_size: float,
    gate: float,
    min_speed: float,
    size_tolerance: float,
) -> tuple[Vec, Vec, NDArray[np.int64], Vec, NDArray[np.int64], Vec]:
    """The tracks after this scan, the velocity of each cluster, and of each new track the
    old track it continues (-1 if it starts) and its velocity."""
    k, w = len(centroids), centres.shape[1]
    out = np.zeros((k, 2))
    nc, ns = np.empty((k, w, 2)), np.empty((k, w))
    nage = np.empty(k, dtype=np.int64)
    parent = np.full(k, -1, dtype=np.int64)
    nv = np.zeros((k, 2))
    used = np.zeros(len(centres), dtype=np.bool_)
    m = 0
    for j in range(k):
        if seen[j] > max_size:
            continue
        cx, cy = centroids[j, 0], centroids[j, 1]
        best, best_d = -1, gate
        for t in range(len(centres)):
            slot = (age[t] - 1) % w
            d = math.hypot(cx - centres[t, slot, 0], cy - centres[t, slot, 1])
            if d <= best_d and not used[t]:
                best, best_d = t, d
        if best < 0:
            nage[m] = 1
            nc[m, :, 0], nc[m, :, 1], ns[m, :] = cx, cy, seen[j]
        else:
            used[best] = True
            parent[m] = best
            nc[m], ns[m], nage[m] = centres[best], sizes[best], age[best] + 1
            slot = (nage[m] - 1) % w
            nc[m, slot, 0], nc[m, slot, 1], ns[m, slot] = cx, cy, seen[j]
            if nage[m] > w:  # a full window: its oldest centroid is the next slot's
                old = nage[m] % w
                vx = (cx - nc[m, old, 0]) / ((w - 1) * dt)
                vy = (cy - nc[m, old, 1]) / ((w - 1) * dt)
                steady = ns[m].max() - ns[m].min() <= size_tolerance
                if steady and math.hypot(vx, vy) >= min_speed:
                    out[j, 0], out[j, 1] = vx, vy
                    nv[m, 0], nv[m, 1] = vx, vy
        m += 1
    return nc[:m].copy(), ns[:m].copy(), nage[:m].copy(), out, parent[:m].copy(), nv[:m].copy()


def anticipate(points: Vec, velocities: Vec, x: float, y: float, horizon: float) -> Vec:
    """``points`` ``(K, 2)`` moved along their ``velocities`` to where each comes nearest
    ``(x, y)`` within ``horizon`` seconds.

    Examples
    --------
    >>> anticipate(np.array([[3.0, 0.0]]), np.array([[-1.0, 0.0]]), 0.0, 0.0, 1.0).tolist()
    [[2.0, 0.0]]
    >>> anticipate(np.array([[3.0, 1.0]]), np.array([[-2.0, 0.0]]), 0.0, 0.0, 5.0).tolist()
    [[0.0, 1.0]]
    """
    rel = points - (x, y)
    vv = np.einsum("ij,ij->i", velocities, velocities)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(vv > 0, -np.einsum("ij,ij->i", rel, velocities) / vv, 0.0)
    t = np.clip(t, 0.0, horizon)
    return points + velocities * t[:, None]
