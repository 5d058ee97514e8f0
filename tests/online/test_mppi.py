"""The ``mppi`` controller: its kernels against hand-computed values, then closed loop."""

import math

import numpy as np
import pytest

from iapf.errors import ParameterError
from iapf.online.controllers import make_controller
from iapf.online.controllers import mppi_kernels as k
from iapf.online.controllers.mppi import MPPIParams
from iapf.online.controllers.points import distance_grid
from iapf.online.drive import drive
from iapf.online.laser import Laser, sense
from iapf.online.messages import ControllerProblem, Tracks, Twist
from iapf.online.robot import RobotModel, integrate
from iapf.online.scenarios import OnlineScenario
from iapf.world.shapes import ShapeWorld

ROOM = ShapeWorld((8.0, 5.0))


def _scan(world, pose):
    pose = np.asarray(pose, float)
    return sense(world.arrays, np.empty((0, 3)), pose, Laser(noise=0.0), seed=0, step=0, time=0.0)


def _roll(pose, speed, sequence, holonomic, dt=0.1):
    seq = np.array(sequence, float)
    n = len(seq)
    out = [np.empty((1, n, 3)) for _ in range(3)]
    lengths = np.empty(1)
    k.rollout(
        np.array(pose, float), np.array(speed, float), np.zeros((1, n, 3)), seq, dt,
        np.array([1.5, 3.0]), holonomic, *out, lengths,
    )  # fmt: skip
    return out[1][0], out[2][0], lengths[0]


def test_unicycle_rollout_against_hand_computed_poses():
    # step 0 at the present speed; then each control within 0.15 m/s and 0.3 rad/s a step,
    # each pose moved along the heading of the step before
    v, xyt, length = _roll((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), [(1.0, 0.0, 1.0)] * 3, False)
    assert v[:, 2] == pytest.approx([0.0, 0.3, 0.6], abs=1e-15)
    assert v[:, 0].tolist() == [1.0, 1.0, 1.0]
    assert xyt[:2].ravel() == pytest.approx([0.1, 0.0, 0.0, 0.2, 0.0, 0.03], abs=1e-15)
    assert xyt[2] == pytest.approx([0.2 + 0.1 * math.cos(0.03), 0.1 * math.sin(0.03), 0.09], 1e-12)
    assert length == pytest.approx(0.2, abs=1e-15)  # from the first point to the last


def test_holonomic_rollout_limits_the_change_of_velocity_in_norm():
    v, xyt, _ = _roll((0.0, 0.0, math.pi / 2), (0.0, 0.0, 0.0), [(1.0, 1.0, 0.0)] * 3, True)
    a = 0.15 / math.sqrt(2.0)  # a_max dt along the diagonal
    assert v[:, :2] == pytest.approx(np.array([[0.0, 0.0], [a, a], [2 * a, 2 * a]]), abs=1e-15)
    # facing +y: forward is +y, left is -x
    assert xyt[2, :2] == pytest.approx([-0.3 * a, 0.3 * a], abs=1e-15)


def test_integrate_sequence_drives_the_sequence_as_it_is():
    out = k.integrate_sequence(np.zeros(3), np.array([[1.0, 0.0, 1.0], [1.0, 0.0, 1.0]]), 0.1)
    assert out[0].tolist() == [0.1, 0.0, 0.1]
    assert out[1] == pytest.approx([0.1 + 0.1 * math.cos(0.1), 0.1 * math.sin(0.1), 0.2], 1e-12)


def test_constraint_and_prefer_forward_critics():
    v = np.zeros((2, 3, 3))
    v[0, :, 0] = [1.2, 0.5, -0.1]
    costs = np.zeros(2)
    k.constraint_critic(v, 0.05, 1.0, 0.0, False, 4.0, 1, costs)
    assert costs.tolist() == pytest.approx([4.0 * 0.3 * 0.05, 0.0])  # 0.2 over, 0.1 under
    holo = np.zeros((1, 2, 3))
    holo[0, :, :2] = [[0.8, 0.6], [1.2, 0.5]]  # speeds 1.0 and 1.3
    costs = np.zeros(1)
    k.constraint_critic(holo, 0.05, 1.0, -1.0, True, 4.0, 1, costs)
    assert costs[0] == pytest.approx(4.0 * 0.3 * 0.05)
    k.constraint_critic(holo, 0.05, 1.0, -1.0, True, 4.0, 2, costs)  # power: (w c)^2
    assert costs[0] == pytest.approx(0.06 + 0.06**2)
    costs = np.zeros(2)
    k.prefer_forward_critic(v, 0.05, 5.0, 1, costs)
    assert costs.tolist() == pytest.approx([5.0 * 0.1 * 0.05, 0.0])


def test_inflation_cost_is_nav2s_inflation_layer():
    assert k.inflation_cost(0.3, 0.3, 0.7, 3.0) == 253.0
    assert k.inflation_cost(0.5, 0.3, 0.7, 3.0) == math.floor(252 * math.exp(-0.6)) == 138
    assert k.inflation_cost(0.7, 0.3, 0.7, 3.0) == 0.0  # the grid's cap: nothing nearer


def test_cost_critic_prices_the_costmap_and_rejects_collisions():
    grid = distance_grid(np.array([[1.0, 0.0]]), 0.0, 0.0, 2.0, 0.7)
    xyt = np.zeros((2, 3, 3))
    xyt[0, :, :2] = [[0.5, 0.0], [0.0, 0.0], [0.2, 0.0]]  # 0.5, 1.0, 0.8 from the hit
    xyt[1, :, :2] = [[0.0, 0.0], [0.8, 0.0], [0.5, 0.0]]  # 0.2: within the radius
    costs, hit = np.zeros(2), np.zeros(2, dtype=bool)
    args = (grid, 0.3, 0.7, 3.0, 1, False, 3.81, 1, 300.0, 253.0, 1e6, costs, hit)
    assert not k.cost_critic(xyt, *args)
    w = 3.81 / 254 / 3
    assert costs.tolist() == pytest.approx([138 * w, 1e6 * w]) and hit.tolist() == [False, True]
    costs[:] = 0.0
    assert k.cost_critic(xyt[1:], *args[:-2], costs[1:], hit[1:])  # all collide: fail
    near = (grid, 0.3, 0.7, 3.0, 1, True, 3.81, 1, 300.0, 253.0, 1e6, costs, hit)
    costs[:] = 0.0
    k.cost_critic(xyt[:1], *near[:-2], costs[:1], hit[:1])
    assert costs[0] == 0.0  # near the goal: no preference for distance


def test_goal_critics():
    xyt = np.zeros((1, 2, 3))
    xyt[0] = [[0.0, 0.0, 0.0], [1.0, 0.0, math.pi / 2]]
    costs = np.zeros(1)
    k.goal_critic(xyt, 1.0, 0.0, 5.0, 1, costs)
    assert costs[0] == pytest.approx(5.0 * 0.5)
    costs[:] = 0.0
    k.goal_angle_critic(xyt, math.pi / 2, 3.0, 1, costs)
    assert costs[0] == pytest.approx(3.0 * math.pi / 4)


def test_path_follow_aims_past_the_furthest_point_reached_at_a_valid_one():
    path = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    xyt = np.zeros((1, 2, 3))
    xyt[0, 1, :2] = [1.0, 1.0]
    costs = np.zeros(1)
    k.path_follow_critic(xyt, path, np.ones(4, bool), 0, 1, 5.0, 1, costs)
    assert costs[0] == pytest.approx(5.0)  # to (1, 0)
    costs[:] = 0.0
    k.path_follow_critic(xyt, path, np.array([True, False, True, True]), 0, 1, 5.0, 1, costs)
    assert costs[0] == pytest.approx(5.0 * math.sqrt(2.0))  # (1, 0) blocked: on to (2, 0)


def test_furthest_reached_is_bounded_by_the_trajectory_length():
    path = np.column_stack([np.linspace(0.0, 1.0, 11), np.zeros(11)])
    along = np.linspace(0.0, 1.0, 11)
    xyt = np.zeros((2, 2, 3))
    xyt[0, :, :2] = [[0.0, 0.0], [0.9, 0.0]]  # ends by point 9 but is 0.3 m long
    xyt[1, :, :2] = [[0.0, 0.0], [0.25, 0.1]]
    assert k.furthest_reached(xyt, np.array([0.3, 0.27]), path, along) == 3


def test_path_align_critic():
    path = np.column_stack([np.arange(11) * 0.1, np.zeros(11)])
    along = np.concatenate([[0.0], np.cumsum(np.full(10, 0.1))])
    xyt = np.zeros((1, 3, 3))
    xyt[0, :, :2] = [[0.0, 0.2], [0.1, 0.2], [0.2, 0.2]]
    costs = np.zeros(1)
    valid = np.ones(11, bool)
    assert k.path_align_critic(xyt, path, along, valid, 10, 5, 0.05, 1, 14.0, 1, costs)
    assert costs[0] == pytest.approx(14.0 * 0.2)  # 0.2 m off at each point after the first
    costs[:] = 0.0
    assert not k.path_align_critic(xyt, path, along, valid, 3, 5, 0.05, 1, 14.0, 1, costs)
    valid[[2, 4, 6]] = False  # 3 of 10 blocked (a person on the path): the critic stands down
    assert not k.path_align_critic(xyt, path, along, valid, 10, 5, 0.05, 1, 14.0, 1, costs)
    assert costs[0] == 0.0


def test_path_angle_critic_only_when_the_path_turns_away():
    xyt = np.zeros((1, 2, 3))
    costs = np.zeros(1)
    side = np.array([[0.0, 0.0], [0.0, 1.0]])
    assert k.path_angle_critic(xyt, np.zeros(3), side, 0, 1, 1.0, 2.0, 1, costs)
    assert costs[0] == pytest.approx(2.0 * math.pi / 2)
    ahead = np.array([[0.0, 0.0], [1.0, 0.1]])
    assert not k.path_angle_critic(xyt, np.zeros(3), ahead, 0, 1, 1.0, 2.0, 1, costs)


def test_people_critic_prices_predicted_overlap_and_nearness():
    xyt = np.zeros((1, 2, 3))
    xyt[0, 1, :2] = [0.5, 0.0]
    people = np.array([[[1.0, 0.0]], [[1.0, 0.0]]])  # one person standing at (1, 0)
    reach = np.full((2, 1), 0.6)  # robot 0.3 + person 0.3
    costs = np.zeros(1)
    k.people_critic(xyt, people, reach, 1, 0.7, 3.0, 300.0, 3.81, 1, costs)
    # 0.4 m gap at the first point, overlap at the second
    assert costs[0] == pytest.approx((252 * math.exp(-1.2) + 300.0) * 3.81 / 254 / 2)
    costs[:] = 0.0
    k.people_critic(xyt, np.zeros((2, 0, 2)), np.zeros((2, 0)), 1, 0.7, 3.0, 300.0, 3.81, 1, costs)
    assert costs[0] == 0.0


def test_softmax_update_on_a_hand_made_cost_vector():
    controls = np.zeros((2, 1, 3))
    controls[:, 0, 0] = [1.0, 3.0]
    costs = np.array([0.0, 0.3 * math.log(3.0)])
    std = np.array([0.2, 0.0, 0.0])
    out = k.softmax_update(costs, controls, np.zeros((1, 3)), std, 0.015, 0.3, False)
    assert out[0].tolist() == pytest.approx([0.75 * 1.0 + 0.25 * 3.0, 0.0, 0.0])
    # the control cost gamma / std^2 (u_b - u) u: 0.375 * 2 * 1 for the second sample
    costs = np.zeros(2)
    out = k.softmax_update(costs, controls, np.array([[1.0, 0.0, 0.0]]), std, 0.015, 0.3, False)
    assert costs.tolist() == pytest.approx([0.0, 0.75])
    w = math.exp(-0.75 / 0.3)
    assert out[0, 0] == pytest.approx((1.0 + 3.0 * w) / (1.0 + w))


def test_savitzky_golay_keeps_a_ramp_and_takes_the_command_into_its_history():
    seq = np.zeros((22, 3))
    seq[:, 0] = np.arange(22.0)
    history = np.zeros((4, 3))
    history[:, 0] = [-4.0, -3.0, -2.0, -1.0]
    k.savitzky_golay(seq, history, 2, 1)
    assert seq[:17, 0] == pytest.approx(np.arange(17.0), abs=1e-12)  # a quadratic fit of a line
    assert seq[21, 0] == 21.0 and seq[17, 0] < 17.0  # the last kept; the end repeats it
    assert history[:, 0].tolist() == pytest.approx([-3.0, -2.0, -1.0, 1.0])
    short = np.ones((20, 3))
    k.savitzky_golay(short, np.zeros((4, 3)), 2, 1)
    assert short.tolist() == np.ones((20, 3)).tolist()  # under 21 points: left as it is


def test_constrain_sequence_to_the_robot_limits():
    seq = np.tile([2.0, 0.0, 5.0], (4, 1))
    limits = np.array([1.0, 0.0, 2.0, 1.5, 3.0])
    k.constrain_sequence(seq, np.zeros(3), limits, 0.05, 0.05, False, True)
    assert seq[:, 0] == pytest.approx([0.0, 0.075, 0.15, 0.225])
    assert seq[:, 2] == pytest.approx([0.0, 0.15, 0.3, 0.45])
    holo = np.tile([3.0, 4.0, 0.0], (2, 1))
    k.constrain_sequence(holo, np.array([0.6, 0.8, 0.0]), limits, 0.05, 0.05, True, False)
    assert holo[:, :2] == pytest.approx(np.array([[0.6, 0.8], [0.6, 0.8]]))  # at top speed already


def test_mppi_reaches_a_goal_in_an_empty_room():
    sc = OnlineScenario("room", ROOM, ROOM, (1.0, 1.0, 0.0), (6.5, 3.5), laser=Laser(beams=360))
    res = drive(sc, "mppi", time_limit=20.0)
    assert res.status.value == "reached", res.status
    assert res.measures.min_clearance_static_m > 0.5


def test_mppi_stops_before_a_wall_across_its_plan():
    wall = ShapeWorld((8.0, 5.0), rectangles=[(3.0, 0.0, 3.5, 5.0)])
    robot = RobotModel()
    c = make_controller("mppi", robot, 0.05)
    p, v = np.array([1.0, 2.5, 0.0]), Twist()
    c.set_plan(np.array([[1.0, 2.5], [7.0, 2.5]]))  # straight through the wall
    problems = set()
    for _ in range(200):
        cmd = c.compute_velocity_commands(p, v, _scan(wall, p))
        problems.add(cmd.problem)
        v = robot.limit(v, cmd.twist, 0.05)
        p = np.array(integrate(*p, v.linear_x, v.linear_y, v.angular_z, 0.05))
        assert p[0] < 3.0 - robot.radius, p  # never touches it
    assert abs(v.linear_x) < 0.02 and p[0] > 2.0  # came on, then stopped in front of it
    assert problems <= {None, ControllerProblem.BLOCKED}


def test_mppi_steers_clear_of_a_person_predicted_to_cross():
    robot = RobotModel()
    plan = np.array([[1.0, 2.5], [7.0, 2.5]])
    pose = np.array([2.0, 2.5, 0.0])
    # someone 1.5 m ahead walking across the robot's way towards it
    tracks = Tracks(
        np.array([1]), np.array([[3.5, 1.5]]), np.array([[0.0, 1.0]]), np.zeros((1, 4, 4)),
        np.array([0.3]),
    )  # fmt: skip
    free, blocked = make_controller("mppi", robot, 0.05), make_controller("mppi", robot, 0.05)
    free.set_plan(plan)
    blocked.set_plan(plan)
    s = _scan(ROOM, pose)
    for _ in range(10):
        a = free.compute_velocity_commands(pose, Twist(0.8, 0.0, 0.0), s)
        b = blocked.compute_velocity_commands(pose, Twist(0.8, 0.0, 0.0), s, tracks)
    assert a.twist.linear_x > 0.6 and b.twist.linear_x < a.twist.linear_x - 0.1


def test_mppi_is_deterministic_given_its_seed_and_reset_restarts_it():
    robot, pose, plan = RobotModel(), np.array([1.0, 2.5, 0.0]), np.array([[1.0, 2.5], [7.0, 2.5]])
    s = _scan(ROOM, pose)

    def commands(c):
        c.set_plan(plan)
        return [c.compute_velocity_commands(pose, Twist(), s).twist for _ in range(3)]

    c = make_controller("mppi", robot, 0.05, {"seed": 3})
    first = commands(c)
    assert commands(make_controller("mppi", robot, 0.05, {"seed": 3})) == first
    c.reset()
    assert commands(c) == first
    assert commands(make_controller("mppi", robot, 0.05, {"seed": 4})) != first


def test_mppi_parameters():
    with pytest.raises(ParameterError, match=r"mppi.model_dt must be >= the control period"):
        make_controller("mppi", RobotModel(), 0.1)
    with pytest.raises(ParameterError, match=r"mppi.batch_size \* mppi.time_steps must be <="):
        MPPIParams(batch_size=20_000, time_steps=400)
    with pytest.raises(ParameterError, match="mppi.sgf_order must lie in"):
        MPPIParams(sgf_order=3)
    assert make_controller("mppi", RobotModel(), 0.025).params.model_dt == 0.05  # no shift
