"""The ``orca`` controller: the robot as an ORCA agent (iapf.online.controllers.orca)."""

import json
import math

import numpy as np
import pytest

from iapf.cli import main
from iapf.errors import ParameterError
from iapf.online.controllers import make_controller
from iapf.online.controllers.orca import ORCAParams, unicycle_command
from iapf.online.laser import Laser, sense
from iapf.online.messages import Tracks, Twist
from iapf.online.robot import RobotModel
from iapf.world.shapes import ShapeWorld

HALL = ShapeWorld((20.0, 10.0))
NOBODY = np.empty((0, 3))
PLAN = np.array([[2.0, 5.0], [18.0, 5.0]])


def _scan(world, pose, people=NOBODY):
    return sense(
        world.arrays, people, np.asarray(pose, float), Laser(noise=0.0), seed=0, step=0, time=0.0
    )


def _track(x, y, vx, vy, r=0.3):
    return Tracks(
        np.array([1]), np.array([[x, y]]), np.array([[vx, vy]]), np.zeros((1, 4, 4)), np.array([r])
    )


def _command(kind, pose, velocity, tracks, people=NOBODY):
    c = make_controller("orca", RobotModel(kind=kind), 0.05)
    c.set_plan(PLAN)
    return c.compute_velocity_commands(np.array(pose), velocity, _scan(HALL, pose, people), tracks)


def test_unicycle_commands_turn_towards_the_velocity_and_move_along_the_heading():
    robot = RobotModel()
    assert unicycle_command(1.0, 0.0, 0.0, robot, 0.25) == Twist(1.0, 0.0, 0.0)
    # 90 degrees off: turn at omega_max (pi/2 / 0.25 s is beyond 2 rad/s), do not move
    assert unicycle_command(0.0, 0.8, 0.0, robot, 0.25) == Twist(0.0, 0.0, 2.0)
    # 0.3 rad off: turn at 1.2 rad/s and move at the velocity's part along the heading
    t = unicycle_command(math.cos(0.3), math.sin(0.3), 0.0, robot, 0.25)
    assert (t.linear_x, t.angular_z) == pytest.approx((math.cos(0.3), 1.2))
    assert unicycle_command(-1.0, 0.0, 0.0, robot, 0.25).linear_x == 0.0  # never backwards
    assert unicycle_command(0.0, 0.0, 1.0, robot, 0.25) == Twist(0.0, 0.0, 0.0)


def test_alone_it_heads_for_the_plan_at_full_speed():
    cmd = _command("holonomic", (2.0, 5.0, 0.0), Twist(1.0, 0.0, 0.0), None)
    assert cmd.twist == Twist(1.0, 0.0, 0.0)


def test_it_steps_aside_for_a_person_it_tracks_whose_hits_are_no_static_points():
    pose, v = (6.0, 5.0, 0.0), Twist(1.0, 0.0, 0.0)
    person = np.array([[8.0, 5.05, 0.3]])  # 2 m ahead, just left of the plan
    tracked = _command("holonomic", pose, v, _track(8.0, 5.05, -1.0, 0.0), person).twist
    assert tracked.linear_y < -0.05  # it steps right, to pass the person on its left
    # the person's hits belong to its track: none is a static point besides it
    c = make_controller("orca", RobotModel(kind="holonomic"), 0.05)
    scan = _scan(HALL, pose, person)
    _, seen = c._neighbours(np.array(pose), scan, None)
    assert len(seen) > 3 and np.hypot(seen[:, 0] - 8.0, seen[:, 1] - 5.05).max() < 0.31
    assert len(c._neighbours(np.array(pose), scan, _track(8.0, 5.05, -1.0, 0.0))[1]) == 0
    # untracked, the person is seen as a standing obstacle: the robot yields it all, later
    untracked = _command("holonomic", pose, v, None, person).twist
    assert untracked != tracked
    # a person walking away at the robot's speed is no reason to turn
    ahead = _command("holonomic", pose, v, _track(8.0, 5.05, 1.0, 0.0), person).twist
    assert ahead == Twist(1.0, 0.0, 0.0)


def test_a_unicycle_turns_away_from_a_person_coming_at_it():
    pose, v = (6.0, 5.0, 0.0), Twist(1.0, 0.0, 0.0)
    cmd = _command("unicycle", pose, v, _track(8.0, 5.05, -1.0, 0.0)).twist
    assert cmd.angular_z < 0.0 and 0.0 < cmd.linear_x < 1.0 and cmd.linear_y == 0.0


def test_parameters_have_ranges():
    assert ORCAParams().time_horizon == 5.0
    with pytest.raises(ParameterError, match=r"time_horizon must lie in \[0.01, 60\] s, got 0.0"):
        make_controller("orca", RobotModel(), 0.05, {"time_horizon": 0.0})


SCENARIO = (
    "[world]\nsize = [12.0, 6.0]\n[task]\nstart = [1.0, 3.0, 0.0]\ngoal = [11.0, 3.0]\n"
    "[online]\ntime_limit = 30.0\n"
    '[[pedestrians]]\nkind = "orca"\nstart = [10.0, 3.2]\nwaypoints = [[2.0, 3.2]]\n'
    "speed = 1.0\nradius = 0.3\n"
)


def test_iapf_drive_and_bench_run_take_the_orca_controller(tmp_path, capsys):
    f = tmp_path / "cross.toml"
    f.write_text(SCENARIO)
    assert main(["drive", "--scenario", str(f), "--controller", "orca", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "reached" and d["controller"] == "orca" and d["min_clearance_m"] > 0
    run = ["bench", "run", str(f), "--drive", "--methods", "orca", "--workers", "0"]
    assert main([*run, "--progress", "off", "--out", str(tmp_path / "b"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["statuses"] == {"reached": 1}
