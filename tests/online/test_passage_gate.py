"""Timing a passage (iapf.online.controllers.moving): the dash's predicted gap to tracked
obstacles, the gate that holds the robot at its refuge, and the iapf controller waiting at
its start for a sweeping cylinder to pass."""

import numpy as np
import pytest

from iapf.online.controllers.moving import PassageGate, dash_gap
from iapf.online.drive import drive
from iapf.online.pedestrians import Pedestrian
from iapf.online.robot import RobotModel
from iapf.online.scenarios import OnlineScenario
from iapf.world.shapes import ShapeWorld


def one(x, y, vx, vy, r=0.5, var=0.0):
    cov = np.diag([var, var, 0.0, 0.0])[None]
    return np.array([[x, y]]), np.array([[vx, vy]]), cov, np.array([r])


NONE = (np.empty((0, 2)), np.empty((0, 2)), np.empty((0, 4, 4)), np.empty(0))


def test_the_dash_meets_an_obstacle_coming_head_on_and_misses_one_it_outruns():
    # robot at 2 m/s from x=0, obstacle from x=5 at -1 m/s: centres meet at t=5/3 s
    # (between the 0.1 s instants: t=1.7 puts them 0.1 m apart, 0.1 - 0.5 - 0.3 = -0.7)
    assert dash_gap((0, 0), (1, 0), 2.0, 2.0, 10.0, 0.3, one(5, 0, -1, 0), 3.0) == pytest.approx(
        -0.7
    )
    # walking away at 2 m/s, as fast as the robot: the gap stays 5 - 0.8
    assert dash_gap((0, 0), (1, 0), 2.0, 2.0, 10.0, 0.3, one(5, 0, 2, 0), 3.0) == pytest.approx(4.2)
    # standing (v_max 0): the obstacle arrives at x=2 after 3 s: gap 2 - 0.8
    assert dash_gap((0, 0), (1, 0), 0.0, 0.0, 10.0, 0.3, one(5, 0, -1, 0), 3.0) == pytest.approx(
        1.2
    )
    assert dash_gap((0, 0), (1, 0), 0.0, 2.0, 10.0, 0.3, NONE, 3.0) == np.inf


def test_the_uncertainty_grows_the_obstacle():
    # a position variance of 0.04 m^2: sigma 0.2 m, two of them take 0.4 m of the gap
    gap = dash_gap((0, 0), (1, 0), 0.0, 0.0, 10.0, 0.3, one(3, 0, 0, 0, var=0.04), 1.0, 2.0)
    assert gap == pytest.approx(3 - 0.5 - 0.3 - 0.4)


BEAMS = np.linspace(-2.0, 2.0, 401)  # beam bearings, radians: 0.01 apart


def walls(shift: int = 0) -> np.ndarray:
    """A still room's ranges (3 to 5 m, in steps) seen from a robot turned by ``shift``
    beams."""
    return np.roll(np.where(np.arange(401) % 80 < 40, 3.0, 5.0), shift)


def test_the_gate_looks_while_something_moves_then_waits_while_the_way_is_swept():
    gate = PassageGate(RobotModel(v_max=2.0, a_max=20.0), 2.0, 0.1, 0.5, look=0.5)
    moving = walls().copy()

    def wait(people, now, ranges):
        return gate.wait((0.0, 0.0), 0.0, (1.0, 0.0), people, now, ranges, BEAMS)

    assert wait(NONE, 0.0, moving)  # the first scan: something within the dash (4 m)
    moving[190:200] = 2.0  # an obstacle comes in ahead, untracked yet: looking
    assert wait(NONE, 0.05, moving)
    moving[190:200] = 2.5
    assert wait(NONE, 0.45, moving)
    moving[190:200] = 3.0
    assert not wait(NONE, 0.5, moving)  # the look is over, nothing tracked: go
    crossing = one(2.0, -1.0, 0.0, 1.0)  # crosses the way 2 m ahead
    assert wait(crossing, 0.6, moving)
    assert gate.waited == 4
    coming = one(1.5, 0.0, -2.0, 0.0)  # comes at the robot: standing is no refuge
    assert not wait(coming, 0.7, moving)
    assert not gate.wait((0.6, 0.0), 0.0, (1.0, 0.0), crossing, now=0.8)  # left its refuge
    assert not wait(crossing, 0.9, moving)  # for good
    gate.reset()
    assert wait(crossing, 5.0, moving)  # a new run looks again


def test_in_a_still_world_the_gate_holds_one_scan_at_most():
    robot = RobotModel(v_max=2.0, a_max=20.0)
    gate = PassageGate(robot, 2.0, 0.1, 0.5, look=0.6, watch=2.0)
    still = walls()
    held = [gate.wait((0, 0), 0.0, (1, 0), NONE, 0.05 * k, still, BEAMS) for k in range(12)]
    assert held == [True] + [False] * 11  # the first scan cannot tell; the second can
    far = PassageGate(robot, 2.0, 0.1, 0.5, look=0.6, watch=2.0)  # nothing within the dash
    assert not any(
        far.wait((0, 0), 0.0, (1, 0), NONE, 0.05 * k, still + 10.0, BEAMS) for k in range(12)
    )


def test_a_robot_turning_in_place_in_a_still_world_is_not_held():
    gate = PassageGate(RobotModel(v_max=2.0, a_max=20.0), 2.0, 0.1, 0.5, look=0.6, watch=4.0)
    held = []
    for k in range(12):  # turning 0.1 rad a step: the room slides 10 beams down the scan
        yaw = 3.1 + 0.1 * k  # across the wrap at pi
        angles = BEAMS + ((yaw + np.pi) % (2 * np.pi) - np.pi)
        held.append(gate.wait((0, 0), 0.0, (1, 0), NONE, 0.05 * k, walls(-10 * k), BEAMS, angles))
    assert held == [True] + [False] * 11
    # beam by beam (no angles), the same turn looks like motion: held while looking
    blind = PassageGate(RobotModel(v_max=2.0, a_max=20.0), 2.0, 0.1, 0.5, look=0.6)
    held = [
        blind.wait((0, 0), 0.0, (1, 0), NONE, 0.05 * k, walls(-10 * k), BEAMS) for k in (0, 1, 2)
    ]
    assert held == [True, True, True]


def test_the_gate_holds_no_longer_than_its_patience():
    gate = PassageGate(RobotModel(v_max=2.0, a_max=20.0), 2.0, 0.1, 0.5, patience=8.0)
    crossing = one(2.0, -1.0, 0.0, 1.0)
    assert gate.wait((0.0, 0.0), 0.0, (1.0, 0.0), crossing, now=1.0)  # the first call
    assert gate.wait((0.0, 0.0), 0.0, (1.0, 0.0), crossing, now=8.95)
    assert not gate.wait((0.0, 0.0), 0.0, (1.0, 0.0), crossing, now=9.0)  # 8 s on: go


def test_an_off_gate_never_holds():
    gate = PassageGate(RobotModel(), 0.0, 0.1, 0.5, look=1.0)
    assert not gate.wait((0.0, 0.0), 0.0, (1.0, 0.0), one(1.0, 0.0, 0.0, 0.0), now=0.0)


def sweeper() -> OnlineScenario:
    """A 12 x 6 m room; a cylinder (radius 0.5 m) sweeps across the robot's way 2.5 m
    ahead of its start, from wall to wall and back every 6 s at 1.67 m/s."""
    keys = ((3.5, 0.6), (3.5, 5.4), (3.5, 0.6))
    cyl = Pedestrian("scripted", keys[0], waypoints=keys, times=(0.0, 3.0, 6.0), period=6.0,
                     radius=0.5)  # fmt: skip
    room = ShapeWorld((12.0, 6.0))
    return OnlineScenario("sweeper", room, room, (1.0, 3.0, 0.0), (10.0, 3.0), people=(cyl,),
                          robot=RobotModel(v_max=2.0, a_max=20.0), time_limit=30.0)  # fmt: skip


def test_the_iapf_robot_waits_at_its_start_for_the_sweep_to_pass():
    res = drive(sweeper(), "iapf", seed=0, goal_tolerance=1.0)  # DynaBARN's
    assert res.status.value == "reached"
    tr = res.trajectory
    moved = np.hypot(tr.pose[:, 0] - 1.0, tr.pose[:, 1] - 3.0) > 0.05
    left = float(tr.time[np.argmax(moved)])
    assert left >= 0.6  # it looked before it left
    # when it left, the cylinder was clear of the robot's line (y = 3) by more than the
    # two radii
    k = int(np.argmax(moved))
    assert abs(tr.people[k][0, 1] - 3.0) > 0.5 + 0.3


def test_without_the_gate_the_robot_leaves_at_once():
    res = drive(sweeper(), "iapf", seed=0, params={"passage_horizon": 0.0}, record=True)
    tr = res.trajectory
    moved = np.hypot(tr.pose[:, 0] - 1.0, tr.pose[:, 1] - 3.0) > 0.05
    assert float(tr.time[np.argmax(moved)]) < 0.2
