"""The simulator: a pure step, and contacts checked against an independent sweep
(iapf.online.sim)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.online.messages import Twist
from iapf.online.pedestrians import Crowd, Pedestrian
from iapf.online.robot import RobotModel, integrate, limit_velocity
from iapf.online.sim import Truth, initial_state, sense, step
from iapf.world.shapes import ShapeWorld

WORLD = ShapeWorld(
    (8.0, 6.0), rectangles=[(4.0, 2.0, 5.0, 4.0)], polygons=[[(1.0, 4.5), (2.5, 4.5), (1.5, 5.5)]]
)


def test_step_is_pure_and_replays_bit_for_bit():
    people = Crowd((Pedestrian("social", (6.0, 1.0), waypoints=((1.0, 1.0),)),))
    t = Truth(WORLD, people)
    s0 = initial_state(t, (1.0, 2.0, 0.0))
    a = step(t, s0, Twist(0.8, 0.0, 0.5))
    b = step(t, s0, Twist(0.8, 0.0, 0.5))
    assert s0.pose.tolist() == [1.0, 2.0, 0.0] and s0.time == 0.0
    assert a.pose.tolist() == b.pose.tolist() and a.people_pos.tolist() == b.people_pos.tolist()
    assert np.array_equal(sense(t, a).ranges, sense(t, b).ranges)
    with pytest.raises(ValueError):
        a.pose[0] = 3.0  # states are read-only


def _independent(truth, state, cmd, samples=60):
    """Smallest clearance to the world and to the (linearly moving) people over one
    control period, sampling every sub-step's arc with exact point distances."""
    m, h = truth.robot, truth.dt / truth.substeps
    v, (x, y, yaw) = state.velocity.copy(), state.pose
    pos, vel = state.people_pos.copy(), state.people_vel.copy()
    stat, mov = math.inf, math.inf
    for _ in range(truth.substeps):
        v = limit_velocity(m.limits(), v, cmd.as_array(), h)
        for k in range(1, samples + 1):
            px, py, _ = integrate(x, y, yaw, v[0], v[1], v[2], h * k / samples)
            stat = min(stat, WORLD.clearance(np.array([px, py])) - m.radius)
            ppl = pos + vel * h * k / samples
            if len(ppl):
                mov = min(
                    mov, float(np.min(np.hypot(ppl[:, 0] - px, ppl[:, 1] - py) - 0.3 - m.radius))
                )
        x, y, yaw = integrate(x, y, yaw, v[0], v[1], v[2], h)
        pos = pos + vel * h
    return stat, mov


@settings(max_examples=40, deadline=None)
@given(
    start=st.tuples(st.floats(0.6, 7.4), st.floats(0.6, 5.4), st.floats(-3.2, 3.2)),
    commands=st.lists(
        st.tuples(st.floats(-0.2, 1.0), st.floats(-2.0, 2.0)), min_size=1, max_size=25
    ),
)
def test_contacts_agree_with_an_independent_swept_footprint(start, commands):
    people = Crowd((Pedestrian("bounce", (3.0, 1.0), velocity=(0.0, 0.6), radius=0.3),))
    truth = Truth(WORLD, people, RobotModel(radius=0.3))
    s = initial_state(truth, start)
    if (
        WORLD.clearance(np.array(start[:2])) <= 0.3
        or math.hypot(start[0] - 3.0, start[1] - 1.0) <= 0.6
    ):
        return
    for v, w in commands:
        cmd = Twist(v, 0.0, w)
        stat, mov = _independent(truth, s, cmd)
        nxt = step(truth, s, cmd)
        if nxt.contact == "static":
            assert stat < 1e-3
        elif nxt.contact == "moving":
            assert mov < 1e-3
        else:  # no contact: the sampled sweep never touched anything
            assert stat >= -1e-6 and mov >= -1e-6
            assert nxt.clearance_static == pytest.approx(stat, abs=2e-3)
        if nxt.contact:
            assert step(truth, nxt, cmd) is nxt  # a run that touched does not move
            return
        s = nxt


def test_driving_into_a_wall_is_a_static_collision_and_keeps_the_pose_before_it():
    truth = Truth(WORLD, robot=RobotModel(radius=0.3, a_max=10.0))
    s = initial_state(truth, (3.0, 3.0, 0.0))
    for _ in range(40):
        s = step(truth, s, Twist(1.0, 0.0, 0.0))
        if s.contact:
            break
    assert s.contact == "static"
    assert WORLD.clearance(s.pose[:2]) >= 0.3 - 1e-9 and s.pose[0] > 3.6
