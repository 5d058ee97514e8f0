"""Scripted moving obstacles: timed key frames, linear between them (iapf.online.pedestrians),
as the simulator and the scenario files take them."""

import numpy as np
import pytest

from iapf.errors import ParameterError, ScenarioError
from iapf.online.messages import Twist
from iapf.online.pedestrians import (
    SOCIAL,
    Crowd,
    Pedestrian,
    scripted_position,
    step_people,
)
from iapf.online.robot import RobotModel
from iapf.online.scenario_toml import online_from_dict
from iapf.online.sim import Truth, initial_state, step
from iapf.world.shapes import ShapeWorld

FAR = np.array([1e6, 1e6, 0.0, 0.0, 0.3])
KEYS = ((1.0, 1.0), (3.0, 1.0), (3.0, 5.0))  # at 2 s, 4 s and 6 s


@pytest.mark.parametrize(
    ("t", "expected"),
    [
        (0.0, (1.0, 1.0)),  # before the first key frame: its pose, held
        (2.0, (1.0, 1.0)),  # at a key frame
        (3.0, (2.0, 1.0)),  # half way from the first to the second
        (4.0, (3.0, 1.0)),
        (5.5, (3.0, 4.0)),  # three quarters of the way up
        (6.0, (3.0, 5.0)),
        (60.0, (3.0, 5.0)),  # after the last: its pose, held
    ],
)
def test_positions_between_at_before_and_after_the_key_frames(t, expected):
    assert scripted_position((2.0, 4.0, 6.0), KEYS, 0.0, t) == pytest.approx(expected, abs=1e-12)


def test_a_period_wraps_the_time_and_two_frames_at_one_time_jump():
    assert scripted_position((2.0, 4.0, 6.0), KEYS, 8.0, 11.0) == pytest.approx((2.0, 1.0))
    assert scripted_position((2.0, 4.0, 6.0), KEYS, 8.0, 15.0) == (3.0, 5.0)  # held to 16 s
    assert scripted_position((2.0, 4.0, 6.0), KEYS, 8.0, 16.0) == (1.0, 1.0)  # wrapped
    jump = ((0.0, 0.0), (1.0, 0.0), (5.0, 0.0), (6.0, 0.0))
    times = (0.0, 1.0, 1.0, 2.0)
    assert scripted_position(times, jump, 0.0, 0.999) == pytest.approx((0.999, 0.0))
    assert scripted_position(times, jump, 0.0, 1.0) == (5.0, 0.0)  # the later frame at once
    assert scripted_position(times, jump, 0.0, 1.5) == (5.5, 0.0)


def test_the_kernel_follows_the_script_with_its_velocity_and_a_nanosecond_clock():
    p = Pedestrian("scripted", (1.0, 1.0), waypoints=KEYS, times=(2.0, 4.0, 6.0), period=8.0)
    crowd = Crowd((p,))
    pos, vel, clock = crowd.initial()
    w = ShapeWorld((10.0, 10.0)).arrays
    for k in range(1, 1001):  # 10 s in steps of 0.01 s
        pos, vel, clock = step_people(
            w, crowd.kind, crowd.radius, crowd.speed, crowd.waypoints, crowd.first,
            pos, vel, clock, FAR, crowd.sees_robot, 0.01, SOCIAL,
        )  # fmt: skip
        assert pos[0] == pytest.approx(scripted_position(p.times, KEYS, 8.0, k / 100), abs=1e-9)
        if k == 300:
            assert vel[0].tolist() == [1.0, 0.0]  # 2 m in 2 s along x
        if k == 530:
            assert vel[0].tolist() == [0.0, 2.0]  # 4 m in 2 s up
        if k == 700:
            assert vel[0].tolist() == [0.0, 0.0]  # held
    assert clock.tolist() == [10_000_000_000]


def _standing_robot(people):
    truth = Truth(ShapeWorld((10.0, 5.0)), Crowd(people), RobotModel(radius=0.3))
    state = initial_state(truth, (5.0, 2.5, 0.0))
    return truth, state


def test_a_scripted_disc_hits_a_standing_robot_at_the_predicted_time():
    # radius 0.2 + 0.3: contact when the centre reaches x = 4.5, at 3.52 s (0.98 + t)
    p = Pedestrian(
        "scripted", (0.98, 2.5), waypoints=((0.98, 2.5), (8.98, 2.5)), times=(0, 8), radius=0.2
    )
    truth, state = _standing_robot((p,))
    while not state.contact and state.time < 10.0:
        before = state
        state = step(truth, state, Twist(0.0, 0.0, 0.0))
    assert state.contact == "moving"
    assert state.step == 71 and state.time == pytest.approx(3.55)  # the period (3.50, 3.55]
    assert before.clearance_moving == pytest.approx(0.02, abs=1e-9)  # at 3.50 s
    assert state.pose.tolist() == [5.0, 2.5, 0.0]


def test_a_jump_across_the_robot_is_no_contact():
    # a loop around the robot whose wrap jumps from (2, 2.5) back to (8, 2.5), straight
    # through the robot at (5, 2.5): the disc is never near it, nor is the jump a sweep
    keys = ((8.0, 2.5), (8.0, 4.5), (2.0, 4.5), (2.0, 2.5))
    p = Pedestrian("scripted", keys[0], waypoints=keys, times=(0, 1, 2, 3), period=3.0)
    truth, state = _standing_robot((p,))
    closest = np.inf
    for _ in range(100):  # 5 s: one wrap at 3 s
        state = step(truth, state, Twist(0.0, 0.0, 0.0))
        closest = min(closest, state.clearance_moving)
    assert state.contact == ""
    assert state.people_pos[0] == pytest.approx(scripted_position(p.times, keys, 3.0, 5.0))
    assert closest == pytest.approx(1.45, abs=1e-9)  # passing (5, 4.5): 2 m less both radii


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ({"times": (0.0,)}, "one time per waypoint, got 1 times for 2 waypoints"),
        ({"times": ("soon", 1.0)}, r"times and period must be numbers, got \('soon', 1.0\), 0.0"),
        ({"times": (2.0, 1.0)}, r"never decreasing, got \[2.0, 1.0\]"),
        ({"times": (0.0, 2.0), "period": 1.0}, "period must be 0 .* at least the last time 2 s"),
        ({"times": (0.0, 2.0), "start": (4.0, 4.0)}, r"position at t = 0, \(1, 1\), got \(4, 4\)"),
    ],
)
def test_bad_scripts_get_one_message(extra, message):
    args = {"start": (1.0, 1.0), "waypoints": ((1.0, 1.0), (3.0, 1.0)), **extra}
    with pytest.raises(ParameterError, match=message):
        Pedestrian("scripted", **args)
    with pytest.raises(ParameterError, match="times and period are for scripted pedestrians"):
        Pedestrian("loop", (1.0, 1.0), waypoints=((2.0, 1.0),), times=(0.0,))


def _file(person):
    return {
        "world": {"size": [10, 5]},
        "task": {"start": [1, 1, 0], "goal": [9, 4]},
        "pedestrians": [person],
    }


def test_a_scenario_file_takes_a_scripted_person_whose_start_is_its_script():
    person = {"kind": "scripted", "waypoints": [[5, 4], [5, 1]], "times": [1, 3], "period": 4}
    sc = online_from_dict(_file(person), where="s.toml")
    (p,) = sc.people
    assert (p.start, p.times, p.period) == ((5.0, 4.0), (1.0, 3.0), 4.0)
    person["times"] = [1]
    with pytest.raises(ScenarioError, match=r"s.toml: \[\[pedestrians\]\] 0: .*one time per"):
        online_from_dict(_file(person), where="s.toml")
