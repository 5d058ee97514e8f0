"""The stepping loop: fixed steps, goal tolerance, collisions, trap detection, targets."""

from __future__ import annotations

import numpy as np
import pytest

import iapf
import iapf.field.chain
from iapf import APFConfig, IAPFConfig, Robot, Status
from iapf.field.simulate import run_field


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
    tr = run_field(
        w, np.array([1.0, 5.0]), np.array([9.0, 5.0]), Robot(step=0.3), APFConfig(eta=0.0)
    )
    assert tr.status is Status.COLLIDED
    assert tr.path[-1][0] > 5.0 and tr.path[-2][0] < 5.0


def test_robot_radius_counts_in_collisions():
    w = _open(rects=[(5.0, 4.0, 6.0, 6.0)])
    tr = run_field(
        w,
        np.array([1.0, 5.0]),
        np.array([9.0, 5.0]),
        Robot(radius=0.5, step=0.3),
        APFConfig(eta=0.0),
    )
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


def test_targets_are_passed_in_order_along_a_clear_chain_ending_at_the_goal():
    sc = iapf.builtin("u-trap")
    res = iapf.plan(sc, "iapf")
    assert np.array_equal(res.targets[-1], np.array(sc.goal))
    assert res.metrics.targets_used == len(res.targets) == 3
    chain = np.vstack([res.path[0], res.targets])
    # the chain keeps the clearance margin (0.2 m) that its A* route kept
    for a, b in zip(chain[:-1], chain[1:], strict=True):
        assert sc.world.segment_clearance(a, b) >= 0.2
    assert np.all(np.diff(res.target_index) >= 0)  # targets in order, none revisited
    # every step was attracted to a point on the chain, lookahead (0.3 m) ahead of the robot
    cum = iapf.field.chain.chain_lengths(chain)
    on_chain = [
        min(
            np.hypot(*(p - iapf.field.chain.chain_point(chain, cum, s)[:2]))
            for s in np.linspace(0, cum[-1], 4000)
        )
        for p in res.attraction
    ]
    assert max(on_chain) < 0.01
    ahead = np.hypot(*(res.attraction - res.path[:-1]).T)
    assert np.all(ahead[:-3] == pytest.approx(0.3, abs=1e-9))


def test_no_path_when_the_goal_is_walled_off():
    w = _open(rects=[(6.0, 0.0, 6.5, 10.0)])
    sc = iapf.Scenario("split", w, (2.0, 5.0), (8.0, 5.0))
    assert iapf.plan(sc, "iapf").status is Status.NO_PATH
    assert iapf.plan(sc, "astar").status is Status.NO_PATH


def test_invalid_start_and_goal_are_statuses():
    w = _open(rects=[(4.0, 4.0, 6.0, 6.0)])
    assert (
        iapf.plan(iapf.Scenario("s", w, (5.0, 5.0), (8.0, 8.0)), "iapf").status
        is Status.INVALID_START
    )
    assert (
        iapf.plan(iapf.Scenario("g", w, (1.0, 1.0), (5.0, 5.0)), "apf").status
        is Status.INVALID_GOAL
    )
    near = iapf.Scenario("r", w, (3.9, 5.0), (8.0, 8.0), robot=Robot(radius=0.2))
    assert iapf.plan(near, "iapf").status is Status.INVALID_START


def test_on_trap_mode_calls_astar_only_after_a_trap():
    sc = iapf.builtin("wall")
    res = iapf.plan(sc, "iapf", targets="on-trap")
    alone = iapf.plan(sc, "iapf", targets="none")
    # both runs meet the wall's trap at the same step (issue 12: once neither did, and the
    # test compared two identical paths); only then does on-trap ask A* for targets
    assert alone.status is Status.TRAPPED and res.status is Status.REACHED
    first = res.trap_events[0].iteration
    assert first == alone.trap_events[0].iteration
    assert np.array_equal(res.path[: first + 1], alone.path[: first + 1])
    assert len(res.path) > first + 1 and len(res.targets) > 0 and len(alone.targets) == 0


def test_rho_g_to_target_turns_less_than_rho_g_to_goal():
    sc = iapf.builtin("indoor")
    to_target = iapf.plan(sc, "iapf")
    to_goal = iapf.plan(sc, "iapf", rho_g_reference="goal")
    assert to_target.status is Status.REACHED and to_goal.status is Status.REACHED
    assert to_target.metrics.smoothness_sum < 0.3 * to_goal.metrics.smoothness_sum


def test_rho_g_reference_does_not_matter_beyond_rho0():
    # the U's chain keeps 1.5 m (rho0) from every obstacle: no repulsion, the same run
    sc = iapf.builtin("u-trap")
    to_target = iapf.plan(sc, "iapf")
    to_goal = iapf.plan(sc, "iapf", rho_g_reference="goal")
    assert to_target.metrics.min_clearance > to_target.config.rho0
    assert np.array_equal(to_target.path, to_goal.path)


def test_settle_lateral_removes_zigzag_in_a_narrow_corridor():
    # whole 0.3 m steps (no sub-steps) towards a point 3 m ahead: the field across the
    # corridor is stiff, and a fixed step jumps past the line where its sideways part is 0
    walls = [(6.0, 0.0, 14.0, 3.4), (6.0, 4.6, 14.0, 8.0)]
    sc = iapf.Scenario("c", iapf.ShapeWorld((20.0, 8.0), rectangles=walls), (2.0, 3.0), (18.0, 5.0))
    coarse = {"substep": 0.3, "lookahead": 2.0}
    on = iapf.plan(sc, "iapf", **coarse)
    off = iapf.plan(sc, "iapf", settle_lateral=False, **coarse)
    assert on.status is off.status is Status.REACHED
    assert off.metrics.smoothness_sum > 10 * on.metrics.smoothness_sum


def test_substeps_make_the_path_independent_of_the_step():
    # a 0.3 m step is six sub-steps of 0.05 m: its points lie on the 0.05 m step's path
    sc = iapf.builtin("u-trap")
    coarse = iapf.plan(sc, "iapf")
    fine = iapf.plan(
        iapf.Scenario("u", sc.world, sc.start, sc.goal, robot=Robot(step=0.05)),
        "iapf",
        max_iterations=3000,
    )
    assert coarse.status is fine.status is Status.REACHED
    gaps = [np.hypot(*(fine.path - p).T).min() for p in coarse.path]
    assert max(gaps) < 0.02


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
