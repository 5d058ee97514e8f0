"""The route behind the targets: margins, fallbacks, and what a grid learns from a failure."""

import numpy as np
import pytest

from iapf import ShapeWorld
from iapf.field.config import IAPFConfig
from iapf.field.targets import (
    _REGIONS,
    astar_targets,
    centre_targets,
    grid_route,
    planning_grids,
    string_pulled,
    thin_by_sight,
)
from iapf.search.astar import astar
from iapf.search.common import turning_points
from iapf.search.registry import register_search, unregister_search
from iapf.world.queries import (
    part_buffer,
    parts_in_box,
    segment_blocker_in,
    segment_clearance_among,
    segment_clearance_in,
)

START, GOAL = np.array([1.0, 2.0]), np.array([9.0, 2.0])


def _door(gap: float) -> ShapeWorld:
    """A wall across a 10 x 4 m floor with a door ``gap`` wide in its middle."""
    return ShapeWorld(
        (10.0, 4.0), rectangles=[(4.8, 0.0, 5.2, 2.0 - gap / 2), (4.8, 2.0 + gap / 2, 5.2, 4.0)]
    )


def test_a_door_the_margin_closes_is_passed_with_half_of_it_the_same_way_twice():
    w = _door(0.8)
    cfg = IAPFConfig()
    grids = planning_grids(w, 0.2, cfg)
    route, grid, margin = grid_route(w, grids, START, GOAL, cfg)
    assert margin == 0.1
    assert grids.margin in _REGIONS  # the whole margin's search failed: its regions kept
    again, grid2, margin2 = grid_route(w, grids, START, GOAL, cfg)
    assert margin2 == 0.1 and grid2 is grid  # the world kept the fallback grid too
    assert np.array_equal(again.cells, route.cells)
    assert again.cost == route.cost and again.expanded == route.expanded


def test_no_way_at_all_is_searched_once_then_answered_from_the_regions():
    w = ShapeWorld((10.0, 4.0), rectangles=[(4.8, 0.0, 5.2, 4.0)])
    cfg = IAPFConfig(clearance_margin=0.0)
    grids = planning_grids(w, 0.2, cfg)
    first, _, _ = grid_route(w, grids, START, GOAL, cfg)
    assert not first and first.expanded > 0
    second, _, _ = grid_route(w, grids, START, GOAL, cfg)
    assert second.status == first.status and second.expanded == 0
    assert second.cells.shape == (0, 2) and second.cost == np.inf


def test_a_door_wide_enough_leaves_no_regions_behind():
    w = _door(1.0)
    cfg = IAPFConfig()
    grids = planning_grids(w, 0.2, cfg)
    assert grid_route(w, grids, START, GOAL, cfg)[2] == 0.2
    assert grids.margin not in _REGIONS


def test_a_search_of_another_package_is_always_run():
    calls = []

    def counting(occ, s, g, *, heuristic="octile"):
        calls.append(s)
        return astar(occ, s, g, heuristic=heuristic)

    register_search("counting", counting)
    try:
        w = ShapeWorld((10.0, 4.0), rectangles=[(4.8, 0.0, 5.2, 4.0)])
        cfg = IAPFConfig(clearance_margin=0.0, global_planner="counting")
        grids = planning_grids(w, 0.2, cfg)
        for _ in range(2):
            assert not grid_route(w, grids, START, GOAL, cfg)[0]
        assert len(calls) == 2  # its moves may differ from A*'s: no regions stand in for it
    finally:
        unregister_search("counting")


@pytest.mark.parametrize("parts", [6, 80])  # a few parts (each tested), many (buckets)
def test_a_blocker_is_found_exactly_when_the_segment_keeps_less_than_the_clearance(parts):
    rng = np.random.default_rng(parts)
    lo = rng.uniform(0.5, 17.0, size=(parts, 2))
    rects = np.hstack([lo, lo + rng.uniform(0.2, 1.5, size=(parts, 2))]).tolist()
    tri = [[[3.0, 3.0], [4.5, 3.2], [3.6, 4.4]], [[12.0, 12.0], [14.0, 12.5], [12.5, 14.5]]]
    w = ShapeWorld((20.0, 20.0), rectangles=rects, polygons=tri).arrays
    buf = part_buffer(w)
    answers = set()
    for k in range(400):
        ax, ay, bx, by = rng.uniform(0.0, 20.0, 4)
        clear = float(rng.choice([1e-9, 0.05, 0.3, 1.2]))
        hint = int(rng.integers(-1, parts)) if k % 2 else -1
        blocker = segment_blocker_in(w, ax, ay, bx, by, clear, hint, buf)
        sees = segment_clearance_in(w, ax, ay, bx, by, clear, buf) >= clear
        assert (blocker < 0) == sees
        assert blocker < len(w.part_box)
        answers.add(sees)
    assert answers == {True, False}


@pytest.mark.parametrize("parts", [6, 80])
def test_the_clearance_among_the_parts_of_a_box_round_a_segment_is_its_clearance_up_to_a_cap(
    parts,
):
    rng = np.random.default_rng(100 + parts)
    lo = rng.uniform(0.5, 17.0, size=(parts, 2))
    rects = np.hstack([lo, lo + rng.uniform(0.2, 1.5, size=(parts, 2))]).tolist()
    tri = [[[3.0, 3.0], [4.5, 3.2], [3.6, 4.4]], [[12.0, 12.0], [14.0, 12.5], [12.5, 14.5]]]
    w = ShapeWorld((20.0, 20.0), rectangles=rects, polygons=tri).arrays
    buf, near = part_buffer(w), part_buffer(w)
    values = set()
    for _ in range(400):
        ax, ay, bx, by = rng.uniform(0.0, 20.0, 4)
        cap = float(rng.choice([0.05, 0.3, 1.5]))
        grow = float(rng.uniform(0.0, 2.0))  # any box holding the segment's cap-wide band
        count = parts_in_box(
            w, min(ax, bx) - cap - grow, min(ay, by) - cap, max(ax, bx) + cap, max(ay, by) + cap,
            near,
        )  # fmt: skip
        got = segment_clearance_among(w, near, count, ax, ay, bx, by, cap)
        assert got == min(segment_clearance_in(w, ax, ay, bx, by, cap, buf), cap)
        values.add("capped" if got == cap else "zero" if got == 0.0 else "between")
    assert values == {"capped", "zero", "between"}


def _floor_route(seed: int):
    from iapf.scenarios.generate import random_floor

    sc = random_floor(seed)[0]
    cfg = IAPFConfig()
    grids = planning_grids(sc.world, sc.robot.radius, cfg)
    start, goal = np.array(sc.start), np.array(sc.goal)
    route, grid, margin = grid_route(sc.world, grids, start, goal, cfg)
    return sc, cfg, route, grid, margin, start, goal


@pytest.mark.parametrize("seed", [1, 4])
def test_targets_in_one_call_are_the_turning_points_thinned_and_centred(seed):
    sc, cfg, route, grid, margin, start, goal = _floor_route(seed)
    r = sc.robot.radius
    turns = grid.rc_to_xy(turning_points(route.cells))
    turns[0], turns[-1] = start, goal
    thinned = thin_by_sight(sc.world, turns, r + margin)
    expected = centre_targets(sc.world, thinned, r + margin, r + cfg.rho0)[1:]
    targets, path = astar_targets(sc.world, planning_grids(sc.world, r, cfg), start, goal, r, cfg)
    assert np.array_equal(targets, expected)  # bit for bit
    assert np.array_equal(path, grid.rc_to_xy(route.cells))
    assert len(targets) < len(turns) - 1  # thinned indeed


def test_a_string_pulled_route_is_every_cell_thinned_from_start_to_goal():
    sc, _, route, grid, margin, start, goal = _floor_route(2)
    cells = grid.rc_to_xy(route.cells)
    expected = thin_by_sight(sc.world, np.vstack([start, cells[1:-1], goal]), 0.25)
    got = string_pulled(sc.world, grid, route, start, goal, 0.25)
    assert np.array_equal(got, expected)
    assert 2 < len(got) < len(cells)
    one = grid_route(sc.world, planning_grids(sc.world, 0.25, IAPFConfig()), start, start,
                     IAPFConfig())[0]  # fmt: skip
    assert one.cells.shape == (1, 2)
    assert string_pulled(sc.world, grid, one, start, start + 0.01, 0.25).tolist() == [
        start.tolist(),
        (start + 0.01).tolist(),
    ]


@pytest.mark.parametrize("heuristic", ["euclidean", "octile"])
def test_a_search_on_a_kept_grid_is_iapf_astar_on_its_cells(heuristic):
    from iapf.field.targets import _PADDED, _astar
    from iapf.world.grid import OccupancyGrid

    rng = np.random.default_rng(7)
    grid = OccupancyGrid(rng.random((30, 40)) < 0.3, 0.1)
    free = np.argwhere(~grid.occupied)
    for _ in range(30):
        s, g = (tuple(int(v) for v in free[i]) for i in rng.integers(len(free), size=2))
        got, want = _astar(grid, s, g, heuristic), astar(grid.occupied, s, g, heuristic=heuristic)
        assert got.status == want.status and got.cost == want.cost
        assert got.expanded == want.expanded and np.array_equal(got.cells, want.cells)
    assert _PADDED[grid].shape == (32 * 42,)
