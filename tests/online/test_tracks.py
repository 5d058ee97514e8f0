"""The clusters a controller gives its tracks' velocities, and their anticipated points."""

from __future__ import annotations

import numpy as np
import pytest

from iapf.online.controllers.tracks import anticipate, cluster_velocities
from iapf.online.messages import Tracks


def _tracks(position, velocity, radius):
    n = len(position)
    return Tracks(
        np.arange(10, 10 + n), np.array(position, float), np.array(velocity, float),
        np.zeros((n, 4, 4)), np.array(radius, float),
    )  # fmt: skip


def test_a_cluster_takes_the_velocity_of_the_nearest_track_whose_disc_holds_it():
    t = _tracks([[2.0, 0.0], [2.9, 0.0]], [[0.0, 1.0], [-1.0, 0.0]], [0.3, 0.3])
    centroids = np.array([[1.85, 0.0], [2.6, 0.0], [3.5, 0.0], [2.0, 0.61], [2.0, 0.59]])
    got = cluster_velocities(centroids, t)
    # nearest track 0; nearer track 1 (0.3 from it); 0.6 from track 1: beyond 0.3 + 0.3;
    # 0.61 from track 0: beyond; 0.59: within
    assert got.tolist() == [[0.0, 1.0], [-1.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 1.0]]


def test_without_tracks_no_cluster_moves():
    c = np.array([[1.0, 1.0]])
    assert cluster_velocities(c, None).tolist() == [[0.0, 0.0]]
    assert cluster_velocities(c, Tracks.empty()).tolist() == [[0.0, 0.0]]
    assert cluster_velocities(np.empty((0, 2)), _tracks([[0, 0]], [[1, 0]], [0.3])).shape == (0, 2)


def test_anticipation_stops_at_the_closest_approach():
    pts = np.array([[3.0, 0.0], [3.0, 1.0], [0.0, 2.0]])
    vel = np.array([[-1.0, 0.0], [-2.0, 0.0], [0.0, 1.0]])
    got = anticipate(pts, vel, 0.0, 0.0, 1.0)
    assert got.tolist() == [[2.0, 0.0], [1.0, 1.0], [0.0, 2.0]]  # moving away: stays
    assert anticipate(pts, vel, 0.0, 0.0, 0.5)[0] == pytest.approx([2.5, 0.0])
