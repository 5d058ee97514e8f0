"""A robot that makes no progress ends at the first failure a replan cannot mend."""

import numpy as np

from iapf.online.belief import BeliefMap
from iapf.online.controllers import GoalChecker, ProgressChecker, make_controller
from iapf.online.messages import Scan, Twist
from iapf.online.navigator import Navigator, same_route
from iapf.online.planning import PlanningConfig
from iapf.online.result import DriveStatus
from iapf.online.robot import RobotModel


def test_the_same_route_is_the_old_polyline_within_the_tolerance():
    old = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    assert same_route(old, np.array([[0.5, 0.05], [2.0, 1.0], [1.95, 2.0]]), 0.1)
    assert not same_route(old, np.array([[0.5, 0.05], [1.0, 1.0], [2.0, 2.0]]), 0.1)
    assert same_route(old[:1], np.array([[0.05, 0.0]]), 0.1)  # a path of one point
    assert not same_route(old[:1], np.array([[0.2, 0.0]]), 0.1)


def test_a_robot_that_stands_still_is_stuck_at_its_first_progress_failure():
    nav = Navigator(
        BeliefMap((20, 40), 0.2, (0.0, 0.0)),
        make_controller("iapf", RobotModel(), 0.05, {"passage_horizon": 0.0}),  # no start wait
        (7.0, 2.0),
        0.3,
        PlanningConfig(),
        GoalChecker(),
        ProgressChecker(),
    )
    nothing = Scan(-1.0, 1.0, 1.0, 0.05, 8.0, np.full(3, np.inf))
    pose = np.array([1.0, 2.0, 0.0])
    end = None
    for k in range(400):  # the robot never moves: 10 s without progress, then the check
        _, end = nav.tick(pose, Twist(), nothing, k * 0.05)
        if end is not None:
            break
    kinds = [e.kind for e in nav.events]
    assert end is DriveStatus.STUCK and k == 202  # 10.05 s after the first check
    # the controller's trap reports replan every 3 s; the one answering the failure found
    # the same way again, and the run ends there
    assert kinds == ["plan", "replan", "replan", "replan", "progress_failure", "replan"]
    assert [e.reason for e in nav.events[-2:]] == ["", "no_progress"]
