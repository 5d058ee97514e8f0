"""Where people will be and getting out of their way (iapf.online.controllers.people), and
the iapf controller driven by hand-made tracks."""

import math

import numpy as np
import pytest

from iapf.online.controllers import make_controller
from iapf.online.controllers.people import (
    people_force,
    people_rows,
    position_sigma,
    predicted_points,
)
from iapf.online.laser import Laser, sense
from iapf.online.messages import Tracks, Twist
from iapf.online.robot import RobotModel, integrate
from iapf.world.shapes import ShapeWorld

ROOM = ShapeWorld((10.0, 6.0))
FIELD = (25.0, 8.0, 1.0, 2.0, 0.3, 1.0)  # xi, eta, rho0, n, robot radius, goal floor


def test_the_uncertainty_grows_with_the_velocity_covariance():
    cov = np.zeros((4, 4))
    cov[0, 0] = cov[1, 1] = 0.01  # 0.1 m now
    cov[2, 2] = 0.09  # 0.3 m/s along x
    cov[0, 2] = cov[2, 0] = 0.01  # position and velocity correlated
    # the x variance after t: 0.01 + 2 t 0.01 + t^2 0.09; at t = 2: 0.41
    assert position_sigma(cov, 2.0) == pytest.approx(math.sqrt(0.41))
    assert position_sigma(cov, 0.0) == pytest.approx(0.1)


def test_the_predicted_point_is_the_closest_approach_as_the_robot_moves_on():
    # the robot at the origin drives +x at 1 m/s; a person at (2, -1) walks +y at 1 m/s:
    # relative to the robot the person is at (2 - t, -1 + t), nearest at t = 1.5 s,
    # (0.5, 0.5) away, so its disc's edge lies 0.7071 - 0.3 m away along the diagonal
    pos, vel = np.array([[2.0, -1.0]]), np.array([[0.0, 1.0]])
    row = predicted_points(pos, vel, np.zeros((1, 4, 4)), np.array([0.3]), 0.0, 0.0, 1.0, 0.0,
                           2.0, 0.25, 1.0)[0]  # fmt: skip
    gap = math.sqrt(0.5) - 0.3
    expected = [gap / math.sqrt(2), gap / math.sqrt(2), gap, 1.5, 0.3]
    assert row.tolist() == pytest.approx(expected)
    # standing, the robot sees the person pass 2 m ahead at t = 1 s
    still = predicted_points(pos, vel, np.zeros((1, 4, 4)), np.array([0.3]), 0.0, 0.0, 0.0, 0.0,
                             2.0, 0.25, 1.0)[0]  # fmt: skip
    assert still.tolist() == pytest.approx([1.7, 0.0, 1.7, 1.0, 0.3])


def test_an_uncertain_person_is_a_wider_disc_later():
    # sigma of the speed 0.2 m/s on each axis: the radius grows by 0.2 t; the gaps at the
    # samples 1.25, 1.5, 1.75, 2 s are 0.241, 0.107, 0.141, 0.300: t = 1.5 s, radius 0.6
    cov = np.zeros((1, 4, 4))
    cov[0, 2, 2] = cov[0, 3, 3] = 0.04
    pos, vel = np.array([[2.0, -1.0]]), np.array([[0.0, 1.0]])
    row = predicted_points(pos, vel, cov, np.array([0.3]), 0.0, 0.0, 1.0, 0.0, 2.0, 0.25, 1.0)[0]
    assert row[3] == 1.5 and row[4] == pytest.approx(0.6)
    assert row[2] == pytest.approx(math.sqrt(0.5) - 0.6)


def _force(rows, vel, sides, target=(0.0, 2.0)):
    return people_force(0.0, 0.0, *target, *FIELD, np.array(rows, float),
                        np.array(vel, float), sides)  # fmt: skip


def test_the_repulsion_of_a_person_crossing_ahead_passes_behind_them():
    # the robot at the origin, its target 2 m ahead (+y); a person's predicted edge 0.9 m
    # ahead (rho = 0.9 - 0.3 = 0.6). eq. 2: 8 (1/0.6 - 1) / 0.36 * 2^2 = 59.259 against the
    # attraction, so turned to the tangent; eq. 3: (2/2) 8 (1/0.6 - 1)^2 2 = 7.111 towards
    # the target
    row = [[0.0, 0.9, 0.9, 0.5, 0.3]]
    sides = np.zeros(1)
    fx, fy = _force(row, [[1.0, 0.0]], sides)  # walking left to right: pass on the left
    assert (fx, fy) == pytest.approx((-59.259259, 7.111111)) and sides.tolist() == [-1.0]
    sides = np.zeros(1)
    fx, fy = _force(row, [[-1.0, 0.0]], sides)  # right to left: pass on the right
    assert (fx, fy) == pytest.approx((59.259259, 7.111111)) and sides.tolist() == [1.0]
    sides = np.zeros(1)
    assert _force(row, [[0.0, 0.0]], sides) == pytest.approx((59.259259, 7.111111))
    assert sides.tolist() == [1.0]  # standing on the line: the robot's right, the tie rule
    # the side is kept while the person repels, whichever way they turn
    assert _force(row, [[1.0, 0.0]], sides) == pytest.approx((59.259259, 7.111111))


def test_the_repulsion_ends_at_its_influence_and_holds_near_the_goal():
    sides = np.array([1.0])
    far = [[0.0, 1.4, 1.4, 0.0, 0.3]]  # rho = 1.1 > rho0
    assert _force(far, [[0.0, 0.0]], sides) == (0.0, 0.0) and sides.tolist() == [0.0]
    # the target 0.1 m away: rho_g^n would be 0.01, the floor keeps it 1 for a person who
    # walks (they still push a robot at its goal): eq. 2 with rho = 0.6: 8 (1/0.6 - 1) / 0.36
    behind = [[0.0, -0.9, 0.9, 0.0, 0.3]]  # the person behind, the target ahead
    k = 1 / 0.6 - 1
    walker = _force(behind, [[0.0, 1.0]], np.zeros(1), target=(0.0, 0.1))
    assert walker == pytest.approx((0.0, 8 * k / 0.36 + 8 * k * k))
    # one who stands is an obstacle like any other: the paper's factor lets the robot reach
    # its goal beside them (eq. 2 times 0.1^2, eq. 3 times 0.1)
    stander = _force(behind, [[0.0, 0.0]], np.zeros(1), target=(0.0, 0.1))
    assert stander == pytest.approx((0.0, 8 * k / 0.36 * 0.01 + 8 * k * k * 0.1))


def test_tracks_are_read_at_the_scan_time():
    tr = Tracks(np.array([1]), np.array([[1.0, 1.0]]), np.array([[1.0, 0.0]]),
                np.zeros((1, 4, 4)), np.array([0.3]), time=2.0)  # fmt: skip
    pos, vel, cov, rad = people_rows(tr, 2.5)
    assert pos.tolist() == [[1.5, 1.0]] and vel.tolist() == [[1.0, 0.0]] and rad.tolist() == [0.3]
    assert people_rows(Tracks.empty(), 0.0)[0].shape == (0, 2)


def _walk_at(robot, steps=60):
    """The iapf robot at (2, 3) bound for (8, 3) and a person walking straight at it from
    (4, 3) at 1 m/s; the tracks and the scans made by hand each step. The robot's least
    gap to the person and its commands."""
    c = make_controller("iapf", robot, 0.05)
    c.set_plan(np.array([[2.0, 3.0], [8.0, 3.0]]))
    pose, v = np.array([2.0, 3.0, 0.0]), Twist()
    person, pv = np.array([4.0, 3.0]), np.array([-1.0, 0.0])
    least, commands = math.inf, []
    for k in range(steps):
        t = k * 0.05
        scan = sense(ROOM.arrays, np.array([[*person, 0.3]]), pose, Laser(noise=0.0),
                     seed=0, step=k, time=t)  # fmt: skip
        tracks = Tracks(np.array([0]), person[None], pv[None], np.zeros((1, 4, 4)),
                        np.array([0.3]), t)  # fmt: skip
        cmd = c.compute_velocity_commands(pose, v, scan, tracks).twist
        commands.append(cmd)
        v = robot.limit(v, cmd, 0.05)
        pose = np.array(integrate(*pose, v.linear_x, v.linear_y, v.angular_z, 0.05))
        person = person + pv * 0.05
        least = min(least, math.hypot(*(pose[:2] - person)) - 0.6)
    return least, commands, pose


@pytest.mark.parametrize(
    "robot",
    [
        RobotModel(kind="holonomic"),
        RobotModel(v_min=-0.5),
        pytest.param(
            RobotModel(),
            marks=pytest.mark.xfail(
                strict=True,
                reason="known regression of the anticipation: a unicycle that cannot reverse, "
                "standing 1.4 m before a person who walks at it, turns away too late",
            ),
        ),
    ],
    ids=["holonomic", "unicycle-reversing", "unicycle"],
)
def test_iapf_gets_out_of_the_way_of_a_person_walking_at_it(robot):
    least, commands, pose = _walk_at(robot)
    assert least > 0.0  # never touched
    if robot.holonomic:
        assert max(abs(c.linear_y) for c in commands[:20]) > 0.5  # it steps aside
    if robot.v_min < 0:
        assert min(c.linear_x for c in commands[:20]) == -0.5  # it backs away
    # it does not stand in the way: it moves within the first second (the person walks
    # through where it stood, so a robot that stood would have been hit)
    assert max(math.hypot(c.linear_x, c.linear_y) for c in commands[:20]) >= 0.5


def test_apf_takes_khatibs_repulsion_from_the_predicted_points():
    # n = 0 and no tangent: eq. 2 without the goal factor, 8 (1/0.6 - 1) / 0.36 = 14.815,
    # straight back from the person however it walks; no eq. 3
    row = np.array([[0.0, 0.9, 0.9, 0.5, 0.3]])
    f = people_force(0.0, 0.0, 0.0, 2.0, 25.0, 8.0, 1.0, 0.0, 0.3, 1.0, row,
                     np.array([[1.0, 0.0]]), np.zeros(1), False)  # fmt: skip
    assert f == pytest.approx((0.0, -8 * (1 / 0.6 - 1) / 0.36))


def test_a_holonomic_iapf_robot_turns_to_face_where_it_goes():
    # bound for (2, 6) from (2, 3) facing +x: it moves along +y at once (holonomic) and
    # turns to face it, so that a 270-degree laser sees where it goes
    robot = RobotModel(kind="holonomic")
    c = make_controller("iapf", robot, 0.05, {"passage_horizon": 0.0})  # no wait at the start
    c.set_plan(np.array([[2.0, 3.0], [2.0, 6.0]]))
    pose, v = np.array([2.0, 3.0, 0.0]), Twist()
    for k in range(50):
        scan = sense(ROOM.arrays, np.empty((0, 3)), pose, Laser(noise=0.0), seed=0, step=k,
                     time=k * 0.05)  # fmt: skip
        cmd = c.compute_velocity_commands(pose, v, scan, Tracks.empty()).twist
        if k == 0:
            assert cmd.linear_y > 0.0 and cmd.angular_z > 0.0  # sideways and turning left
        v = robot.limit(v, cmd, 0.05)
        pose = np.array(integrate(*pose, v.linear_x, v.linear_y, v.angular_z, 0.05))
    assert pose[2] == pytest.approx(math.pi / 2, abs=0.2)  # facing +y (the wall at x = 0 pushes)
    assert pose[0] == pytest.approx(2.0, abs=0.2) and pose[1] > 4.5  # up, nearly straight
