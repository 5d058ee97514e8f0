"""One contract test for every registered controller (iapf.online.controllers)."""

import math

import numpy as np
import pytest

from iapf.errors import ParameterError
from iapf.online.controllers import CONTROLLERS, GoalChecker, ProgressChecker, make_controller
from iapf.online.drive import drive
from iapf.online.laser import Laser, sense
from iapf.online.messages import Command, Twist
from iapf.online.robot import RobotModel, integrate
from iapf.online.scenarios import OnlineScenario
from iapf.world.shapes import ShapeWorld

ROOM = ShapeWorld((8.0, 5.0))
WALL = ShapeWorld((10.0, 6.0), rectangles=[(4.5, 0.0, 5.5, 3.8)])


def _scan(world, pose):
    return sense(
        world.arrays,
        np.empty((0, 3)),
        np.asarray(pose, float),
        Laser(noise=0.0),
        seed=0,
        step=0,
        time=0.0,
    )


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
def test_contract(name):
    robot = RobotModel()
    c = make_controller(name, robot, 0.05)
    pose = np.array([1.0, 2.5, 0.0])
    idle = c.compute_velocity_commands(pose, Twist(), _scan(ROOM, pose))
    assert isinstance(idle, Command) and idle.twist == Twist()  # no plan: stand still
    c.set_plan(np.array([[1.0, 2.5], [4.0, 2.5], [7.0, 2.5]]))
    cmd = c.compute_velocity_commands(pose, Twist(), _scan(ROOM, pose))
    assert cmd.twist.linear_x > 0.0 and abs(cmd.twist.linear_y) < 1e-12  # the plan is ahead
    assert abs(cmd.twist.linear_x) <= robot.v_max and abs(cmd.twist.angular_z) <= robot.omega_max
    again = make_controller(name, robot, 0.05)
    again.set_plan(np.array([[1.0, 2.5], [4.0, 2.5], [7.0, 2.5]]))
    assert again.compute_velocity_commands(pose, Twist(), _scan(ROOM, pose)) == cmd  # deterministic
    # one second closed loop, within the robot's limits as the drive applies them: it gets on
    # along the plan (from rest, at most 0.7 m at a_max 1.5 m/s^2 and v_max 1 m/s)
    p, v = pose, Twist()
    for _ in range(20):
        v = robot.limit(v, c.compute_velocity_commands(p, v, _scan(ROOM, p)).twist, 0.05)
        p = np.array(integrate(*p, v.linear_x, v.linear_y, v.angular_z, 0.05))
    assert p[0] - pose[0] > 0.4 and abs(p[1] - pose[1]) < 0.05, p
    c.reset()
    assert c.compute_velocity_commands(pose, Twist(), _scan(ROOM, pose)).twist == Twist()


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
@pytest.mark.parametrize("kind", ["unicycle", "holonomic"])
def test_every_controller_drives_round_a_wall(name, kind):
    robot = RobotModel(kind=kind)
    sc = OnlineScenario(
        "wall",
        WALL,
        WALL,
        (1.5, 1.5, 0.0),
        (8.5, 1.5),
        robot=robot,
        laser=Laser(fov=2 * math.pi, beams=360) if kind == "holonomic" else Laser(beams=360),
    )
    res = drive(sc, name, time_limit=40.0)
    assert res.status.value == "reached", (name, kind, res.status, res.collided_with)
    assert res.measures.min_clearance_static_m > 0.0


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
def test_unknown_parameters_name_the_controller(name):
    with pytest.raises(ParameterError, match=f"unknown {name} parameter 'zeta'"):
        make_controller(name, RobotModel(), 0.05, {"zeta": 1.0})


def test_goal_and_progress_checkers():
    assert not GoalChecker(0.25).is_reached(np.array([0.0, 0.3, 0.0]), (0.0, 0.0))
    p = ProgressChecker(0.5, 10.0)
    assert all(p.check(np.array([0.01 * k, 0.0, 0.0]), float(k)) for k in range(10))
    assert not p.check(np.array([0.1, 0.0, 0.0]), 10.5)
    with pytest.raises(ParameterError):
        ProgressChecker(0.0, 10.0)


def test_iapf_turns_in_place_rather_than_drive_into_a_post_it_faces():
    post = ShapeWorld((6.0, 6.0), rectangles=[(2.3, 2.8, 2.5, 3.2)])
    c = make_controller("iapf", RobotModel(radius=0.25), 0.05)
    pose = np.array([2.0, 3.0, 0.0])  # 0.05 m from the post, facing it
    c.set_plan(np.array([[2.0, 3.0], [2.6, 4.0], [5.0, 5.0]]))  # the target is round it
    cmd = c.compute_velocity_commands(pose, Twist(), _scan(post, pose))
    assert cmd.twist.linear_x < 0.05 and cmd.twist.angular_z > 0.0  # turns left, nearly in place
    away = np.array([2.0, 3.0, np.pi / 2])
    cmd = c.compute_velocity_commands(away, Twist(), _scan(post, away))
    assert cmd.twist.linear_x > 0.0  # heading clear of it: it drives
    # the regulation itself: full speed at the post is cut to nothing, the turn is kept;
    # farther it may go at the speed it can still stop from (braking at 1.2 m/s^2)
    close = np.array([2.03, 3.0, 0.0])  # 0.02 m from it: within the stop margin (0.03)
    ahead = c._regulate(close, Twist(), Twist(1.0, 0.0, 0.4), _scan(post, close))
    assert ahead == Twist(0.0, 0.0, 0.4)
    back = np.array([1.7, 3.0, 0.0])  # 0.32 m to go before the margin, at 0.8 m/s
    slower = c._regulate(back, Twist(0.8, 0.0, 0.0), Twist(1.0, 0.0, 0.0), _scan(post, back))
    assert 0.0 < slower.linear_x < 1.0


@pytest.mark.parametrize("world", ["world_4", "world_158"])
def test_iapf_crosses_barn_worlds_without_a_prior_map(world):
    from pathlib import Path

    from iapf.experiments.driving import online_problem
    from iapf.experiments.suites import parse_suite

    barn = Path(__file__).parents[1] / "data" / "barn"
    (problem,) = [p for p in parse_suite(str(barn)) if p.name == world]
    # the folder's disc (BARN's default robot is the Jackal's box, which iapf does not yet
    # drive through these worlds: it stops short, safely, when no turn is clear)
    sc, protocol = online_problem(problem, {"preset": "disc"}, {})
    res = drive(sc, "iapf", goal_tolerance=protocol.goal_tolerance)
    assert res.status.value == "reached" and res.measures.min_clearance_static_m > 0.0
