"""Walking people told from posts by the scans alone, and their anticipated points."""

from __future__ import annotations

import numpy as np
import pytest

from iapf.online.controllers.tracks import Tracker, anticipate


def test_a_steady_cluster_that_walks_is_moving_and_a_jumpy_post_is_not():
    tr = Tracker(0.05)
    rng = np.random.default_rng(0)
    for k in range(30):
        walker = (1.0 + 1.2 * 0.05 * k, 2.0)  # 1.2 m/s along x
        post = (3.0 + rng.choice([-0.04, 0.04]), -1.0)  # a face flips in and out of view
        size = np.array([0.45, 0.15 + rng.choice([0.0, 0.1])])
        v = tr.update(np.array([walker, post]), size + rng.normal(0, 0.005, 2))
    assert v[0] == pytest.approx([1.2, 0.0], abs=0.05) and v[1].tolist() == [0.0, 0.0]


def test_walls_are_not_tracked_and_a_new_cluster_needs_a_window():
    tr = Tracker(0.05)
    v = tr.update(np.array([[0.0, 0.0], [5.0, 5.0]]), np.array([3.0, 0.4]))
    assert not v.any() and len(tr.centres) == 1  # the 3 m cluster is a wall
    for k in range(1, tr.window):
        v = tr.update(np.array([[0.0, 0.0], [5.0 + 0.1 * k, 5.0]]), np.array([3.0, 0.4]))
    assert not v.any()  # not yet a whole window
    v = tr.update(np.array([[0.0, 0.0], [6.0, 5.0]]), np.array([3.0, 0.4]))
    assert v[1] == pytest.approx([2.0, 0.0])


def test_anticipation_stops_at_the_closest_approach():
    pts = np.array([[3.0, 0.0], [3.0, 1.0], [0.0, 2.0]])
    vel = np.array([[-1.0, 0.0], [-2.0, 0.0], [0.0, 1.0]])
    got = anticipate(pts, vel, 0.0, 0.0, 1.0)
    assert got.tolist() == [[2.0, 0.0], [1.0, 1.0], [0.0, 2.0]]  # moving away: stays
