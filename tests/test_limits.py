"""limits.py: derived sizes checked before anything is allocated, work bounded while running.

The classes: a grid derived from a size and a resolution (rasterising a shape world, an
export, a ROS floor), a grid inflated by a radius, a shape world's obstacle index and its
rasterisation, polygons of many vertices, a floor's size and furniture, targets derived from
a spacing, and a path thinned by line of sight.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import iapf
from iapf import limits
from iapf.errors import MapError, ParameterError, ScenarioError
from iapf.field.simulate import motion
from iapf.field.targets import thin_by_sight
from iapf.io.maps import read_any_map
from iapf.scenarios.generate import random_floor
from iapf.world.geometry import polygon_is_simple, segments_distance
from iapf.world.grid import OccupancyGrid
from iapf.world.gridworld import dilate
from iapf.world.shapes import ShapeWorld


# -- grids derived from a size and a resolution ---------------------------------------------
@pytest.mark.parametrize("resolution", [1e-4, 1e-7, 1e-300, 0.0019, 5e-324])
def test_rasterising_past_the_cell_limit_is_refused_before_allocating(resolution):
    world = iapf.builtin("indoor").world
    with pytest.raises(ParameterError, match=r"cells, over the limit of 16000000") as err:
        world.occupancy(resolution, 0.0)
    assert len(str(err.value)) < 250  # sizes shown as 1.6e+04, not as long integers


def test_the_largest_grid_is_allowed():
    rows, cols = limits.check_grid_size(200.0, 200.0, 0.05, "floor")
    assert rows * cols == limits.MAX_CELLS
    with pytest.raises(MapError):
        limits.check_grid_size(200.0, 200.05, 0.05, "floor")
    for bad in (math.inf, math.nan):
        with pytest.raises(MapError):
            limits.check_grid_size(bad, 1.0, 0.1, "floor")


@pytest.mark.parametrize("resolution", ["1e-4", "0.0019", "1e-7"])
def test_export_and_ros_floors_write_nothing_plan_would_refuse(tmp_path, resolution, capsys):
    from iapf.cli import main

    out = tmp_path / "ex" / "m.yaml"
    assert (
        main(["export", "--scenario", "indoor", "--resolution", resolution, "--out", str(out)]) == 2
    )
    assert "MAX_CELLS" in capsys.readouterr().err and not (tmp_path / "ex").exists()
    assert (
        main(
            [
                "generate",
                "--format",
                "ros",
                "--resolution",
                resolution,
                "--seeds",
                "0",
                "--out",
                str(tmp_path / "gen"),
            ]
        )
        == 2
    )
    assert not (tmp_path / "gen").exists()  # not even an empty folder


# -- inflation ----------------------------------------------------------------------------
def test_an_inflation_wider_than_half_the_map_blocks_every_cell_at_once():
    grid = OccupancyGrid(np.zeros((40, 40), bool), resolution=1e-7)
    grown = dilate(grid, 0.2)  # 2e6 cells: the old padding was 14.6 TiB
    assert grown.occupied.all() and grown.shape == (40, 40)
    # exactly as the cell-by-cell rule says, at the threshold and just below it
    small = OccupancyGrid(np.zeros((5, 9), bool), resolution=1.0)
    assert dilate(small, 2.5).occupied.all()
    assert not dilate(small, 2.49).occupied.all()


def test_inflation_work_is_checked_before_it_starts(monkeypatch):
    grid = OccupancyGrid(np.zeros((200, 200), bool), resolution=0.05)
    monkeypatch.setattr(limits, "MAX_INFLATION_WORK", 1e5)
    with pytest.raises(
        ParameterError,
        match=r"inflating a map of 200 x 200 cells .*"
        r"MAX_INFLATION_WORK",
    ):
        dilate(grid, 0.5)


def test_plan_on_a_map_at_an_absurd_resolution_answers(tmp_path):
    from PIL import Image

    Image.fromarray(np.full((40, 40), 254, np.uint8)).save(tmp_path / "m.png")
    grid = read_any_map(tmp_path / "m.png", resolution=1e-5)
    sc = iapf.Scenario("tiny", iapf.GridWorld(grid), (1e-4, 1e-4), (3e-4, 3e-4))
    res = iapf.plan(sc, "iapf")  # the 0.2 m margin blocks every cell: the tight grid plans
    assert res.status is iapf.Status.REACHED
    np.testing.assert_allclose(res.path, [sc.start, sc.goal])  # one step, 0.28 mm


# -- shape worlds ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("size", "message"),
    [
        ((1e308, 1e308), r"size must be at most 1e\+06 m a side, got \[1e\+308, 1e\+308\]"),
        ((2e6, 1.0), r"at most 1e\+06 m"),
        ((True, 10.0), r"size must be \[width, height\], two numbers"),
        ((10.0, np.bool_(True)), r"two numbers"),
        (("10", 5), r"two numbers"),
        ((10**400, 5), r"two numbers"),
        ((4000.0, 4000.0), r"index of \d+ buckets"),
    ],
)
def test_shape_world_sizes(size, message, monkeypatch):
    monkeypatch.setattr(limits, "MAX_SHAPE_INDEX", 1_000_000)
    with pytest.raises(ScenarioError, match=message):
        ShapeWorld(size)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"rectangles": [(True, 0, 1, 1)]}, r"rectangle 0 must be 4 numbers"),
        ({"rectangles": [("1", 0, 2, 1)]}, r"rectangle 0 must be 4 numbers"),
        ({"polygons": [[(True, 0), (1, 0), (1, 1)]]}, r"polygon 0 must be a list of \[x, y\]"),
        ({"polygons": [[("1", 0), (1, 0), (1, 1)]]}, r"polygon 0 must be a list of \[x, y\]"),
        (
            {"polygons": [np.array([[True, False], [True, True], [False, True]])]},
            r"polygon 0 must hold numbers",
        ),
        ({"rectangles": [(0, 0, 1, 1)] * 3000}, r"index of \d+ buckets"),
    ],
)
def test_shapes_take_numbers_only(kwargs, message, monkeypatch):
    monkeypatch.setattr(limits, "MAX_SHAPE_INDEX", 5000)
    with pytest.raises(ScenarioError, match=message):
        ShapeWorld((10.0, 10.0), **kwargs)


def _circle(n: int, r: float = 2.0) -> np.ndarray:
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.stack([5 + r * np.cos(a), 5 + r * np.sin(a)], axis=1)


def test_polygon_vertex_limit():
    ShapeWorld((10.0, 10.0), polygons=[_circle(limits.MAX_POLYGON_VERTICES)])
    with pytest.raises(ScenarioError, match=r"polygon 0 has 20000 vertices, over the limit"):
        ShapeWorld((10.0, 10.0), polygons=[_circle(20_000)])


def _reference_is_simple(v: np.ndarray) -> bool:
    """The quadratic test the sweep replaced."""
    k = len(v)
    b = np.roll(v, -1, axis=0)
    for i in range(k):
        others = [j for j in range(k) if j != i and (j + 1) % k != i and (i + 1) % k != j]
        if others and np.any(segments_distance(v[i], b[i], v[others], b[others]) <= 0.0):
            return False
    return True


def test_the_sweep_agrees_with_the_quadratic_test():
    rng = np.random.default_rng(5)
    for trial in range(1500):
        k = int(rng.integers(3, 10))
        kind = trial % 3
        v = (
            rng.random((k, 2))
            if kind == 0
            else rng.integers(0, 3, (k, 2)).astype(float)
            if kind == 1
            else np.round(rng.random((k, 2)) * 4) / 2
        )
        assert polygon_is_simple(v) == _reference_is_simple(v), v.tolist()
    assert polygon_is_simple(_circle(20_000))


def test_rasterising_work_is_checked(monkeypatch):
    world = ShapeWorld((10.0, 10.0), polygons=[_circle(5000)])
    monkeypatch.setattr(limits, "MAX_RASTER_WORK", 1e6)
    with pytest.raises(ParameterError, match=r"cell tests, over the limit .*MAX_RASTER_WORK"):
        world.occupancy(0.1, 0.2)


# -- floors, targets, thinning ------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"size": (100000.0, 100000.0)}, "size is at most 200, got 100000"),
        ({"furniture": 1_000_000}, "furniture is at most 20, got 1000000"),
        ({"pairs": 1001}, "pairs is at most 1000, got 1001"),
        ({"size": (201.0, 5.0)}, "size is at most 200, got 201"),
        ({"robot_radius": 11.0}, r"robot_radius must lie in \[0, 10\], got 11.0"),
    ],
)
def test_floor_sizes_are_bounded(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        random_floor(0, **kwargs)


def test_substeps_a_step_are_bounded():
    # a 1e-4 m sub-step on 0.3 m steps would be 3,000 force evaluations a step
    cfg = iapf.IAPFConfig(substep=1e-4)
    assert motion(cfg, iapf.Robot(step=0.3)).substeps == limits.MAX_SUBSTEPS
    assert motion(iapf.IAPFConfig(), iapf.Robot(step=0.3)).substeps == 6
    res = iapf.plan(iapf.builtin("u-trap"), "iapf", substep=1e-4)
    assert res.status is iapf.Status.REACHED


def _serpentine(rows: int, cols: int) -> OccupancyGrid:
    occ = np.zeros((rows, cols), bool)
    for r in range(2, rows - 2, 4):
        occ[r, :] = True
        occ[r, (cols - 2 if (r // 4) % 2 else 1)] = False
    return OccupancyGrid(occ, 1.0)


def test_thinning_is_exact_within_budget_and_bounded_beyond(monkeypatch):
    world = iapf.GridWorld(_serpentine(40, 60))
    route = iapf.astar(world.grid.occupied, (0, 0), (39, 0))
    pts = world.grid.rc_to_xy(route.cells)
    exact = thin_by_sight(world, pts, 0.25)
    monkeypatch.setattr(limits, "MAX_SIGHT_WORK", 0.0)  # gallop from the first point
    galloped = thin_by_sight(world, pts, 0.25)
    for kept in (exact, galloped):
        assert np.array_equal(kept[0], pts[0]) and np.array_equal(kept[-1], pts[-1])
        for a, b in zip(kept[:-1], kept[1:], strict=True):  # every segment is in sight
            assert world.segment_clearance(a, b) >= 0.25 or np.hypot(*(b - a)) <= 1.5
    assert len(exact) <= len(galloped) < len(pts)


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (
            ["bench", "run", "builtin", "--seeds", "0-9999999", "--perturb", "0.5"],
            r"makes 2e\+07 episodes, over the limit of 1000000",
        ),
        (["bench", "run", "floors:seeds=0-9999999,pairs=1000"], r"makes 1e\+10 problems"),
        (
            [
                "bench",
                "run",
                "builtin",
                "--grid",
                *(
                    f"{k}=1,2,3,4,5,6,7,8,9,10"
                    for k in ("eta", "rho0", "xi", "max_iterations", "trap_interval", "max_replans")
                ),
            ],
            r"episodes, over the limit",
        ),
        (["bench", "run", "builtin", "--workers", "100000"], r"--workers is at most \d+"),
        (["generate", "--seeds", "0-9999", "--pairs", "1000"], r"makes 1e\+07 scenarios"),
    ],
)
def test_experiment_sizes_are_bounded_before_any_list_is_built(tmp_path, args, pattern, capsys):
    from iapf.cli import main

    assert main([*args, "--out", str(tmp_path / "r")]) == 2
    assert re.search(pattern, capsys.readouterr().err)
    assert not (tmp_path / "r").exists()
