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


# --- contacts with people, by hand: the robot's disc against each person's disc ----------
# A contact is the two discs overlapping: centres closer than the robot's radius plus the
# person's. The radii differ (0.3 and 0.45 m) so that neither alone, nor twice either, is
# taken for their sum.
OPEN = ShapeWorld((8.0, 6.0))
R_ROBOT, R_PERSON = 0.3, 0.45
TOUCH = R_ROBOT + R_PERSON


def _standing(x, y, radius=R_PERSON):
    return Pedestrian("bounce", (x, y), velocity=(0.0, 0.0), radius=radius)


@pytest.mark.parametrize(
    ("gap", "contact"),
    [(1e-6, ""), (0.0, ""), (-1e-6, "moving"), (-0.2, "moving"), (-0.4, "moving")],
)
def test_a_person_touching_a_standing_robot_at_the_radius_sum(gap, contact):
    # the discs' edges ``gap`` apart (negative: overlapping), nothing moves
    truth = Truth(OPEN, Crowd((_standing(3.0 + TOUCH + gap, 3.0),)), RobotModel(radius=R_ROBOT))
    s = step(truth, initial_state(truth, (3.0, 3.0, 0.0)), Twist(0.0, 0.0, 0.0))
    assert s.contact == contact
    assert s.clearance_moving == pytest.approx(gap, abs=1e-12)


def test_a_person_walking_into_a_standing_robot_collides_when_the_discs_meet():
    # the person walks at 1 m/s from x = 5.025 towards the robot's centre at x = 3: its
    # centre is 2.025 - t from the robot's, so the discs meet at t = 2.025 - 0.75 = 1.275 s,
    # in the control period (1.25, 1.3] (20 Hz)
    walker = Pedestrian("loop", (5.025, 3.0), waypoints=((3.0, 3.0),), speed=1.0, radius=R_PERSON)
    truth = Truth(OPEN, Crowd((walker,)), RobotModel(radius=R_ROBOT))
    s = initial_state(truth, (3.0, 3.0, 0.0))
    while not s.contact and s.step < 100:
        before = s
        s = step(truth, s, Twist(0.0, 0.0, 0.0))
    assert s.contact == "moving" and s.time == 1.3
    assert before.time == 1.25
    assert before.clearance_moving == pytest.approx(2.025 - 1.25 - TOUCH, abs=1e-9)
    assert s.pose.tolist() == [3.0, 3.0, 0.0]  # the robot never moved


def test_a_contact_between_the_ends_of_a_step_is_found_on_the_sweep():
    # one sub-step of 1 s at 2 m/s: the robot's centre passes 0.5 m from a standing person
    # (inside the radius sum 0.75) though both ends of the step are 1.12 m from it
    robot = RobotModel(kind="holonomic", radius=R_ROBOT, v_max=2.0, a_max=100.0)
    truth = Truth(OPEN, Crowd((_standing(2.0, 3.5),)), robot, rate=1.0, substeps=1)
    s = step(truth, initial_state(truth, (1.0, 3.0, 0.0)), Twist(2.0, 0.0, 0.0))
    assert s.contact == "moving" and s.pose.tolist() == [1.0, 3.0, 0.0]
    # the same pass 0.8 m from the person's centre clears it by 0.05 m
    truth = Truth(OPEN, Crowd((_standing(2.0, 3.8),)), robot, rate=1.0, substeps=1)
    s = step(truth, initial_state(truth, (1.0, 3.0, 0.0)), Twist(2.0, 0.0, 0.0))
    assert s.contact == "" and s.clearance_moving == pytest.approx(0.8 - TOUCH, abs=1e-9)


def test_two_crossing_motions_meet_mid_step():
    # the robot drives +x from (1, 3), the person walks +y from (2, 2), both 2 m in the
    # step: at 0.5 s both stand at (2, 3), though they start and end 1.41 m apart
    robot = RobotModel(kind="holonomic", radius=R_ROBOT, v_max=2.0, a_max=100.0)
    walker = Pedestrian("bounce", (2.0, 2.0), velocity=(0.0, 2.0), radius=R_PERSON)
    truth = Truth(OPEN, Crowd((walker,)), robot, rate=1.0, substeps=1)
    s = step(truth, initial_state(truth, (1.0, 3.0, 0.0)), Twist(2.0, 0.0, 0.0))
    assert s.contact == "moving"
    assert s.clearance_moving == pytest.approx(-TOUCH, abs=1e-9)  # the centres meet


@pytest.mark.parametrize("person_radius", [0.1, 0.45, 1.0])
def test_the_contact_distance_is_the_sum_of_both_radii(person_radius):
    # standing 1e-3 m inside the sum touches; 1e-3 m outside it does not
    for offset, contact in ((-1e-3, "moving"), (1e-3, "")):
        centre = 3.0 + R_ROBOT + person_radius + offset
        truth = Truth(
            OPEN, Crowd((_standing(centre, 3.0, person_radius),)), RobotModel(radius=R_ROBOT)
        )
        s = step(truth, initial_state(truth, (3.0, 3.0, 0.0)), Twist(0.0, 0.0, 0.0))
        assert s.contact == contact, (person_radius, offset)
