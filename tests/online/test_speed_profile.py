"""The time-optimal speed profile along the path ahead (corner limits, braking and
accelerating passes) against values computed by hand."""

import math

import numpy as np
import pytest

from iapf.online.controllers.speed_profile import corner_speeds, speed_ahead, time_optimal

L = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]])  # one left turn of 90 degrees at (4, 0)


def test_corner_limit_is_the_turn_rate_or_the_sideways_acceleration():
    # 4 rad/s over 0.5 m for a quarter turn: v = 4 * 0.5 / (pi / 2) = 1.27324
    v = corner_speeds(L, 2.0, 4.0, 100.0, 0.5)
    assert v.tolist() == pytest.approx([2.0, 4.0 * 0.5 / (math.pi / 2), 0.0])
    # a sideways limit of 1 m/s^2: v^2 (pi / 2) / 0.5 = 1 -> v = sqrt(0.5 / (pi / 2)) = 0.56419
    v = corner_speeds(L, 2.0, 4.0, 1.0, 0.5)
    assert v[1] == pytest.approx(math.sqrt(0.5 / (math.pi / 2)))
    # a reversal (pi) halves the quarter turn's limit; a straight vertex has none
    back = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    assert corner_speeds(back, 9.0, 4.0, 100.0, 0.5)[1] == pytest.approx(4.0 * 0.5 / math.pi)
    straight = np.array([[0.0, 0.0], [1.0, 1.0], [3.0, 3.0]])
    assert corner_speeds(straight, 2.0, 4.0, 1.0, 0.5).tolist() == [2.0, 2.0, 0.0]


def test_time_optimal_passes_by_hand():
    # from rest, 2 m/s^2 up for 4 m: sqrt(2 * 2 * 4) = 4 > the corner's 1.2732; then from
    # the corner 4 m to rest at the goal: the corner keeps its limit (sqrt(2*2*4) = 4 > it)
    lim = corner_speeds(L, 5.0, 4.0, 100.0, 0.5)
    v = time_optimal(L, lim, 0.0, 2.0, 2.0)
    assert v.tolist() == pytest.approx([0.0, 4.0 * 0.5 / (math.pi / 2), 0.0])
    # short segments: the braking pass binds. 0.25 m to rest at 2 m/s^2: v = 1.0
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.25, 0.0]])
    v = time_optimal(pts, np.array([3.0, 3.0, 0.0]), 3.0, 2.0, 2.0)
    assert v.tolist() == pytest.approx([math.sqrt(1.0 + 4.0), 1.0, 0.0])
    # the accelerating pass binds: from rest, 1 m at 0.5 m/s^2 gives 1.0 at the middle
    v = time_optimal(pts, np.array([3.0, 3.0, 3.0]), 0.0, 0.5, 100.0)
    assert v[1] == pytest.approx(1.0) and v[2] == pytest.approx(math.sqrt(1.25))


def test_speed_ahead_brakes_to_the_tightest_vertex():
    # 3 m before a corner limited to 1 m/s, braking at 2 m/s^2: sqrt(1 + 2 * 2 * 3) = sqrt(13)
    pts = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 10.0]])
    assert speed_ahead(pts, np.array([9.0, 1.0, 9.0]), 2.0) == pytest.approx(math.sqrt(13.0))
    # the goal at rest 1 m on binds first: sqrt(0 + 2 * 2 * 1) = 2
    assert speed_ahead(pts[:2] * [1 / 3, 1], np.array([9.0, 0.0]), 2.0) == pytest.approx(2.0)
    assert speed_ahead(np.empty((0, 2)), np.empty(0), 2.0) == math.inf
