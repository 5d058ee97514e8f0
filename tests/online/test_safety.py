"""The safety layer: stops before a person who steps in front, slows near people, gives
way to someone who walks on, and leaves a clear command alone (hand-made scans, tracks)."""

import numpy as np
import pytest

from iapf.errors import ParameterError
from iapf.online.drive import drive
from iapf.online.laser import Laser, sense
from iapf.online.messages import Tracks, Twist
from iapf.online.navigator import Navigator
from iapf.online.robot import RobotModel
from iapf.online.safety import SafetyLayer, SafetyParams
from iapf.online.scenarios import OnlineScenario
from iapf.world.shapes import ShapeWorld

ROOM = ShapeWorld((10.0, 6.0))
POSE = np.array([2.0, 3.0, 0.0])


def _person(xy, v=(0.0, 0.0), radius=0.3, time=0.0):
    return Tracks(
        np.array([4]),
        np.array([xy], float),
        np.array([v], float),
        np.zeros((1, 4, 4)),
        np.array([radius]),
        time,
    )


def _scan(people=(), pose=POSE, fov=1.5 * np.pi):
    discs = np.array([[x, y, r] for x, y, r in people], float).reshape(-1, 3)
    laser = Laser(noise=0.0, fov=fov)
    return sense(ROOM.arrays, discs, pose, laser, seed=0, step=0, time=0.0)


def test_a_clear_command_passes_unchanged():
    layer = SafetyLayer(RobotModel(), 0.05)
    cmd = Twist(1.0, 0.0, 0.3)
    assert layer.filter(POSE, Twist(1.0), cmd, _scan(), None) == (cmd, "")
    far = _person((7.0, 5.0))  # 5 m away, standing
    assert layer.filter(POSE, Twist(1.0), cmd, _scan([(7.0, 5.0, 0.3)]), far) == (cmd, "")


def test_it_stops_before_a_person_who_steps_in_front():
    layer = SafetyLayer(RobotModel(), 0.05)
    person = _person((2.7, 3.0))  # 0.1 m from the robot's front, standing
    twist, action = layer.filter(POSE, Twist(), Twist(1.0), _scan([(2.7, 3.0, 0.3)]), person)
    assert (action, twist.linear_x) == ("stop", 0.0)


def test_it_cuts_the_speed_to_one_that_keeps_two_seconds_before_a_person_ahead():
    layer = SafetyLayer(RobotModel(), 0.05)
    person = _person((3.1, 3.0))  # a gap of 0.5 m ahead
    twist, action = layer.filter(POSE, Twist(0.3), Twist(1.0), _scan([(3.1, 3.0, 0.3)]), person)
    assert action == "approach" and 0.0 < twist.linear_x < 0.5
    # 0.2 of the command: from 0.3 m/s, 0.40 m in the next 2 s (time_before_collision,
    # as Nav2's example configuration) of the 0.45 m it has (the gap less the 0.05 m margin); 0.3
    # would take 0.6 m
    assert twist.linear_x == pytest.approx(0.2)


def test_it_slows_in_the_slowdown_zone_beside_a_person():
    layer = SafetyLayer(RobotModel(), 0.05)
    person = _person((2.0, 3.8))  # 0.2 m beside it: within the 0.3 m zone, not in the way
    twist, action = layer.filter(POSE, Twist(0.5), Twist(1.0), _scan([(2.0, 3.8, 0.3)]), person)
    assert (action, twist.linear_x) == ("slowdown", 0.5)  # half of v_max
    beyond = _person((2.0, 4.0))  # 0.4 m beside it: outside the zone
    assert layer.filter(POSE, Twist(0.5), Twist(1.0), _scan([(2.0, 4.0, 0.3)]), beyond)[1] == ""


def test_a_standing_robot_backs_away_from_a_person_who_walks_at_it():
    layer = SafetyLayer(RobotModel(v_min=-0.5), 0.05)
    person = _person((3.5, 3.0), v=(-1.0, 0.0))  # 0.9 m of gap, closing at 1 m/s
    seen = _scan([(3.5, 3.0, 0.3)], fov=2 * np.pi)  # a 360-degree laser sees behind
    twist, action = layer.filter(POSE, Twist(), Twist(), seen, person)
    assert action in ("evade", "brace") and twist.linear_x == -0.5  # as far as it may
    later = _person((5.2, 3.0), v=(-1.0, 0.0))  # 2.6 m: a stop meets it after the horizon
    assert layer.filter(POSE, Twist(), Twist(), _scan([(5.2, 3.0, 0.3)]), later)[1] == ""
    # behind a 270-degree laser nothing is seen: it stops rather than back blind
    blind = layer.filter(POSE, Twist(), Twist(), _scan([(3.5, 3.0, 0.3)]), person)
    assert blind == (Twist(), "stop")


def test_a_holonomic_robots_way_out_stays_in_its_lasers_field_of_view():
    from iapf.online.controllers.people import give_way, people_rows, scan_field

    robot = RobotModel(kind="holonomic")
    person = _person((3.2, 3.0), v=(-1.0, 0.0))  # 0.6 m of gap, walking at it at 1 m/s
    people = people_rows(person, 0.0)
    xs = np.linspace(-1.0, 4.0, 101)  # a corridor 1.4 m wide: the way out is back
    walls = np.vstack([np.column_stack([xs, np.full(101, y)]) for y in (2.3, 3.7)])
    blind, _ = give_way(robot, 0.05, POSE, Twist(), Twist(), walls, people, 2.0)
    assert abs(np.arctan2(blind.linear_y, blind.linear_x)) > 0.75 * np.pi  # back, blind
    seen = scan_field(_scan([(3.2, 3.0, 0.3)]))
    assert seen == pytest.approx((-0.75 * np.pi, 0.75 * np.pi))  # a 270-degree laser
    twist, action = give_way(robot, 0.05, POSE, Twist(), Twist(), walls, people, 2.0, seen=seen)
    heading = abs(np.arctan2(twist.linear_y, twist.linear_x))
    assert action == "evade" and heading <= 0.75 * np.pi + 1e-9  # back, but where it sees


def test_a_way_out_never_leads_into_a_wall():
    from iapf.online.safety import _meets_walls

    wall = np.array([[2.0, y] for y in np.linspace(2.0, 4.0, 21)])  # 0.5 m behind the robot
    assert _meets_walls(np.array([2.5, 3.0, 0.0]), Twist(-0.5), wall, 0.3, 1.0)
    assert not _meets_walls(np.array([2.5, 3.0, 0.0]), Twist(0.5), wall, 0.3, 1.0)
    assert not _meets_walls(np.array([2.5, 3.0, 0.0]), Twist(-0.5), wall[:0], 0.3, 1.0)


def test_a_holonomic_robot_steps_aside():
    layer = SafetyLayer(RobotModel(kind="holonomic"), 0.05)
    person = _person((3.2, 3.0), v=(-1.0, 0.0))
    twist, action = layer.filter(POSE, Twist(), Twist(), _scan([(3.2, 3.0, 0.3)]), person)
    assert action == "evade" and abs(twist.linear_y) > 0.4


def test_switched_off_it_does_nothing():
    layer = SafetyLayer(RobotModel(), 0.05, SafetyParams(enabled=False))
    person = _person((2.7, 3.0))
    assert layer.filter(POSE, Twist(), Twist(1.0), _scan([(2.7, 3.0, 0.3)]), person) == (
        Twist(1.0),
        "",
    )


def test_a_wall_in_front_is_approached_no_faster_than_the_robot_can_stop():
    layer = SafetyLayer(RobotModel(), 0.05)
    near_wall = np.array([9.45, 3.0, 0.0])  # 0.25 m of gap to the wall at x = 10
    twist, action = layer.filter(near_wall, Twist(1.0), Twist(1.0), _scan(pose=near_wall), None)
    assert action in ("approach", "stop") and twist.linear_x < 1.0


def test_settings_are_checked():
    with pytest.raises(ParameterError, match=r"safety.time_before_collision must lie in"):
        SafetyParams(time_before_collision=-1.0)
    with pytest.raises(ParameterError, match="safety.enabled must be true or false"):
        SafetyParams(enabled="no")


def test_drive_switches_it_and_refuses_bad_settings():
    # a person standing in a corridor of the robot's way: the robot must slow for it
    sc = OnlineScenario(
        "standing",
        ROOM,
        ROOM,
        (1.0, 3.0, 0.0),
        (9.0, 3.0),
        robot=RobotModel(),
    )
    on = drive(sc, "rpp", time_limit=3.0)
    off = drive(sc, "rpp", time_limit=3.0, safety=False)
    assert [e for e in off.events if e.kind == "safety"] == []
    assert on.trajectory.command.tolist() == off.trajectory.command.tolist()  # nothing near
    with pytest.raises(ParameterError, match="drive: safety must be"):
        drive(sc, "rpp", safety="off")
    with pytest.raises(ParameterError, match="unknown safety parameter 'horizon'"):
        drive(sc, "rpp", safety={"horizon": 1.0})


def test_the_navigator_reports_each_change_of_action(monkeypatch):
    from iapf.online.belief import BeliefMap
    from iapf.online.controllers import GoalChecker, ProgressChecker, make_controller
    from iapf.online.planning import PlanningConfig

    robot = RobotModel()
    grid = ROOM.occupancy(0.1, 0.0)
    nav = Navigator(
        BeliefMap(grid.shape, grid.resolution, grid.origin, grid),
        make_controller("rpp", robot, 0.05),
        (9.0, 3.0),
        robot.radius,
        PlanningConfig(),
        GoalChecker(),
        ProgressChecker(),
        SafetyLayer(robot, 0.05),
    )
    first, _ = nav.tick(POSE, Twist(), _scan(), 0.0, None)  # the way is clear: it drives
    assert first.twist.linear_x == pytest.approx(1.0)
    # a person walks in from the right, 0.8 m ahead: rpp sees a post beside its path and
    # keeps its speed; the layer cuts it (twice), then lets it go once the person is gone
    scan = _scan([(2.8, 2.3, 0.3)])
    walker = _person((2.8, 2.3), v=(0.0, 1.0))
    slowed = [nav.tick(POSE, Twist(0.5), scan, t, walker)[0] for t in (0.05, 0.1)]
    cmd, _ = nav.tick(POSE, Twist(0.5), _scan(), 0.15, None)
    kinds = [(e.time, e.reason) for e in nav.events if e.kind == "safety"]
    assert kinds == [(0.05, "approach"), (0.15, "released")]
    assert [c.twist.linear_x for c in slowed] == [0.1, 0.1]
    assert cmd.twist.linear_x == pytest.approx(1.0)
    assert nav.safety_steps == {"approach": 2}
