"""A plan's path measures computed together are the measures computed one by one."""

import numpy as np
import pytest

from iapf.metrics import jitter, path_length, path_measures, smoothness


@pytest.mark.parametrize("points", [0, 1, 2, 3, 40])
def test_together_the_same_floats_as_one_by_one(points):
    rng = np.random.default_rng(points)
    path = np.cumsum(rng.normal(size=(points, 2)), axis=0)
    if points > 3:
        path[5] = path[4]  # a zero-length step, skipped by the heading changes
    length, s_sum, s_max, wiggles = path_measures(path)
    assert (length, s_sum, s_max, wiggles) == (path_length(path), *smoothness(path), jitter(path))
    if points == 40:
        assert wiggles > 0 and s_max > 0.0
