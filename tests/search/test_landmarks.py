"""Landmark distances are exact shortest distances, and their bounds never overestimate."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.search.core import pad_free
from iapf.search.landmarks import UNREACHED, alt_bound, landmark_distances

from .test_astar import reference_distances


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 20),
    st.integers(1, 20),
    st.floats(0.0, 0.5),
    st.integers(0, 2**32 - 1),
    st.integers(1, 6),
)
def test_distances_are_dijkstra_and_bounds_are_lower_bounds(rows, cols, density, seed, count):
    occ = np.random.default_rng(seed).random((rows, cols)) < density
    if occ.all():
        occ[0, 0] = False
    w = cols + 2
    free = np.empty((rows + 2) * w, dtype=np.bool_)
    pad_free(occ, free)
    dist = landmark_distances(free, w, count).reshape(-1, count)
    cells = [(r, c) for r in range(rows) for c in range(cols) if not occ[r, c]]
    flat = {rc: (rc[0] + 1) * w + rc[1] + 1 for rc in cells}
    for j in range(count):
        column = dist[:, j]
        source = int(np.flatnonzero(column == 0.0)[0])  # the landmark itself
        rc = ((source // w) - 1, (source % w) - 1)
        ref = reference_distances(occ, rc)
        for cell in cells:
            got = column[flat[cell]]
            if np.isfinite(ref[cell]):
                assert got == pytest.approx(ref[cell], rel=1e-12, abs=1e-12)
            else:
                assert got == UNREACHED
    # triangle inequality: no bound above the true distance
    for a in cells[:8]:
        ref = reference_distances(occ, a)
        for b in cells:
            if np.isfinite(ref[b]):
                assert alt_bound(dist.ravel(), count, flat[a], flat[b]) <= ref[b] + 1e-9


def test_farthest_point_landmarks_reach_every_part() -> None:
    occ = np.zeros((5, 9), dtype=bool)
    occ[:, 4] = True  # two parts, left and right of the wall
    w = occ.shape[1] + 2
    free = np.empty((occ.shape[0] + 2) * w, dtype=np.bool_)
    pad_free(occ, free)
    dist = landmark_distances(free, w, 2).reshape(-1, 2)
    left = 1 * w + 1  # cell (0, 0)
    right = 1 * w + 8  # cell (0, 7)
    # one landmark in each part: each reaches its own part only
    assert {dist[left, 0] < UNREACHED, dist[left, 1] < UNREACHED} == {True, False}
    assert {dist[right, 0] < UNREACHED, dist[right, 1] < UNREACHED} == {True, False}
    # cells in different parts get a huge bound: no path can join them
    assert alt_bound(dist.ravel(), 2, left, right) >= UNREACHED / 2
