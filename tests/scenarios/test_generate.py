"""Tests of iapf.scenarios.generate: seeded random indoor floors and their start/goal pairs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage

from iapf.errors import ParameterError, ScenarioError
from iapf.field.config import Robot
from iapf.scenarios.generate import (
    DOOR_ZONE,
    WALL,
    Door,
    FloorPlan,
    floor_plan,
    random_floor,
)
from iapf.search.astar import astar

SEEDS = (0, 1, 2, 3, 4)
RADIUS = 0.25


def cell(grid, xy):
    r, c = grid.xy_to_rc(np.array(xy, dtype=float)).tolist()
    return (r, c)


def area(r):
    return (r[2] - r[0]) * (r[3] - r[1])


def overlap(a, b):
    """Area shared by two rectangles."""
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    return max(w, 0.0) * max(h, 0.0)


@pytest.fixture(scope="module")
def plans() -> dict[int, FloorPlan]:
    return {seed: floor_plan(seed) for seed in SEEDS}


# -- determinism --------------------------------------------------------------------------


def test_same_seed_gives_same_floor_and_pairs():
    a = random_floor(11, pairs=3)
    b = random_floor(11, pairs=3)
    assert a[0].world.rectangles == b[0].world.rectangles
    assert [(s.start, s.goal) for s in a] == [(s.start, s.goal) for s in b]
    assert floor_plan(11) == floor_plan(11)


def test_different_seeds_give_different_floors():
    rects = {random_floor(seed)[0].world.rectangles for seed in SEEDS}
    assert len(rects) == len(SEEDS)


def test_floor_and_first_pairs_do_not_depend_on_the_number_of_pairs():
    one = random_floor(5, pairs=1)
    three = random_floor(5, pairs=3)
    assert one[0].world.rectangles == three[0].world.rectangles
    assert (one[0].start, one[0].goal) == (three[0].start, three[0].goal)


def test_random_floor_is_built_on_floor_plan():
    s = random_floor(2)[0]
    plan = floor_plan(2)
    assert s.world.rectangles == plan.walls + plan.furniture


# -- start / goal pairs -------------------------------------------------------------------


@pytest.mark.parametrize("radius", [0.0, RADIUS, 0.4])
def test_pairs_are_clear_apart_in_rooms_and_reachable(radius):
    for seed in SEEDS:
        scenarios = random_floor(seed, robot_radius=radius, pairs=3)
        plan = floor_plan(seed, robot_radius=radius)
        world = scenarios[0].world
        grid = world.occupancy(0.1, radius + 0.05)
        for k, s in enumerate(scenarios):
            assert s.name == f"floor-{seed}-{k}"
            assert s.robot == Robot(radius=radius, step=0.3)
            assert s.world is world
            assert math.dist(s.start, s.goal) >= 5.0
            for p in (s.start, s.goal):
                assert world.clearance(np.array(p)) >= radius + 0.35
                assert plan.room_of(p) is not None
            assert plan.room_of(s.start) != plan.room_of(s.goal)
            path = astar(grid.occupied, cell(grid, s.start), cell(grid, s.goal))
            assert path, (seed, k, path.status)


def test_min_distance_is_honoured():
    for s in random_floor(3, pairs=4, min_distance=12.0):
        assert math.dist(s.start, s.goal) >= 12.0


def test_a_floor_too_small_for_the_distance_raises_scenario_error():
    # one 4 x 4 m room: points 0.6 m from the walls are at most 3.96 m apart
    with pytest.raises(ScenarioError, match=r"no start/goal pair 0 found on floor seed 1"):
        random_floor(1, size=(4.0, 4.0))


# -- rooms, walls and doors ---------------------------------------------------------------


def test_rooms_walls_and_doorways_tile_the_floor(plans):
    for plan in plans.values():
        assert len(plan.walls) == 2 * len(plan.doors) == 2 * (len(plan.rooms) - 1)
        gaps = sum(d.width * WALL for d in plan.doors)
        total = sum(map(area, plan.rooms)) + sum(map(area, plan.walls)) + gaps
        assert total == pytest.approx(plan.size[0] * plan.size[1])
        for i, a in enumerate(plan.rooms):
            assert all(overlap(a, b) == 0.0 for b in plan.rooms[i + 1 :])


def test_rooms_are_room_sized(plans):
    sides = [s for plan in plans.values() for r in plan.rooms for s in (r[2] - r[0], r[3] - r[1])]
    assert min(sides) >= 3.0 - 1e-9  # 4 m unless doors around a long room leave no cut
    assert max(sides) <= 10.0
    assert np.mean(sides) == pytest.approx(6.0, abs=1.5)


def test_doors_are_wide_enough(plans):
    for plan in plans.values():
        assert all(1.0 - 1e-9 <= d.width <= 1.4 + 1e-9 for d in plan.doors)
    wide = floor_plan(0, robot_radius=0.5)
    assert all(d.width >= 1.5 - 1e-9 for d in wide.doors)


def test_every_room_is_reachable_without_furniture(plans):
    for seed, plan in plans.items():
        grid = plan.world(furniture=False).occupancy(0.1, RADIUS + 0.05)
        centres = [((r[0] + r[2]) / 2, (r[1] + r[3]) / 2) for r in plan.rooms]
        for c in centres[1:]:
            assert astar(grid.occupied, cell(grid, centres[0]), cell(grid, c)), (seed, c)


def test_doorways_stay_connected_with_furniture(plans):
    # the middle of every door is free and all of them lie in one free component
    for seed, plan in plans.items():
        grid = plan.world().occupancy(0.1, RADIUS + 0.05)
        labels, _ = ndimage.label(~grid.occupied)
        middles = [
            (d.at, (d.lo + d.hi) / 2) if d.vertical else ((d.lo + d.hi) / 2, d.at)
            for d in plan.doors
        ]
        found = {int(labels[cell(grid, m)]) for m in middles}
        assert len(found) == 1 and 0 not in found, seed


def test_door_zone():
    door = Door(vertical=False, at=6.0, lo=1.0, hi=2.2)
    assert door.zone() == pytest.approx((1.0, 6.0 - 0.1 - DOOR_ZONE, 2.2, 6.0 + 0.1 + DOOR_ZONE))
    assert door.width == pytest.approx(1.2)


# -- furniture ----------------------------------------------------------------------------


def test_furniture_is_in_rooms_off_doors_and_sized(plans):
    for plan in plans.values():
        per_room = [0] * len(plan.rooms)
        for f in plan.furniture:
            homes = [i for i, r in enumerate(plan.rooms) if overlap(f, r) == pytest.approx(area(f))]
            assert len(homes) == 1
            per_room[homes[0]] += 1
            assert 0.4 - 1e-9 <= f[2] - f[0] <= 2.0 + 1e-9
            assert 0.4 - 1e-9 <= f[3] - f[1] <= 2.0 + 1e-9
            assert all(overlap(f, d.zone()) == 0.0 for d in plan.doors)
        assert max(per_room) <= 3
    assert sum(len(p.furniture) for p in plans.values()) > 0


def test_furniture_can_be_turned_off():
    plan = floor_plan(4, furniture=0)
    assert plan.furniture == ()
    assert plan.walls == floor_plan(4).walls


# -- arguments ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"seed": -1}, r"seed must be an integer >= 0, got -1"),
        ({"seed": 1.5}, r"seed must be an integer >= 0, got 1.5"),
        ({"size": (0.0, 10.0)}, r"size must be two finite numbers > 0, got \(0.0, 10.0\)"),
        ({"size": (10.0, -2.0)}, r"size must be two finite numbers > 0, got \(10.0, -2.0\)"),
        ({"size": (10.0, math.nan)}, r"size must be two finite numbers > 0"),
        ({"size": 10.0}, r"size must be \(width, height\), got 10.0"),
        ({"robot_radius": -0.1}, r"robot_radius must be >= 0, got -0.1"),
        ({"robot_radius": math.inf}, r"robot_radius must be a finite number, got inf"),
        ({"pairs": 0}, r"pairs must be >= 1, got 0"),
        ({"pairs": 2.0}, r"pairs must be an integer, got 2.0"),
        ({"furniture": -1}, r"furniture must be >= 0, got -1"),
        ({"min_distance": -5.0}, r"min_distance must be >= 0, got -5.0"),
    ],
)
def test_bad_arguments_raise_parameter_error(kwargs, message):
    args = {"seed": 1, **kwargs}
    seed = args.pop("seed")
    with pytest.raises(ParameterError, match=message):
        random_floor(seed, **args)
