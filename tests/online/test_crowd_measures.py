"""Crowd measures on hand-made trajectories: discomfort steps and the minimum separation."""

import math

import numpy as np

from iapf.online.crowd_measures import DISCOMFORT_DISTANCE, discomfort_steps
from iapf.online.messages import Twist
from iapf.online.pedestrians import Crowd, Pedestrian
from iapf.online.result import DriveTrajectory, measure
from iapf.online.robot import RobotModel
from iapf.online.sim import Truth, initial_state, step
from iapf.world.shapes import ShapeWorld


def test_discomfort_counts_the_steps_under_02_m_but_not_the_last():
    # six steps (the seventh row is the final state): 0.2 itself is not closer than 0.2
    clear = np.array([1.0, 0.2, 0.1999, 0.0, 0.5, 0.05, 0.05])
    assert discomfort_steps(clear) == 2
    assert discomfort_steps(clear, distance=0.6) == 4
    assert DISCOMFORT_DISTANCE == 0.2
    assert discomfort_steps(np.array([0.1])) == 0  # a drive of no step
    assert discomfort_steps(np.array([0.1, 0.1])) == 0  # one step, the one that ended it


def test_a_person_passing_a_standing_robot_makes_the_steps_it_expects():
    # a person (radius 0.3) walks at 1 m/s along y = 3.6 past a robot (radius 0.3) standing
    # at (3, 3): the edges are 0 m apart at the closest, and within 0.2 m while the centres'
    # x offset is under sqrt(0.8^2 - 0.6^2) = 0.529 m, 1.058 s of 2 s
    walker = Pedestrian("loop", (2.0, 3.6), waypoints=((4.0, 3.6),), speed=1.0, radius=0.3)
    truth = Truth(ShapeWorld((6.0, 6.0)), Crowd((walker,)), RobotModel(radius=0.3))
    s = initial_state(truth, (3.0, 3.0, 0.0))
    rows = []
    for _ in range(41):  # 40 steps of 0.05 s, and the state after the last
        after = step(truth, s, Twist(0.0, 0.0, 0.0))
        rows.append((s, after.clearance_moving))
        s = after
    clear = np.array([c for _, c in rows])
    assert not s.contact and math.isclose(clear.min(), 0.0, abs_tol=1e-9)
    # steps whose sweep comes within 0.2 m: x = 2 + t, so t in (0.471, 1.529): the steps
    # [0.45, 0.5] to [1.5, 1.55], 9 to 30
    assert discomfort_steps(clear) == 22
    t = np.array([r.time for r, _ in rows])
    z = np.zeros((len(rows), 3))
    pose = np.tile([3.0, 3.0, 0.0], (len(rows), 1))
    people = np.array([r.people_pos for r, _ in rows])
    tr = DriveTrajectory(
        t, pose, z, z, z[:, 0], z[:, 0], z[:, :2], people, people * 0, np.array([0.3]),
        np.full(len(rows), np.inf), clear,
    )  # fmt: skip
    m = measure(tr, t[-1], 0, 0.0)
    assert math.isclose(m.min_clearance_moving_m, 0.0, abs_tol=1e-9) and m.length_m == 0.0
