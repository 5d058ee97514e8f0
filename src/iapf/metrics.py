"""The measures of a run, each a small function of a path (and the world).

docs/notes/results.md ("Results, measured") says what each one means.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray

from .world.protocol import World
from .world.queries import packed_path_clearance

__all__ = [
    "Metrics",
    "path_length",
    "heading_changes",
    "smoothness",
    "jitter",
    "path_measures",
    "min_clearance",
]

Path = NDArray[np.float64]
HEADING_EPS = 1e-3
"""Heading changes below this (radians, 0.06 deg) count as straight for :func:`jitter`: invisible
round-off wiggles are not jitter."""


@dataclass(frozen=True)
class Metrics:
    """Every measure of a run. Lengths in metres, angles in radians."""

    steps: int
    path_length: float
    shortest_length: float
    length_ratio: float
    smoothness_sum: float
    smoothness_max: float
    jitter: int
    min_clearance: float
    trap_count: int
    targets_used: int
    planning_time: float

    def as_dict(self) -> dict[str, float | int]:
        return asdict(self)


def path_length(path: Path) -> float:
    """Sum of segment lengths.

    Examples
    --------
    >>> path_length(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 5.0]]))
    6.0
    """
    if len(path) < 2:
        return 0.0
    d = np.diff(path, axis=0)
    return float(np.hypot(d[:, 0], d[:, 1]).sum())


def heading_changes(path: Path) -> NDArray[np.float64]:
    """Signed change of heading between consecutive steps, in ``(-pi, pi]``.

    Zero-length steps are skipped.

    Examples
    --------
    >>> np.degrees(heading_changes(np.array([[0, 0], [1, 0], [2, 1], [2, 2.0]]))).round(6).tolist()
    [45.0, 45.0]
    """
    d = np.diff(path, axis=0)
    d = d[np.hypot(d[:, 0], d[:, 1]) > 0.0]
    if len(d) < 2:
        return np.zeros(0)
    h = np.arctan2(d[:, 1], d[:, 0])
    return np.asarray((np.diff(h) + np.pi) % (2 * np.pi) - np.pi, dtype=np.float64)


def smoothness(path: Path) -> tuple[float, float]:
    """``(sum, max)`` of absolute heading changes, radians.

    Examples
    --------
    >>> s, m = smoothness(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [2.0, 1.0]]))
    >>> round(s, 4), round(m, 4)  # a left turn and a right turn of 90 degrees
    (3.1416, 1.5708)
    """
    return _smoothness_of(heading_changes(path))


def _smoothness_of(changes: NDArray[np.float64]) -> tuple[float, float]:
    dh = np.abs(changes)
    return (float(dh.sum()), float(dh.max())) if len(dh) else (0.0, 0.0)


def jitter(path: Path) -> int:
    """Number of sign changes of the heading change (left-right-left wiggles).

    Examples
    --------
    >>> jitter(np.array([[0, 0], [1, 0], [2, 1], [3, 1], [4, 2], [5, 2.0]]))
    3
    """
    return _jitter_of(heading_changes(path))


def _jitter_of(dh: NDArray[np.float64]) -> int:
    s = np.sign(dh[np.abs(dh) > HEADING_EPS])
    return int(np.count_nonzero(s[1:] != s[:-1]))


def path_measures(path: Path) -> tuple[float, float, float, int]:
    """``(path_length, smoothness sum, smoothness max, jitter)`` of one path, its heading
    changes computed once.

    Examples
    --------
    >>> path_measures(np.array([[0, 0], [1, 0], [2, 1], [3, 1], [4, 2], [5, 2.0]]))[3]
    3
    """
    dh = heading_changes(path)
    s_sum, s_max = _smoothness_of(dh)
    return path_length(path), s_sum, s_max, _jitter_of(dh)


def min_clearance(world: World, path: Path, radius: float) -> float:
    """Smallest gap between the robot's boundary and an obstacle along the path's segments.

    Examples
    --------
    >>> from iapf.world.shapes import ShapeWorld
    >>> w = ShapeWorld((10.0, 10.0), rectangles=[(4.0, 4.0, 6.0, 6.0)])
    >>> min_clearance(w, np.array([[1.0, 3.0], [9.0, 3.0]]), 0.5)
    0.5
    """
    pts = np.ascontiguousarray(np.asarray(path, dtype=np.float64).reshape(-1, 2))
    return float(packed_path_clearance(world.arrays, pts)) - radius
