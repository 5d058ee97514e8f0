"""IAPF on floors nobody tuned for: seeded random indoor floors, robot radius 0.25 m."""

from __future__ import annotations

import numpy as np
import pytest

import iapf
from iapf import Status
from iapf.scenarios.generate import random_floor

SEEDS = range(1000, 1100)  # not the seeds used while developing (0-299)


@pytest.fixture(scope="module")
def classic() -> list[tuple[iapf.Scenario, iapf.PlanResult]]:
    """Each floor with the classic field's run (it has no global planner: planned once)."""
    floors = [sc for seed in SEEDS for sc in random_floor(seed, pairs=2, robot_radius=0.25)]
    return [(sc, iapf.plan(sc, "apf")) for sc in floors]


@pytest.fixture(scope="module", params=["astar", "jps"])
def outcomes(request, classic) -> list[tuple[iapf.Scenario, iapf.PlanResult, iapf.PlanResult]]:
    return [(sc, iapf.plan(sc, "iapf", global_planner=request.param), c) for sc, c in classic]


def test_iapf_reaches_at_least_98_percent_of_reachable_goals(outcomes):
    reached = sum(bool(r) for _, r, _ in outcomes)
    classic = sum(bool(c) for _, _, c in outcomes)
    rate = reached / len(outcomes)
    print(f"\nIAPF {reached}/{len(outcomes)} = {rate:.1%}; classic APF {classic}/{len(outcomes)}")
    assert rate >= 0.98
    assert classic < reached


def test_every_reached_path_is_collision_free(outcomes):
    for sc, res, _ in outcomes:
        if res.status is not Status.REACHED:
            continue
        assert res.metrics.min_clearance > 0.0, sc.name
        pairs = zip(res.path[:-1], res.path[1:], strict=True)
        gaps = [sc.world.segment_clearance(a, b) for a, b in pairs]
        assert min(gaps) > sc.robot.radius, sc.name
        assert np.array_equal(res.path[-1], np.array(sc.goal))


def test_iapf_on_the_same_floors_as_grid_maps():
    """Rasterised at 0.05 m (what a ROS map of the floor holds), every wall is one obstacle
    on the grid: the two posts of a door are parts of the same obstacle, and the side memory
    must not carry one post's side to the other (before that fix: 28 of 100 reached, 71
    collided, on seeds 0-49)."""
    from dataclasses import replace

    from iapf.world.gridworld import GridWorld

    results = []
    for seed in range(1000, 1020):
        for sc in random_floor(seed, pairs=2, robot_radius=0.25):
            grid = GridWorld(sc.world.occupancy(0.05, 0.0))
            results.append(iapf.plan(replace(sc, world=grid), "iapf"))
    statuses = [r.status for r in results]
    assert statuses.count(Status.REACHED) == 40, statuses
    assert min(r.metrics.min_clearance for r in results) > 0.0
