"""A footprint's plan on a clearance cost (clearance_plan, plan_path's polygon branch)."""

import numpy as np
import pytest

from iapf.errors import ParameterError
from iapf.online.clearance_plan import clearance_cost, clearance_path
from iapf.online.planning import PlanningConfig, plan_path
from iapf.world.grid import OccupancyGrid


def _posts() -> OccupancyGrid:
    # 6 x 4 m at 0.1 m; a post at (2.0, 1.2): the straight way at y = 1.5 passes 0.25 m
    # from it, the open side below keeps 1 m
    occ = np.zeros((40, 60), bool)
    occ[40 - 13 : 40 - 11, 19:21] = True
    return OccupancyGrid(occ, 0.1)


def test_the_cost_is_lethal_within_inner_one_from_outer_and_rises_between():
    g = _posts()
    c = clearance_cost(g, 0.2, 0.6, 5.0)
    row = 40 - 12
    assert np.isinf(c[row, 20]) and np.isinf(c[row, 22])  # 0.15 m from the post's edge
    assert c[row, 30] == 1.0  # 0.95 m away
    assert 1.0 < c[row, 24] < c[row, 23] < 6.0  # nearer, dearer
    assert np.isinf(c[0, 30])  # the map's edge is a wall


def test_the_path_keeps_away_from_a_post_the_shortest_way_grazes():
    g = _posts()
    start, goal = np.array([0.55, 1.55]), np.array([3.55, 1.55])
    p = clearance_path(g, start, goal, 0.2, 0.8, 5.0)
    assert p is not None and p[0].tolist() == start.tolist() and p[-1].tolist() == goal.tolist()
    post = np.array([2.0, 1.2])
    assert np.hypot(*(p - post).T).min() >= 0.55  # round its open side
    flat = clearance_path(g, start, goal, 0.2, 0.8, 0.0)  # no weight: the shortest way
    assert np.hypot(*(flat - post).T).min() < 0.4


def test_no_path_through_a_gap_narrower_than_inner():
    occ = np.zeros((20, 20), bool)
    occ[:, 10] = True
    occ[9:11, 10] = False  # a 0.2 m door in a wall
    g = OccupancyGrid(occ, 0.1)
    a, b = np.array([0.55, 1.05]), np.array([1.55, 1.05])
    assert clearance_path(g, a, b, 0.15, 0.5, 4.0) is None
    assert clearance_path(g, a, b, 0.04, 0.5, 4.0) is not None


def test_plan_path_uses_it_for_a_footprint_with_a_weight_only():
    g = _posts()
    start, goal = np.array([0.55, 1.55]), np.array([3.55, 1.55])
    cfg = PlanningConfig(clearance_weight=5.0)
    costed = plan_path(g, start, goal, 0.2, cfg, outer=0.3)
    direct = clearance_path(g, start, goal, 0.2, 0.3 + cfg.margin, 5.0)
    assert costed.tolist() == direct.tolist()
    binary = plan_path(g, start, goal, 0.2, PlanningConfig(), outer=0.3)
    assert binary.tolist() != costed.tolist()  # the default: the binary inflations
    disc = plan_path(g, start, goal, 0.2, cfg)  # a disc: never the cost
    assert disc.tolist() == plan_path(g, start, goal, 0.2, PlanningConfig()).tolist()
    with pytest.raises(ParameterError, match="planning.clearance_weight"):
        PlanningConfig(clearance_weight=-1.0)
