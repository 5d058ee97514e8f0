"""The paper's claims on the five problem cases and the indoor map (SPEC §2), measured."""

from __future__ import annotations

import numpy as np
import pytest

import iapf
from iapf import Status

CASES = ("gnron", "single-obstacle", "wall", "u-trap", "corridor", "indoor")


@pytest.fixture(scope="module")
def runs() -> dict[tuple[str, str], iapf.PlanResult]:
    return {(n, m): iapf.plan(iapf.builtin(n), m) for n in CASES for m in ("apf", "iapf")}


@pytest.mark.parametrize("name", CASES)
def test_classic_apf_fails(runs, name):
    res = runs[(name, "apf")]
    assert res.status in (Status.TRAPPED, Status.COLLIDED, Status.ITERATION_LIMIT)
    assert not res


@pytest.mark.parametrize("name", CASES)
def test_iapf_reaches_goal_without_collision(runs, name):
    res = runs[(name, "iapf")]
    sc = iapf.builtin(name)
    assert res.status is Status.REACHED
    assert np.array_equal(res.path[-1], np.array(sc.goal))
    assert res.metrics.min_clearance > 0.0
    # an exact re-check of every segment, independent of the stepping loop
    for a, b in zip(res.path[:-1], res.path[1:], strict=True):
        assert sc.world.segment_clearance(a, b) > sc.robot.radius


def test_classic_stops_short_of_a_goal_near_an_obstacle(runs):
    res = runs[("gnron", "apf")]
    goal = np.array(iapf.builtin("gnron").goal)
    gaps = np.hypot(*(res.path - goal).T)
    assert res.status is Status.TRAPPED
    # held off by the repulsion: it oscillates in front of the goal, never within 0.15 m
    assert gaps.min() > res.config.tolerance(0.3) + 0.04
    assert gaps[-6:].max() < 0.6
    assert res.metrics.smoothness_max == pytest.approx(np.pi)  # back and forth


def test_indoor_map_within_130_iterations_with_paper_gains(runs):
    res = runs[("indoor", "iapf")]
    cfg = res.config
    assert (cfg.xi, cfg.eta, cfg.n, cfg.max_iterations) == (25.0, 8.0, 2.0, 130)
    assert res.status is Status.REACHED
    assert res.metrics.steps <= 130


def test_indoor_classic_zigzags_in_the_corridor_then_is_trapped_by_the_u(runs):
    apf, imp = runs[("indoor", "apf")], runs[("indoor", "iapf")]
    in_corridor = lambda p: p[(p[:, 1] > 27.0) & (p[:, 0] > 2.5) & (p[:, 0] < 9.0)]  # noqa: E731
    assert iapf.metrics.jitter(in_corridor(apf.path)) >= 10
    assert iapf.metrics.jitter(in_corridor(imp.path)) == 0
    assert apf.status is Status.TRAPPED
    x, y = apf.trap_events[0].xy
    assert 16.6 < x < 22.4 and 9.6 < y < 14.0  # inside the U


def _corridor(width: float, start, goal) -> iapf.Scenario:
    lo, hi = 4.0 - width / 2, 4.0 + width / 2
    world = iapf.ShapeWorld((20.0, 8.0), rectangles=[(6.0, 0.0, 14.0, lo), (6.0, hi, 14.0, 8.0)])
    return iapf.Scenario("corridor", world, start, goal)


def _inside(path, x0=6.5, x1=13.5):
    return path[(path[:, 0] > x0) & (path[:, 0] < x1)]


def test_narrow_corridor_classic_trapped_at_entrance_iapf_straight(runs):
    apf, imp = runs[("corridor", "apf")], runs[("corridor", "iapf")]
    assert apf.status is Status.TRAPPED and apf.path[-1][0] < 6.0  # before the entrance
    inside = _inside(imp.path, 6.5, 12.5)
    assert len(inside) >= 20
    # one straight line through the corridor: no turn above 0.1 deg, no wiggle
    assert np.degrees(np.abs(iapf.metrics.heading_changes(inside)).max()) < 0.1
    assert iapf.metrics.jitter(inside) == 0
    assert imp.metrics.min_clearance > 0.3


def test_narrow_corridor_off_axis_classic_zigzags_iapf_does_not():
    sc = _corridor(1.2, (2.0, 3.0), (18.0, 5.0))
    apf, imp = iapf.plan(sc, "apf"), iapf.plan(sc, "iapf")
    assert apf.status is Status.REACHED and imp.status is Status.REACHED
    assert apf.metrics.smoothness_sum > 3 * imp.metrics.smoothness_sum
    assert apf.metrics.jitter >= 4 and apf.metrics.min_clearance < 0.2  # zig-zags into it
    assert iapf.metrics.jitter(_inside(imp.path)) == 0
    assert np.degrees(np.abs(iapf.metrics.heading_changes(_inside(imp.path))).max()) < 0.1
    assert imp.metrics.min_clearance > apf.metrics.min_clearance


# The corridors of docs/notes/results.md: 8 m long, rho0 = 1.5 m, on and off the axis.
CORRIDORS = [
    (w, ends)
    for w in (1.2, 2.0, 2.6, 3.2, 4.0)
    for ends in (((2.0, 4.0), (18.0, 4.0)), ((2.0, 3.0), (18.0, 5.0)))
]


@pytest.mark.parametrize("width,ends", CORRIDORS)
def test_corridor_iapf_turns_no_more_than_classic_nor_astar(width, ends):
    sc = _corridor(width, *ends)
    apf, imp = iapf.plan(sc, "apf"), iapf.plan(sc, "iapf")
    assert apf.status is Status.REACHED and imp.status is Status.REACHED
    reference = iapf.metrics.smoothness(imp.reference_path)[0]
    # within the turn that counts as straight (0.06 deg), where both walk straight
    eps = iapf.metrics.HEADING_EPS
    assert imp.metrics.smoothness_sum <= apf.metrics.smoothness_sum + eps
    assert imp.metrics.smoothness_sum <= reference + eps
    assert imp.metrics.jitter <= iapf.metrics.jitter(imp.reference_path)


@pytest.mark.parametrize("name", [c for c in CASES if c != "gnron"])
def test_iapf_turns_less_than_the_astar_path_it_follows(runs, name):
    imp = runs[(name, "iapf")]
    ref_turn, _ = iapf.metrics.smoothness(imp.reference_path)
    assert imp.metrics.smoothness_sum <= ref_turn + 1e-6
    assert imp.metrics.jitter <= iapf.metrics.jitter(imp.reference_path)


def test_gnron_turns_only_where_the_obstacle_ahead_turns_it(runs):
    # the A* path is the straight line to the goal; the obstacle just beyond the goal lies
    # dead ahead, and its redirected repulsion (the tangent, eq. 2) bends the last metre
    imp = runs[("gnron", "iapf")]
    assert iapf.metrics.smoothness(imp.reference_path)[0] == 0.0
    bends = np.abs(iapf.metrics.heading_changes(imp.path))
    assert imp.metrics.jitter <= 1 and imp.metrics.smoothness_sum < 0.5
    assert np.all(bends[imp.path[1:-1, 0] < 8.5] < 1e-3)  # straight until 1.5 m (rho0) before


@pytest.mark.parametrize("name", ["single-obstacle", "wall", "u-trap", "indoor"])
def test_smoothness_does_not_grow_as_the_step_shrinks(name):
    sc = iapf.builtin(name)
    turns = []
    for step in (0.3, 0.1, 0.05):
        robot = iapf.Robot(radius=sc.robot.radius, step=step)
        res = iapf.plan(
            iapf.Scenario(name, sc.world, sc.start, sc.goal, robot=robot),
            "iapf",
            max_iterations=int(round(60 / step)),
        )
        assert res.status is Status.REACHED
        turns.append(res.metrics.smoothness_sum)
    assert max(turns[1:]) <= turns[0] * 1.05 + 0.05


# What the improved repulsion alone (no A* targets, rho_g to the goal) does and does not
# solve, with the robot's steps guarded (the default) and with fixed steps as the paper has them.
ALONE = {
    "gnron": (Status.REACHED, Status.REACHED),
    "single-obstacle": (Status.REACHED, Status.REACHED),
    "corridor": (Status.REACHED, Status.REACHED),
    "wall": (Status.TRAPPED, Status.COLLIDED),
    "u-trap": (Status.TRAPPED, Status.TRAPPED),
    "indoor": (Status.TRAPPED, Status.TRAPPED),
}


@pytest.mark.parametrize("name", CASES)
def test_improved_repulsion_alone(name):
    guarded = iapf.plan(iapf.builtin(name), "iapf", targets="none")
    fixed = iapf.plan(iapf.builtin(name), "iapf", targets="none", safe_steps=False)
    assert (guarded.status, fixed.status) == ALONE[name]


def test_on_trap_mode_escapes_the_u_after_detecting_the_trap():
    res = iapf.plan(iapf.builtin("u-trap"), "iapf", targets="on-trap")
    alone = iapf.plan(iapf.builtin("u-trap"), "iapf", targets="none")
    assert alone.status is Status.TRAPPED
    assert res.status is Status.REACHED
    assert res.trap_events[0] == alone.trap_events[0]  # same walk into the U, same detection
    assert res.metrics.min_clearance > 0.0
