"""The improved method never collides where A* finds a route: guarded steps, on real maps."""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import iapf
from iapf import IAPFConfig, Robot, Status
from iapf.experiments.suites import parse_suite
from iapf.field.simulate import run_field

BARN = Path(__file__).parents[1] / "data" / "barn"
EXAMPLES = int(os.environ.get("IAPF_FUZZ_EXAMPLES", "40"))


def _cylinders(name: str) -> np.ndarray:
    with open(BARN / f"cylinders_{name.split('_')[1]}.csv") as f:
        rows = [r for r in csv.reader(f) if r and r[0] != "x"]
    return np.array(rows, dtype=float)


def _assert_clear(world, path, radius):
    # an exact re-check of every step, independent of the stepping loop
    for a, b in zip(path[:-1], path[1:], strict=True):
        assert world.segment_clearance(a, b) > radius


@pytest.fixture(scope="module")
def barn() -> list[iapf.Scenario]:
    return [p.scenario() for p in parse_suite(str(BARN))]


def test_barn_worlds_where_fixed_steps_collided_are_reached_without_collision(barn):
    assert len(barn) == 8
    for sc in barn:
        res = iapf.plan(sc, "iapf")
        assert res.status is Status.REACHED, sc.name
        _assert_clear(sc.world, res.path, sc.robot.radius)
        # and clear of the true cylinders (discs of 0.075 m), not only of their cells
        centres = _cylinders(sc.name)
        for a, b in zip(res.path[:-1], res.path[1:], strict=True):
            d = b - a
            t = np.clip(((centres - a) @ d) / max(d @ d, 1e-300), 0.0, 1.0)
            gap = np.hypot(*(a + t[:, None] * d - centres).T).min()
            assert gap > sc.robot.radius + 0.075


def test_guarded_step_stops_short_of_a_wall_instead_of_entering_it():
    # nothing repels (eta = 0): the robot walks into the box; guarded, it stops before it,
    # wedged, and the run is a trap -- with fixed steps, a collision
    world = iapf.ShapeWorld((10.0, 10.0), rectangles=[(5.0, 4.0, 6.0, 6.0)])
    cfg = IAPFConfig(eta=0.0, targets="none")
    start, goal = np.array([1.0, 5.0]), np.array([9.0, 5.0])
    guarded = run_field(world, start, goal, Robot(radius=0.2, step=0.3), cfg)
    fixed = run_field(
        world,
        start,
        goal,
        Robot(radius=0.2, step=0.3),
        IAPFConfig(eta=0.0, targets="none", safe_steps=False),
    )
    assert fixed.status is Status.COLLIDED
    assert guarded.status is Status.TRAPPED
    _assert_clear(world, guarded.path, 0.2)
    gap = world.clearance(guarded.path[-1]) - 0.2
    assert 0.0 < gap < 1e-3  # as close as the guard allows: 1 % of a sub-step at most


def _worlds() -> st.SearchStrategy[iapf.ShapeWorld]:
    rect = st.tuples(
        st.floats(0.5, 17.0), st.floats(0.5, 17.0), st.floats(0.1, 4.0), st.floats(0.1, 4.0)
    ).map(lambda r: (r[0], r[1], r[0] + r[2], r[1] + r[3]))
    return st.lists(rect, max_size=20).map(lambda rs: iapf.ShapeWorld((20.0, 20.0), rectangles=rs))


@settings(
    max_examples=EXAMPLES,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(
    world=_worlds(),
    points=st.tuples(
        st.floats(0.3, 19.7), st.floats(0.3, 19.7), st.floats(0.3, 19.7), st.floats(0.3, 19.7)
    ),
    eta=st.floats(0.0, 1e6),
    rho0=st.floats(0.05, 5.0),
    step=st.floats(0.01, 1.5),
    radius=st.floats(0.0, 0.6),
    targets=st.sampled_from(["global", "on-trap", "none"]),
)
def test_improved_method_never_collides(world, points, eta, rho0, step, radius, targets):
    start, goal = points[:2], points[2:]
    if start == goal:
        return
    sc = iapf.Scenario("fuzz", world, start, goal, robot=Robot(radius=radius, step=step))
    res = iapf.plan(sc, "iapf", eta=eta, rho0=rho0, targets=targets, max_iterations=400)
    assert res.status is not Status.COLLIDED
    if len(res.path) > 1:
        _assert_clear(world, res.path, radius)


@pytest.mark.parametrize("suite", ["floors:seeds=400-419,pairs=2"])
def test_random_floors_are_reached_without_collision(suite):
    for problem in parse_suite(suite):
        sc = problem.scenario()
        res = iapf.plan(sc, "iapf")
        assert res.status is Status.REACHED, sc.name
        _assert_clear(sc.world, res.path, sc.robot.radius)


@pytest.mark.parametrize(
    ("rect", "start", "goal", "robot", "params"),
    [
        # a 1 m step curving round a box's corner in sub-steps: the chord between the
        # step's ends cut the corner (found by the property test above)
        (
            (14.0, 1.0, 15.0, 2.0),
            (17.0, 1.0),
            (13.0, 2.0),
            Robot(radius=0.0, step=1.0),
            {"eta": 1.0, "rho0": 0.5, "targets": "on-trap", "max_iterations": 400},
        ),
        # the move to the goal from a sub-step round a box: the chord from the step's start
        # to the goal crossed the box
        (
            (1.0, 1.0, 2.0, 3.0),
            (1.0, 0.5),
            (2.0, 4.0),
            Robot(radius=0.0, step=2.0),
            {"xi": 1.0, "eta": 0.0, "rho0": 1.0, "n": 0.0, "max_iterations": 2},
        ),
    ],
)
def test_recorded_path_never_cuts_a_corner_its_sub_steps_went_round(
    rect, start, goal, robot, params
):
    world = iapf.ShapeWorld((20.0, 20.0), rectangles=[rect])
    res = iapf.plan(iapf.Scenario("corner", world, start, goal, robot=robot), "iapf", **params)
    assert res.status is not Status.COLLIDED
    assert len(res.path) >= 3
    for a, b in zip(res.path[:-1], res.path[1:], strict=True):
        assert world.segment_clearance(a, b) > robot.radius
