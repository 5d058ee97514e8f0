"""Moving obstacles as a controller sees them: the clusters of its scan that are people.

The loop hands every controller the people it follows
(:class:`~iapf.online.messages.Tracks`, from the laser tracker
:class:`~iapf.online.tracking.PeopleTracker` or the truth); :func:`cluster_velocities`
gives each cluster of the scan the velocity of the track it belongs to (the nearest
track whose disc, grown by ``slack``, holds the cluster's centroid), zero for the rest.

:func:`anticipate` moves an obstacle's nearest point to where it will be nearest the robot
within ``horizon`` seconds (the closest approach, were the robot to stand still): the
field of the controller then repels the robot from a person who comes at it before the
person is there, rather than braking in the person's way.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..messages import Tracks

__all__ = ["cluster_velocities", "anticipate"]

Vec = NDArray[np.float64]


def cluster_velocities(centroids: Vec, tracks: Tracks | None, slack: float = 0.3) -> Vec:
    """The velocity ``(K, 2)`` of each cluster (centroids ``(K, 2)``): its track's, zero
    for a cluster no track holds.

    Examples
    --------
    >>> t = Tracks(np.array([3]), np.array([[2.0, 0.0]]), np.array([[0.0, 1.0]]),
    ...            np.zeros((1, 4, 4)), np.array([0.3]))
    >>> cluster_velocities(np.array([[1.8, 0.1], [5.0, 5.0]]), t).tolist()
    [[0.0, 1.0], [0.0, 0.0]]
    """
    c = np.asarray(centroids, dtype=np.float64).reshape(-1, 2)
    out = np.zeros((len(c), 2))
    if tracks is None or len(tracks) == 0 or len(c) == 0:
        return out
    d = np.hypot(
        c[:, None, 0] - tracks.position[None, :, 0], c[:, None, 1] - tracks.position[None, :, 1]
    )
    nearest = np.argmin(d, axis=1)
    held = d[np.arange(len(c)), nearest] <= tracks.radius[nearest] + slack
    out[held] = tracks.velocity[nearest[held]]
    return out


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
