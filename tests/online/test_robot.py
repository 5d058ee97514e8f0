"""Robot kinematics: limits never exceeded, exact arcs (iapf.online.robot)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.errors import ParameterError
from iapf.online.messages import Twist
from iapf.online.robot import RobotModel, integrate, limit_velocity

EPS = 1e-12
finite = st.floats(-20.0, 20.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    kind=st.sampled_from(["unicycle", "holonomic"]),
    commands=st.lists(st.tuples(finite, finite, finite), min_size=1, max_size=30),
    dt=st.floats(0.001, 0.2),
)
def test_limits_are_never_exceeded(kind, commands, dt):
    m = RobotModel(kind=kind, v_min=-0.3)
    lim = m.limits()
    v = np.zeros(3)
    for c in commands:
        new = limit_velocity(lim, v, np.array(c), dt)
        if kind == "unicycle":
            assert new[1] == 0.0
            assert m.v_min - EPS <= new[0] <= m.v_max + EPS
            assert abs(new[0] - v[0]) <= m.a_max * dt + EPS
        else:
            assert math.hypot(new[0], new[1]) <= m.v_max + EPS
            assert math.hypot(new[0] - v[0], new[1] - v[1]) <= m.a_max * dt + 1e-9
        assert abs(new[2]) <= m.omega_max + EPS
        assert abs(new[2] - v[2]) <= m.alpha_max * dt + EPS
        v = new


def test_a_command_within_reach_is_reached_exactly():
    m = RobotModel()
    assert m.limit(Twist(0.5, 0, 0.1), Twist(0.55, 0, 0.2), 0.1) == Twist(0.55, 0.0, 0.2)


@settings(max_examples=40, deadline=None)
@given(
    v=st.floats(-1, 1),
    vy=st.floats(-1, 1),
    w=st.floats(-3, 3),
    yaw=st.floats(-4, 4),
    dt=st.floats(0.001, 1.0),
)
def test_integrate_matches_fine_euler_steps(v, vy, w, yaw, dt):
    x, y, th = 1.0, 2.0, yaw
    n = 4000
    for _ in range(n):  # midpoint rule: error O(dt^2 / n^2)
        mid = th + 0.5 * w * dt / n
        x += (v * math.cos(mid) - vy * math.sin(mid)) * dt / n
        y += (v * math.sin(mid) + vy * math.cos(mid)) * dt / n
        th += w * dt / n
    ex, ey, eth = integrate(1.0, 2.0, yaw, v, vy, w, dt)
    assert (ex, ey) == pytest.approx((x, y), abs=1e-6)
    assert math.cos(eth - th) == pytest.approx(1.0, abs=1e-9)


def test_a_quarter_turn_is_a_quarter_circle():
    x, y, yaw = integrate(0.0, 0.0, 0.0, 1.0, 0.0, 1.0, math.pi / 2)
    assert (x, y, yaw) == pytest.approx((1.0, 1.0, math.pi / 2))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"kind": "car"}, "kind must be one of"),
        ({"v_max": 0.0}, r"robot\.v_max must lie in \(0, 10\] m/s, got 0.0"),
        ({"radius": -0.1}, r"robot\.radius must lie in \[0, 5\] m, got -0.1"),
        ({"v_min": 0.5}, r"robot\.v_min must lie in \[-10, 0\] m/s, got 0.5"),
        ({"v_min": -2.0}, r"robot\.v_min must lie in \[-v_max, 0\] = \[-1.0, 0\], got -2.0"),
        ({"a_max": float("nan")}, r"robot\.a_max must lie in \[0.001, 100\] m/s\^2, got nan"),
    ],
)
def test_bad_models_are_refused(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        RobotModel(**kwargs)
