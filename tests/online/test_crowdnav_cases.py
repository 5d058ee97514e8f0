"""CrowdNav's crossing cases: the same draws as its code, and the protocol's properties."""

import math

import numpy as np
import pytest

from iapf.errors import ParameterError
from iapf.online.crowdnav import (
    CENTRE,
    CIRCLE_RADIUS,
    SQUARE_WIDTH,
    crossing_people,
    crossing_scenario,
    time_limit,
)

# CrowdNav's test case 0 (np.random.seed(1000)), printed by its own
# CrowdSim.generate_random_human_position on the robot at (0, -4) -> (0, 4)
CROWDNAV_CIRCLE_0 = [
    (-2.6625559084662678, -2.837985290326649),
    (-3.6025107218593906, 0.15897818498977118),
    (3.7670532713727254, 0.7451563030179347),
    (1.887199241037489, -3.1111986546762234),
    (-3.4340226851763447, 2.7512881890275414),
]
CROWDNAV_SQUARE_0 = [
    (-0.5750347156220287, 4.502828643490245, 2.410957007139991, 3.7247453518203533),
    (0.20354812384544563, -1.028055386542942, -1.1656609867418999, 3.417407242530616),
    (3.7123476679120433, -1.078458721911587, -0.9112825997619217, 2.4353941459214),
]


def test_circle_case_is_crowdnavs_own_to_the_bit():
    starts, goals = crossing_people("circle", 1000, 5)
    assert starts.tolist() == [list(p) for p in CROWDNAV_CIRCLE_0]
    assert goals.tolist() == [[-x, -y] for x, y in CROWDNAV_CIRCLE_0]


def test_square_case_is_crowdnavs_own_to_the_bit():
    starts, goals = crossing_people("square", 1000, 3)
    assert np.hstack([starts, goals]).tolist() == [list(r) for r in CROWDNAV_SQUARE_0]


def test_first_person_by_hand_from_the_three_draws():
    a, nx, ny = np.random.RandomState(1000).random_sample(3)
    angle = a * 2 * math.pi
    x = 4 * math.cos(angle) + (nx - 0.5)
    y = 4 * math.sin(angle) + (ny - 0.5)
    assert (round(x, 12), round(y, 12)) == (-2.662555908466, -2.837985290327)
    # square: the first draw > 0.5 puts the start on the left half, the goal on the right
    assert a > 0.5 and CROWDNAV_SQUARE_0[0][0] == -(nx * 10 * 0.5)
    assert CROWDNAV_SQUARE_0[0][1] == (ny - 0.5) * 10


@pytest.mark.parametrize("seed", range(1000, 1040))
def test_circle_properties(seed):
    starts, goals = crossing_people("circle", seed, 10)
    assert np.array_equal(goals, -starts)  # each goal is its start's mirror
    # the start is 4 (cos a, sin a) plus at most 0.5 m on each axis
    for x, y in starts:
        a = math.atan2(y, x)
        best = min(
            max(abs(x - CIRCLE_RADIUS * math.cos(b)), abs(y - CIRCLE_RADIUS * math.sin(b)))
            for b in np.linspace(a - 0.3, a + 0.3, 2001)
        )
        assert best <= 0.5 + 1e-3
        assert abs(math.hypot(x, y) - 4.0) <= math.sqrt(0.5) + 1e-9  # the noise's corner
    # 0.8 m (two radii and the discomfort distance) from the robot's start and goal and
    # from every other person's start and goal
    robot = np.array([[0.0, -4.0], [0.0, 4.0]])
    for i, p in enumerate(starts):
        others = np.vstack([robot, np.delete(starts, i, 0), np.delete(goals, i, 0)])
        assert np.min(np.linalg.norm(others - p, axis=1)) >= 0.8
        assert np.min(np.linalg.norm(others - goals[i], axis=1)) >= 0.8


@pytest.mark.parametrize("seed", range(1000, 1040))
def test_square_properties(seed):
    starts, goals = crossing_people("square", seed, 10)
    half = SQUARE_WIDTH / 2
    assert np.all(np.abs(starts) <= half) and np.all(np.abs(goals) <= half)
    assert np.all(np.sign(starts[:, 0]) == -np.sign(goals[:, 0]))  # across the y axis
    robot_start, robot_goal = np.array([0.0, -4.0]), np.array([0.0, 4.0])
    for i in range(len(starts)):
        s = np.vstack([robot_start, np.delete(starts, i, 0)])
        g = np.vstack([robot_goal, np.delete(goals, i, 0)])
        assert np.min(np.linalg.norm(s - starts[i], axis=1)) >= 0.8
        assert np.min(np.linalg.norm(g - goals[i], axis=1)) >= 0.8


def test_seeds_reproduce_and_differ():
    a, b = crossing_people("circle", 1007, 5), crossing_people("circle", 1007, 5)
    assert np.array_equal(a[0], b[0])
    assert not np.array_equal(a[0], crossing_people("circle", 1008, 5)[0])
    # the first people of a case do not depend on how many follow
    assert np.array_equal(crossing_people("circle", 1007, 3)[0], a[0][:3])


def test_bad_arguments_name_what_is_wrong():
    with pytest.raises(ParameterError, match=r"people must lie in \[1, 15\] for circle"):
        crossing_people("circle", 1000, 16)
    with pytest.raises(ParameterError, match="must be an integer, got 2.5"):
        crossing_people("circle", 1000, 2.5)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"crowdnav laser must be one of \('270', '360'\)"):
        crossing_scenario("circle", 1000, fov="180")


def test_scenario_is_the_protocol():
    sc = crossing_scenario("square", 1000, 3, robot="unicycle", fov="360")
    assert sc.start == (CENTRE[0], CENTRE[1] - 4.0, math.pi / 2)
    assert sc.goal == (CENTRE[0], CENTRE[1] + 4.0)
    assert (sc.robot.kind, sc.robot.radius, sc.robot.v_max) == ("unicycle", 0.3, 1.0)
    assert sc.laser.fov == 2 * math.pi
    assert [p.start for p in sc.people] == [
        (x + CENTRE[0], y + CENTRE[1]) for x, y, _, _ in CROWDNAV_SQUARE_0
    ]
    assert [p.waypoints for p in sc.people] == [
        ((gx + CENTRE[0], gy + CENTRE[1]),) for _, _, gx, gy in CROWDNAV_SQUARE_0
    ]
    assert {(p.kind, p.radius, p.speed, p.sees_robot) for p in sc.people} == {
        ("orca", 0.3, 1.0, False)
    }
    seen = crossing_scenario("square", 1000, 3, visible=True)
    assert {p.sees_robot for p in seen.people} == {True}
    assert not sc.truth.rectangles and sc.known == "map"


def test_time_limit_lets_the_goal_be_seen_at_24_s_and_not_after():
    # CrowdNav declares a timeout at the first step starting at t >= 24 s: the last goal
    # check of a 20 Hz loop is at the start of step 480, at 24.0 s
    steps = math.ceil(time_limit(20.0) * 20.0)
    assert steps == 481 and (steps - 1) / 20.0 == 24.0
    assert math.ceil(time_limit(4.0) * 4.0) - 1 == 96  # CrowdNav's own 0.25 s step
