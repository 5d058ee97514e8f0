"""The stepping loop: fixed steps, goal tolerance, collisions, trap detection, targets."""

from __future__ import annotations

import numpy as np
import pytest

import iapf
from iapf import APFConfig, IAPFConfig, Robot, Status
from iapf.simulate import run_field


def _open(size=(10.0, 10.0), rects=()):
    return iapf.ShapeWorld(size, rectangles=list(rects))


def test_free_floor_goes_straight_in_fixed_steps():
    w = _open()
    tr = run_field(w, np.array([1.0, 5.0]), np.array([4.0, 5.0]), Robot(step=0.5), APFConfig())
    assert tr.status is Status.REACHED
    # five steps of 0.5 m, then the tolerance disc (0.25 m) holds the goal on the sixth
    assert np.allclose(tr.path[:, 0], [1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0])
    assert np.allclose(tr.path[:, 1], 5.0)


def test_step_into_an_obstacle_is_a_collision_not_a_slide():
    # eta = 0: nothing repels, the robot walks into the box and the run says so
    w = _open(rects=[(5.0, 4.0, 6.0, 6.0)])
    tr = run_field(w, np.array([1.0, 5.0]), np.array([9.0, 5.0]), Robot(step=0.3),
                   APFConfig(eta=0.0))
    assert tr.status is Status.COLLIDED
    assert tr.path[-1][0] > 5.0 and tr.path[-2][0] < 5.0


def test_robot_radius_counts_in_collisions():
    w = _open(rects=[(5.0, 4.0, 6.0, 6.0)])
    tr = run_field(w, np.array([1.0, 5.0]), np.array([9.0, 5.0]), Robot(radius=0.5, step=0.3),
                   APFConfig(eta=0.0))
    assert tr.status is Status.COLLIDED
    assert tr.path[-2][0] < 4.5 <= tr.path[-1][0] + 1e-9


def test_trap_detected_every_t_steps_within_R():
    cfg = APFConfig()
    t, radius = cfg.trap_test(0.3)
    assert (t, radius) == (6, 0.6)
    res = iapf.plan(iapf.builtin("single-obstacle"), "apf")
    assert res.status is Status.TRAPPED
    (event,) = res.trap_events
    assert event.iteration % t == 0
    assert np.hypot(*(res.path[event.iteration] - res.path[event.iteration - t])) < radius


def test_trap_test_parameters_are_honoured():
    cfg = APFConfig(trap_interval=4, trap_radius=0.1)
    assert cfg.trap_test(0.3) == (4, 0.1)
    res = iapf.plan(iapf.builtin("single-obstacle"), "apf", trap_interval=4, trap_radius=0.1)
    assert res.trap_events[0].iteration % 4 == 0


def test_iteration_limit():
    res = iapf.plan(iapf.builtin("indoor"), "iapf", max_iterations=20)
    assert res.status is Status.ITERATION_LIMIT
    assert res.metrics.steps == 20


def test_targets_switch_in_order_and_end_at_goal():
    res = iapf.plan(iapf.builtin("u-trap"), "iapf")
    assert np.array_equal(res.targets[-1], np.array(iapf.builtin("u-trap").goal))
    assert res.metrics.targets_used == len(res.targets)
    spacing = np.hypot(*np.diff(np.vstack([res.path[0], res.targets]), axis=0).T)
    assert spacing.max() <= 3.0 + 1.5  # target_spacing, plus a centring move of at most rho0


def test_no_path_when_the_goal_is_walled_off():
    w = _open(rects=[(6.0, 0.0, 6.5, 10.0)])
    sc = iapf.Scenario("split", w, (2.0, 5.0), (8.0, 5.0))
    assert iapf.plan(sc, "iapf").status is Status.NO_PATH
    assert iapf.plan(sc, "astar").status is Status.NO_PATH


def test_invalid_start_and_goal_are_statuses():
    w = _open(rects=[(4.0, 4.0, 6.0, 6.0)])
    assert iapf.plan(iapf.Scenario("s", w, (5.0, 5.0), (8.0, 8.0)), "iapf").status \
        is Status.INVALID_START
    assert iapf.plan(iapf.Scenario("g", w, (1.0, 1.0), (5.0, 5.0)), "apf").status \
        is Status.INVALID_GOAL
    near = iapf.Scenario("r", w, (3.9, 5.0), (8.0, 8.0), robot=Robot(radius=0.2))
    assert iapf.plan(near, "iapf").status is Status.INVALID_START


def test_on_trap_mode_calls_astar_only_after_a_trap():
    sc = iapf.builtin("wall")
    res = iapf.plan(sc, "iapf", targets="on-trap")
    alone = iapf.plan(sc, "iapf", targets="none")
    n = min(len(res.path), len(alone.path))
    first = res.trap_events[0].iteration if res.trap_events else n
    assert np.array_equal(res.path[:first], alone.path[:first])


@pytest.mark.parametrize("name", ["u-trap", "indoor"])
def test_rho_g_to_target_turns_less_than_rho_g_to_goal(name):
    sc = iapf.builtin(name)
    to_target = iapf.plan(sc, "iapf")
    to_goal = iapf.plan(sc, "iapf", rho_g_reference="goal")
    assert to_target.status is Status.REACHED and to_goal.status is Status.REACHED
    assert to_target.metrics.smoothness_sum < 0.7 * to_goal.metrics.smoothness_sum


def test_settle_lateral_removes_zigzag_in_a_narrow_corridor():
    walls = [(6.0, 0.0, 14.0, 3.4), (6.0, 4.6, 14.0, 8.0)]
    sc = iapf.Scenario("c", iapf.ShapeWorld((20.0, 8.0), rectangles=walls), (2.0, 3.0), (18.0, 5.0))
    on, off = iapf.plan(sc, "iapf"), iapf.plan(sc, "iapf", settle_lateral=False)
    assert on.metrics.smoothness_sum < off.metrics.smoothness_sum


def test_same_input_gives_identical_runs():
    sc = iapf.builtin("indoor")
    a, b = iapf.plan(sc, "iapf"), iapf.plan(sc, "iapf")
    assert np.array_equal(a.path, b.path)
    assert a.metrics.path_length == b.metrics.path_length


def test_grid_world_planning():
    occ = np.zeros((40, 60), bool)
    occ[5:35, 28:32] = True  # a wall with gaps at top and bottom
    w = iapf.GridWorld(iapf.OccupancyGrid(occ, 0.25, (10.0, -3.0)))
    sc = iapf.Scenario("grid", w, (12.0, 2.0), (22.0, 2.0))
    res = iapf.plan(sc, "iapf")
    assert res.status is Status.REACHED
    assert res.metrics.min_clearance > 0
    assert iapf.plan(sc, "apf").status is not Status.REACHED


def test_config_type_must_match_method():
    with pytest.raises(iapf.ParameterError, match="takes a IAPFConfig"):
        iapf.plan(iapf.builtin("gnron"), "iapf", config=APFConfig())
    res = iapf.plan(iapf.builtin("gnron"), "iapf", config=IAPFConfig(eta=4.0))
    assert res.config.eta == 4.0
