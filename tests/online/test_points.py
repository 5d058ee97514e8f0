"""The controllers' clearance queries on the scan's points: exact below the cap, never an
underestimate from the distance grid, and the free arc ahead of a pose."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.online.controllers.points import (
    distance_grid,
    free_arc,
    grid_clearance,
    nearest,
    point_grid,
)

DISC = np.empty((0, 2))  # no footprint polygon: the disc of the clearance


def brute(points, x, y, cap):
    return min(float(np.min(np.hypot(points[:, 0] - x, points[:, 1] - y))), cap)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**16), n=st.integers(1, 200))
def test_nearest_is_exact_below_its_cap(seed, n):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-2, 2, (n, 2))
    g = point_grid(pts, 0.0, 0.0, 2.0, 0.6)
    for x, y in rng.uniform(-1.5, 1.5, (50, 2)):
        assert nearest(g, x, y) == pytest.approx(brute(pts, x, y, 0.6), abs=1e-12)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**16), n=st.integers(1, 300))
def test_the_distance_grid_never_underestimates_and_rarely_overestimates(seed, n):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-2, 2, (n, 2))
    g = distance_grid(pts, 0.0, 0.0, 1.8, 0.75)
    q = rng.uniform(-1.7, 1.7, (400, 2))
    err = np.array([grid_clearance(g, x, y) - brute(pts, x, y, 0.75) for x, y in q])
    # the answer is the distance to a real hit, so never below the true one; above it only
    # when the true nearest hit is no node's around the query: by less than the two
    # half-diagonals of a cell (0.07 m), in practice by millimetres on a few queries
    assert err.min() >= -1e-12
    assert err.max() <= math.sqrt(2) * 0.05 and err.mean() < 1e-3


def test_the_distance_grid_is_exact_along_a_wall():
    t = np.linspace(-1.5, 1.5, 31)  # a wall of hits 0.1 m apart at y = 0.8
    pts = np.column_stack([t, np.full_like(t, 0.8)])
    g = distance_grid(pts, 0.0, 0.0, 1.8, 0.75)
    assert grid_clearance(g, 0.0, 0.3) == pytest.approx(0.5, abs=1e-12)
    assert grid_clearance(g, 0.0, -0.5) == 0.75  # capped
    assert grid_clearance(g, 5.0, 5.0) == 0.75  # outside the grid


def test_the_free_arc_stops_short_of_the_first_hit():
    pts = np.array([[2.0, 0.0]])
    g = point_grid(pts, 0.0, 0.0, 3.0, 0.5)
    # straight at it: the centre may come within 0.3 m of the hit, no nearer
    assert free_arc(g, 0.0, 0.0, 0.0, 0.0, 3.0, 0.3, 0.01, DISC, 0.0, 0.0) == pytest.approx(
        1.7, abs=0.011
    )
    assert (
        free_arc(g, 0.0, 0.0, math.pi, 0.0, 3.0, 0.3, 0.01, DISC, 0.0, 0.0) == 3.0
    )  # away from it
    # on a left turn of radius 1 m the hit (2, 0) is never within 0.3 m
    assert free_arc(g, 0.0, 0.0, 0.0, 1.0, 3.0, 0.3, 0.01, DISC, 0.0, 0.0) == 3.0
    # starting within the clearance, moving away is free, moving closer is not
    g = point_grid(np.array([[0.2, 0.0]]), 0.0, 0.0, 3.0, 0.5)
    assert free_arc(g, 0.0, 0.0, math.pi, 0.0, 1.0, 0.3, 0.01, DISC, 0.0, 0.0) == 1.0
    assert free_arc(g, 0.0, 0.0, 0.0, 0.0, 1.0, 0.3, 0.01, DISC, 0.0, 0.0) == 0.0
