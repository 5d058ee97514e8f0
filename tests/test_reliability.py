"""Nothing breaks: problems checked before planning, numerical guards, determinism."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import iapf
from iapf import Status

EXAMPLES = int(os.environ.get("IAPF_FUZZ_EXAMPLES", "40"))


def test_equal_start_and_goal_is_rejected():
    with pytest.raises(iapf.ScenarioError, match=r"start and goal are the same point \(2.0, 3.0\)"):
        iapf.Scenario("s", iapf.ShapeWorld((5.0, 5.0)), (2.0, 3.0), (2.0, 3.0))


@pytest.mark.parametrize("method", ["apf", "iapf", "astar"])
def test_unreachable_goal_is_no_path_before_any_step(method):
    world = iapf.ShapeWorld((10.0, 10.0), rectangles=[(4.0, 0.0, 4.5, 10.0)])
    res = iapf.plan(iapf.Scenario("walled", world, (2.0, 5.0), (8.0, 5.0)), method)
    assert res.status is Status.NO_PATH
    assert res.metrics.steps == 0 and math.isinf(res.metrics.shortest_length)


def test_robot_touching_an_obstacle_gets_finite_forces():
    world = iapf.ShapeWorld((10.0, 10.0), rectangles=[(4.0, 4.0, 6.0, 6.0)])
    start = (4.0 - 1e-12, 5.0)  # a picometre from the face
    for method in ("apf", "iapf"):
        res = iapf.plan(iapf.Scenario("touch", world, start, (1.0, 5.0)), method)
        assert np.all(np.isfinite(res.path)) and np.all(np.isfinite(res.forces))
        assert res.status in (Status.REACHED, Status.TRAPPED, Status.COLLIDED)


def _worlds() -> st.SearchStrategy[iapf.ShapeWorld]:
    rect = st.tuples(
        st.floats(0.5, 17.0), st.floats(0.5, 17.0), st.floats(0.2, 4.0), st.floats(0.2, 4.0)
    ).map(lambda r: (r[0], r[1], r[0] + r[2], r[1] + r[3]))
    return st.lists(rect, max_size=12).map(lambda rs: iapf.ShapeWorld((20.0, 20.0), rectangles=rs))


@settings(
    max_examples=EXAMPLES,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    world=_worlds(),
    points=st.tuples(
        st.floats(0.3, 19.7), st.floats(0.3, 19.7), st.floats(0.3, 19.7), st.floats(0.3, 19.7)
    ),
    method=st.sampled_from(["apf", "iapf", "astar"]),
    xi=st.floats(1e-6, 1e12),
    eta=st.floats(0.0, 1e15),
    rho0=st.floats(1e-3, 10.0),
    n=st.floats(0.0, 6.0),
    step=st.floats(1e-4, 2.0),
    iters=st.integers(1, 300),
    radius=st.floats(0.0, 0.6),
)
def test_planners_never_crash_nor_leak_nan(
    world, points, method, xi, eta, rho0, n, step, iters, radius
):
    start, goal = points[:2], points[2:]
    if start == goal:
        return
    sc = iapf.Scenario("fuzz", world, start, goal, robot=iapf.Robot(radius=radius, step=step))
    overrides = {"xi": xi, "eta": eta, "rho0": rho0, "max_iterations": iters}
    if method != "apf":
        overrides["n"] = n
    res = iapf.plan(sc, method, **overrides)
    assert isinstance(res.status, Status)
    assert np.all(np.isfinite(res.path))
    assert res.forces is None or np.all(np.isfinite(res.forces))
    if method != "astar":
        assert res.metrics.steps <= iters
    if res.status is Status.REACHED:
        # an exact check of every segment, independent of the planner
        for a, b in zip(res.path[:-1], res.path[1:], strict=True):
            assert world.segment_clearance(a, b) > radius
        assert np.array_equal(res.path[-1], np.array(goal))


@pytest.mark.parametrize("name", iapf.builtin_names())
def test_same_input_same_bits(name):
    sc = iapf.builtin(name)
    for method in ("apf", "iapf"):
        a, b = iapf.plan(sc, method), iapf.plan(sc, method)
        assert a.path.tobytes() == b.path.tobytes()
        assert a.metrics.path_length == b.metrics.path_length


def test_grid_spanning_an_absurd_region_is_refused():
    with pytest.raises(iapf.MapError, match="must lie within 1e15 m"):
        iapf.OccupancyGrid(np.zeros((3, 3), bool), resolution=1e307)
