"""The DynaBARN worlds as online scenarios, and Gazebo's pose animation (iapf.online.dynabarn)."""

import numpy as np
import pytest

from iapf.errors import ScenarioError
from iapf.online.dynabarn import (
    Animation,
    dynabarn_data,
    dynabarn_scenario,
    gazebo_position,
    gazebo_samples,
    start_hit_time,
)
from iapf.online.pedestrians import scripted_position


def test_the_data_holds_60_worlds_of_half_metre_cylinders_that_loop():
    d = dynabarn_data()
    assert sorted(d.worlds) == list(range(60))
    cylinders = [c for w in d.worlds.values() for c in w]
    assert len(cylinders) == 963 and {r for _, r in cylinders} == {0.5}
    assert {len(w) for w in d.worlds.values()} >= {5, 24}
    assert set(d.walls.values()) == {
        ((-10.25, -10.0, -9.75, 10.0), (-10.0, 9.75, 10.0, 10.25), (-10.0, -10.25, 10.0, -9.75))
    }
    for a in d.animations.values():  # the generator's animations: from 0 s to their length
        assert a.loop and a.times[0] == 0.0 and a.times[-1] == a.length
        assert np.all(np.diff(a.times) > 0)


OPEN = Animation(
    np.array([0.0, 1.0, 3.0]), np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]), 3.0, True
)


def test_gazebos_spline_against_hand_values():
    # tangents (0.5, 0), (0.5, 1), (0, 1); at s = 1/2 Hermite weighs 1/2, 1/2, 1/8, -1/8:
    # (0.5, 0) + (0.5, 0) / 8 - (0.5, 1) / 8 in the first segment, an overshoot below y = 0
    p = gazebo_position(OPEN, [0.0, 0.5, 1.0, 2.0, 3.0, 4.0])
    assert p.tolist() == [[0, 0], [0.5, -0.125], [1, 0], [1.0625, 1.0], [0, 0], [1, 0]]
    closed = Animation(OPEN.times, np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]), 3.0, True)
    # closed: the first tangent wraps round, (p1 - p[-2]) / 2 = (0, 0)
    assert gazebo_position(closed, [0.5]).tolist() == [[0.5, 0.0]]
    held = Animation(OPEN.times, OPEN.points, 3.0, False)
    assert gazebo_position(held, [7.0]).tolist() == [[1.0, 2.0]]


def test_the_samples_keep_within_a_millimetre_of_the_spline():
    a = dynabarn_data().animations["easylibobs_0"]
    t, p = gazebo_samples(a)
    assert np.all(np.diff(t) <= 0.05 + 1e-9) and set(a.times) <= set(np.round(t, 9))
    probe = np.linspace(0.0, a.length, 4001)[:-1]
    linear = np.column_stack([np.interp(probe, t, p[:, 0]), np.interp(probe, t, p[:, 1])])
    assert np.hypot(*(linear - gazebo_position(a, probe)).T).max() <= 1e-3


def test_a_world_is_its_walls_and_scripted_cylinders():
    sc = dynabarn_scenario(5)
    assert (sc.name, sc.start, sc.goal, sc.time_limit) == (
        "dynabarn-5",
        (11.0, 0.0, 3.14),
        (-9.0, 0.0),
        100.0,
    )
    assert sc.truth.clearance(np.array([-9.0, 0.0])) == pytest.approx(0.75)  # the back wall
    assert sc.truth.clearance(np.array([0.0, 0.0])) == pytest.approx(9.75)  # top and bottom
    d = dynabarn_data()
    for person, (plugin, _) in zip(sc.people, d.worlds[5], strict=True):
        a = d.animations[plugin]
        assert person.kind == "scripted" and person.period == a.length and person.radius == 0.5
        for s in (0.0, 3.3, 17.77, a.length + 1.0):  # the script is Gazebo's motion, wrap too
            got = scripted_position(person.times, person.waypoints, person.period, s)
            assert got == pytest.approx(tuple(gazebo_position(a, [s])[0]), abs=1e-3)
    with pytest.raises(ScenarioError, match="DynaBARN has worlds 0 to 59, got 60"):
        dynabarn_scenario(60)


def test_a_delay_starts_the_cylinders_that_far_into_their_loops():
    d = dynabarn_data()
    sc = dynabarn_scenario(5, delay=30.0)
    for person, (plugin, _) in zip(sc.people, d.worlds[5], strict=True):
        a = d.animations[plugin]
        for s in (0.0, a.length - 30.0 - 0.004, a.length - 30.0 + 0.004, 41.0):  # the jump too
            got = scripted_position(person.times, person.waypoints, person.period, s)
            assert got == pytest.approx(tuple(gazebo_position(a, [s + 30.0])[0]), abs=1e-3)
    assert start_hit_time(23, delay=1.0) == pytest.approx(2.51)
    with pytest.raises(ScenarioError, match=r"delay is seconds in \[0, 1000\], got -1"):
        dynabarn_scenario(5, delay=-1)


def test_a_cylinder_reaches_the_start_of_world_23_in_3_51_s():
    assert start_hit_time(23) == pytest.approx(3.51)
    assert start_hit_time(5, horizon=100.0) == np.inf
