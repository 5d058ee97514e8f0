"""How well the robot's tracks follow the true people: errors and the share tracked.

Each control step the tracks are matched to the true people by the assignment of least
total distance, each pair within :data:`MATCH_GATE` metres of each other (the gated
matching of CLEAR MOT, Bernardin and Stiefelhagen 2008, "Evaluating Multiple Object
Tracking Performance: The CLEAR MOT Metrics"). Over a drive: the mean position error and
velocity error of the matched pairs (a track kept through an occlusion counts too), the
share of people in view who were matched (the recall; a person is in view when a beam of
this step's scan ends on its disc), and the tracks matched to no one per step (false
tracks).

The loop (:func:`iapf.online.drive`) holds both sides and calls :meth:`TrackTally.add`;
nothing of the robot's side reads this module.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from .messages import Scan, Tracks, scan_points

__all__ = ["TrackingQuality", "TrackTally", "people_in_view", "MATCH_GATE"]

Vec = NDArray[np.float64]
MATCH_GATE = 0.5
"""Metres: a track further than this from a person's centre is not following them."""
SEEN_TOLERANCE = 0.05
"""Metres beyond a person's radius within which a beam's end is on them (laser noise)."""


def people_in_view(scan: Scan, pose: Vec, position: Vec, radius: Vec) -> NDArray[np.bool_]:
    """Which of the people ``(P, 2)`` of ``radius`` ``(P,)`` a beam of ``scan`` (taken at
    ``pose``) ends on.

    Examples
    --------
    >>> s = Scan(0.0, 0.5, 0.5, 0.05, 10.0, np.array([1.7, np.inf]))
    >>> people_in_view(s, np.zeros(3), np.array([[2.0, 0.0], [0.0, 3.0]]),
    ...                np.array([0.3, 0.3])).tolist()
    [True, False]
    """
    out = np.zeros(len(position), dtype=bool)
    hits = scan_points(scan, pose)
    if len(hits) == 0 or len(position) == 0:
        return out
    pos = np.ascontiguousarray(position, dtype=np.float64)
    return _in_view(hits, pos, np.asarray(radius, dtype=np.float64) + SEEN_TOLERANCE)


@numba.njit(cache=True)
def _in_view(hits: Vec, pos: Vec, reach: Vec) -> NDArray[np.bool_]:
    """Whether a hit lies within ``reach`` of each centre: ``hypot(dx, dy) <= reach``, its
    hypot taken only where the square of the distance is not clearly beyond the reach (the
    hypot is correctly rounded to an ulp, far inside the 1e-9 margin)."""
    out = np.zeros(len(pos), dtype=np.bool_)
    for k in range(len(pos)):
        far = (reach[k] * (1.0 + 1e-9)) ** 2
        for i in range(len(hits)):
            dx, dy = hits[i, 0] - pos[k, 0], hits[i, 1] - pos[k, 1]
            if dx * dx + dy * dy <= far and math.hypot(dx, dy) <= reach[k]:
                out[k] = True
                break
    return out


@dataclass(frozen=True)
class TrackingQuality:
    """The tracking measures of a drive (module docstring); ``nan`` where nothing counts
    (no person in view, no match)."""

    track_position_error_m: float = math.nan
    track_velocity_error_mps: float = math.nan
    track_recall: float = math.nan
    track_false_per_step: float = math.nan


class TrackTally:
    """Sums of the matches step by step (:meth:`add`), and their means (:meth:`quality`).

    Examples
    --------
    >>> tally = TrackTally()
    >>> tracks = Tracks(np.array([4]), np.array([[1.1, 0.0]]), np.array([[1.0, 0.0]]),
    ...                 np.zeros((1, 4, 4)), np.array([0.3]))
    >>> tally.add(tracks, np.array([[1.0, 0.0], [5.0, 5.0]]), np.array([[0.8, 0.0], [0, 0]]),
    ...           np.array([True, True]))
    >>> q = tally.quality()
    >>> round(q.track_position_error_m, 3), round(q.track_velocity_error_mps, 3)
    (0.1, 0.2)
    >>> q.track_recall, q.track_false_per_step
    (0.5, 0.0)
    """

    def __init__(self) -> None:
        self.steps = self.in_view = self.matched = self.matched_in_view = self.false = 0
        self.position = self.velocity = 0.0

    def add(self, tracks: Tracks, position: Vec, velocity: Vec, visible: NDArray[np.bool_]) -> None:
        """One step: the robot's ``tracks`` against the people's true ``position`` and
        ``velocity`` ``(P, 2)``, of whom ``visible`` ``(P,)`` are in view (module
        docstring)."""
        self.steps += 1
        self.in_view += int(np.count_nonzero(visible))
        if len(tracks) == 0:
            return
        if len(position) == 0:
            self.false += len(tracks)
            return
        d = np.hypot(
            tracks.position[:, None, 0] - position[None, :, 0],
            tracks.position[:, None, 1] - position[None, :, 1],
        )
        rows, cols = linear_sum_assignment(np.where(d <= MATCH_GATE, d, 1e9))
        ok = d[rows, cols] <= MATCH_GATE
        rows, cols = rows[ok], cols[ok]
        self.matched += len(rows)
        self.matched_in_view += int(np.count_nonzero(visible[cols]))
        self.false += len(tracks) - len(rows)
        self.position += float(d[rows, cols].sum())
        dv = tracks.velocity[rows] - velocity[cols]
        self.velocity += float(np.hypot(dv[:, 0], dv[:, 1]).sum())

    def quality(self) -> TrackingQuality:
        """The means so far."""
        m = self.matched
        return TrackingQuality(
            track_position_error_m=self.position / m if m else math.nan,
            track_velocity_error_mps=self.velocity / m if m else math.nan,
            track_recall=self.matched_in_view / self.in_view if self.in_view else math.nan,
            track_false_per_step=self.false / self.steps if self.steps else math.nan,
        )
