"""The speed ahead with the targets' part kept is the speed profile's own number, bit for bit."""

import numpy as np
import pytest

from iapf.online.controllers.speed_ahead import SpeedAhead
from iapf.online.controllers.speed_profile import corner_speeds, speed_ahead


def _plain(x, y, targets, index, v_max, omega_max, a_lat, length):
    pts = np.vstack([np.array([x, y]), targets[index:]])
    return speed_ahead(pts, corner_speeds(pts, v_max, omega_max, a_lat, length), a_lat)


@pytest.mark.parametrize("count", [0, 1, 2, 3, 7, 40])
def test_same_number_as_the_profile_over_random_paths(count):
    rng = np.random.default_rng(count)
    targets = np.cumsum(rng.normal(size=(count, 2)) * 0.6, axis=0)
    sa = SpeedAhead()
    for index in range(max(count, 1)):
        for _ in range(5):  # the robot moves on between calls: the targets' part is kept
            x, y = rng.normal(size=2) * 2.0
            got = sa.speed(x, y, targets, index, 1.5, 2.0, 0.8, 0.6)
            assert got == _plain(x, y, targets, index, 1.5, 2.0, 0.8, 0.6)


def test_straight_path_and_new_targets():
    sa = SpeedAhead()
    line = np.array([[1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    assert sa.speed(0.0, 0.0, line, 0, 2.0, 4.0, 2.0, 0.5) == 2.0  # the brake from 3 m: far
    # a robot on the corner's far side: the corner at the first target turns back
    assert sa.speed(4.0, 0.0, line, 0, 2.0, 4.0, 2.0, 0.5) == _plain(
        4.0, 0.0, line, 0, 2.0, 4.0, 2.0, 0.5
    )
    turn = np.array([[1.0, 0.0], [1.0, 1.0]])  # another plan: recomputed, not the old one's
    assert sa.speed(0.0, 0.0, turn, 0, 2.0, 4.0, 2.0, 0.5) == _plain(
        0.0, 0.0, turn, 0, 2.0, 4.0, 2.0, 0.5
    )
    assert sa.speed(0.0, 0.0, np.empty((0, 2)), 0, 2.0, 4.0, 2.0, 0.5) == 0.0
