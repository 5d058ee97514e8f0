"""Choosing the passing side and the speed by time to collision
(iapf.online.controllers.anticipation), the map that keeps no marks of tracked people,
and the iapf controller's hook."""

import math

import numpy as np
import pytest

from iapf.online.controllers import make_controller
from iapf.online.controllers.anticipation import anticipate, candidates, evaluate
from iapf.online.controllers.points import point_grid
from iapf.online.messages import Twist
from iapf.online.robot import RobotModel

NOBODY = np.empty((0, 2))


def person(x, y, vx, vy, r=0.3, var=0.0):
    return (
        np.array([[x, y]], float),
        np.array([[vx, vy]], float),
        np.diag([var, var, 0.0, 0.0])[None],
        np.array([r]),
    )


def test_the_time_to_collision_of_a_head_on_walk_and_of_standing():
    g = point_grid(NOBODY, 0.0, 0.0, 5.0, 0.5)
    lim = np.array([1.0, 0.0, 2.0, 1e9, 1e9, 1.0])  # instant acceleration
    cmds = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    pos, vel, cov, _ = person(3.0, 0.0, -1.0, 0.0)
    out = evaluate(g, 0.0, 0.0, 0.0, np.zeros(3), cmds, True, lim, 0.1, 3.0, 0.3, pos, vel,
                   cov, np.array([0.6]), 0.0, np.array([1.0, 0.0]))  # fmt: skip
    # closing at 2 m/s from 3 m to 0.6 m: 1.2 s; standing, it arrives at 2.4 s
    assert out[0, 0] == pytest.approx(1.2)
    assert out[1, 0] == pytest.approx(2.4)
    assert out[0, 2] == pytest.approx(0.0)  # the preferred velocity deviates by nothing
    # the person's uncertainty grows the reach: one sigma of 0.3 m meets sooner
    wide = person(3.0, 0.0, -1.0, 0.0, var=0.09)[2]
    out = evaluate(g, 0.0, 0.0, 0.0, np.zeros(3), cmds, True, lim, 0.1, 3.0, 0.3, pos, vel,
                   wide, np.array([0.6]), 1.0, np.array([1.0, 0.0]))  # fmt: skip
    assert out[0, 0] == pytest.approx(1.1)  # 3 - 2 t <= 0.9


def test_with_nobody_near_the_command_is_driven_unchanged():
    m = RobotModel(kind="holonomic")
    far = person(20.0, 20.0, 0.0, 0.0)
    cmd = Twist(0.8, 0.1, 0.3)
    assert anticipate(m, np.zeros(3), Twist(0.8), cmd, NOBODY, far) == (cmd, math.inf)


@pytest.mark.parametrize("kind", ["holonomic", "unicycle"])
def test_a_person_crossing_ahead_is_passed_behind_or_let_by(kind):
    # from the right, to cross the robot's line 1.5 m ahead just as the robot gets there
    m = RobotModel(kind=kind)
    crossing = person(1.5, -1.5, 0.0, 1.0)
    twist, tc = anticipate(m, np.zeros(3), Twist(1.0), Twist(1.0), NOBODY, crossing)
    assert tc == math.inf
    assert twist != Twist(1.0)
    # what was chosen keeps clear of the person over the whole horizon
    g = point_grid(NOBODY, 0.0, 0.0, 5.0, 0.5)
    c, s = 1.0, 0.0
    world = (np.array([[twist.linear_x, twist.linear_y, 0.0]]) if kind == "holonomic"
             else np.array([[twist.linear_x * c, twist.linear_x * s, 0.0]]))  # fmt: skip
    if kind == "unicycle":  # its command turns: look at the direction it turns towards
        assert twist.linear_x < 1.0 or twist.angular_z != 0.0
    else:
        out = evaluate(g, 0.0, 0.0, 0.0, np.array([1.0, 0.0, 0.0]), world, True, m.limits(),
                       0.1, 3.0, 0.3, *crossing[:3], np.array([0.7]), 0.0,
                       np.array([1.0, 0.0]))  # fmt: skip
        assert out[0, 0] == math.inf


def test_a_holonomic_robot_with_a_270_degree_laser_never_chooses_a_way_behind_it():
    m = RobotModel(kind="holonomic")
    seen = (-0.75 * math.pi, 0.75 * math.pi)
    out = candidates(m, seen, 0.5)
    heading = np.arctan2(out[:, 1], out[:, 0]) - 0.5
    heading = (heading + math.pi) % (2 * math.pi) - math.pi
    moving = np.hypot(out[:, 0], out[:, 1]) > 0
    assert np.all(np.abs(heading[moving]) <= 0.75 * math.pi + 1e-9)
    assert len(out) < len(candidates(m, None, 0.5))


def test_a_wall_rules_out_the_way_into_it():
    m = RobotModel(kind="holonomic")
    coming = person(2.5, 0.0, -1.0, 0.0)  # head on
    wall = np.column_stack([np.linspace(-1, 3, 41), np.full(41, 0.8)])  # 0.8 m to the left
    twist, tc = anticipate(m, np.zeros(3), Twist(1.0), Twist(1.0), wall, coming)
    assert tc == math.inf
    assert twist.linear_y <= 0.0  # aside to the right, away from the wall


def test_iapf_anticipates_by_default_and_apf_does_not():
    m = RobotModel()
    assert make_controller("iapf", m, 0.05).params.anticipation_horizon == 3.0
    assert make_controller("apf", m, 0.05).params.anticipation_horizon == 0.0


def test_the_robots_map_keeps_no_mark_of_a_tracked_person():
    from iapf.online.belief import OCCUPIED, BeliefMap
    from iapf.online.controllers.people import on_tracks
    from iapf.online.laser import Laser, sense
    from iapf.online.messages import Tracks
    from iapf.world.shapes import ShapeWorld

    room = ShapeWorld((10.0, 6.0))
    pose = np.array([2.0, 3.0, 0.0])
    who = np.array([[4.0, 3.0, 0.3]])
    scan = sense(room.arrays, who, pose, Laser(noise=0.0), seed=0, step=0, time=0.0)
    tracks = Tracks(np.array([0]), who[:, :2], np.zeros((1, 2)), np.zeros((1, 4, 4)),
                    np.array([0.3]), 0.0)  # fmt: skip
    skip = on_tracks(scan, pose, tracks)
    assert skip is not None and 0 < skip.sum() < len(skip)
    marked, unmarked = (BeliefMap((60, 100), 0.1, (0.0, 0.0)) for _ in range(2))
    marked.update(pose, scan)
    unmarked.update(pose, scan, skip)
    near = np.s_[27:34, 36:44]  # the cells around (4, 3)
    assert (marked.cells[near] == OCCUPIED).any()
    assert not (unmarked.cells[near] == OCCUPIED).any()
    # the walls are marked all the same
    assert (unmarked.cells == OCCUPIED).sum() == (marked.cells == OCCUPIED).sum() - (
        marked.cells[near] == OCCUPIED
    ).sum()
    assert on_tracks(scan, pose, Tracks.empty()) is None
