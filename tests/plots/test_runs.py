"""Figures: PNGs are written for shape and grid worlds, and ``import iapf`` stays light."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import iapf

matplotlib = pytest.importorskip("matplotlib")
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.image import imread  # noqa: E402

from iapf import plots  # noqa: E402

# An L-shaped (non-convex) polygon, whose zone is drawn by a distance contour.
L_SHAPE = [(4.0, 2.0), (6.0, 2.0), (6.0, 3.0), (5.0, 3.0), (5.0, 6.0), (4.0, 6.0)]


def _runs(sc: iapf.Scenario, methods: tuple[str, ...] = ("apf", "iapf")) -> dict:
    return {m: iapf.plan(sc, m) for m in methods}


def _grid_scenario() -> iapf.Scenario:
    """A 16 x 12 cell grid of 0.5 m cells, origin (1, 2); a 1 x 3 m block in the middle.

    ``#`` marks blocked cells (row 0 is the top of the map).
    """
    art = [
        "................",
        "................",
        "................",
        "..........##....",
        "......##..##....",
        "......##........",
        "......##........",
        "......##........",
        "......##........",
        "......##........",
        "................",
        "................",
    ]
    occ = np.array([[c == "#" for c in row] for row in art])
    world = iapf.GridWorld(iapf.OccupancyGrid(occ, 0.5, (1.0, 2.0)))
    return iapf.Scenario(
        name="grid",
        world=world,
        start=(2.0, 5.0),
        goal=(8.5, 5.0),
        description="A small occupancy grid with one block.",
    )


def _png_shape(path: Path) -> tuple[int, ...]:
    assert path.is_file() and path.stat().st_size > 10_000
    return imread(path).shape


def test_comparison_figure_shape_world(tmp_path: Path) -> None:
    sc = iapf.load_scenario("u-trap")
    out = plots.comparison_figure(sc, _runs(sc), tmp_path / "u-trap.png")
    assert out == tmp_path / "u-trap.png"
    h, w, channels = _png_shape(out)
    assert channels in (3, 4)
    assert 1200 <= w <= 2400 and 700 <= h <= 1600  # two ~5.6 in panels at 150 dpi
    assert w > 1.3 * h  # side by side
    assert [p.name for p in tmp_path.iterdir()] == ["u-trap.png"]  # no temporary left over


def test_case_figure_shape_world(tmp_path: Path) -> None:
    sc = iapf.load_scenario("corridor")
    out = plots.case_figure(sc, _runs(sc), tmp_path / "sub" / "corridor.png")
    h, w, _ = _png_shape(out)  # the missing directory was created
    assert 900 <= w <= 1800 and 400 <= h <= 1200


def test_figures_on_a_grid_world(tmp_path: Path) -> None:
    sc = _grid_scenario()
    runs = _runs(sc, ("apf", "iapf", "astar"))
    h, w, _ = _png_shape(plots.comparison_figure(sc, runs, tmp_path / "grid3.png"))
    assert w > 2.0 * h  # three panels side by side
    _png_shape(plots.case_figure(sc, runs, tmp_path / "grid-case.png"))


def test_grid_world_image_honours_origin_and_resolution() -> None:
    ax = Figure().add_subplot()
    plots.draw_world(ax, _grid_scenario().world, influence=1.0)
    (image,) = ax.get_images()
    assert [float(v) for v in image.get_extent()] == [1.0, 9.0, 2.0, 8.0]
    rgba = np.asarray(image.get_array())
    assert rgba.shape == (12, 16, 4)
    obstacle = matplotlib.colors.to_rgba(plots.OBSTACLE_COLOR)
    zone = matplotlib.colors.to_rgba(plots.ZONE_COLOR)
    assert tuple(rgba[4, 6]) == obstacle  # row 4 from the top, column 6
    assert tuple(rgba[4, 5]) == zone  # next to the block
    assert rgba[11, 0, 3] == 0.0  # far from any block: transparent floor
    assert rgba[0, 0, 3] == 0.0  # the map's edge has no zone


def test_rectangle_zone_is_the_rounded_buffer() -> None:
    world = iapf.ShapeWorld((10.0, 10.0), rectangles=[(4.0, 4.0, 6.0, 5.0)])
    ax = Figure().add_subplot()
    plots.draw_world(ax, world, influence=1.5)
    zone, obstacle = ax.patches  # zone first, drawn below; border walls are not patches
    dist = [world.clearance(p) for p in zone.get_xy()]
    assert np.allclose(dist, 1.5, atol=1e-9)
    assert np.allclose(obstacle.get_xy()[:4], [[4, 4], [6, 4], [6, 5], [4, 5]])


def test_non_convex_polygon_zone_is_a_contour(tmp_path: Path) -> None:
    world = iapf.ShapeWorld((10.0, 8.0), polygons=[L_SHAPE])
    ax = Figure().add_subplot()
    plots.draw_world(ax, world, influence=1.0)
    assert len(ax.patches) == 1 and len(ax.collections) == 1  # obstacle patch, zone contour
    (zone,) = ax.collections
    paths = zone.get_paths()
    inside = paths[0].contains_points([[5.5, 4.0], [3.2, 4.0], [5.9, 3.9]])
    outside = paths[0].contains_points([[6.7, 4.5], [2.0, 4.0], [6.2, 4.6]])  # last: in the notch
    assert inside.all() and not outside.any()
    sc = iapf.Scenario(name="L", world=world, start=(1.5, 4.0), goal=(8.5, 4.0))
    _png_shape(plots.case_figure(sc, _runs(sc), tmp_path / "L.png"))


def test_draw_result_marks_start_goal_and_traps() -> None:
    sc = iapf.load_scenario("u-trap")
    res = iapf.plan(sc, "apf")
    assert res.trap_events
    ax = Figure().add_subplot()
    plots.draw_result(ax, res, color="red", label="Classic APF", goal=sc.goal)
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    assert set(lines) == {"Classic APF (trapped)", "Start", "Goal", "Trap detected"}
    assert np.allclose(lines["Start"].get_xydata(), [sc.start])
    assert np.allclose(lines["Goal"].get_xydata(), [sc.goal])
    assert np.allclose(lines["Trap detected"].get_xydata(), [res.trap_events[-1].xy])
    assert lines["Trap detected"].get_marker() == "x"
    assert len(lines["Classic APF (trapped)"].get_xydata()) == len(res.path)


def test_bad_arguments() -> None:
    ax = Figure().add_subplot()
    with pytest.raises(ValueError, match="influence must be a distance > 0"):
        plots.draw_world(ax, iapf.ShapeWorld((4.0, 4.0)), influence=0.0)
    with pytest.raises(ValueError, match="at least one run"):
        plots.case_figure(iapf.load_scenario("gnron"), {}, "unused.png")


def test_import_iapf_does_not_import_matplotlib() -> None:
    code = "import iapf, sys; assert 'matplotlib' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_figures_need_no_pyplot(tmp_path: Path) -> None:
    out = str(tmp_path / "g.png")
    code = (
        "import sys, iapf; from iapf import plots; sc = iapf.load_scenario('gnron'); "
        f"plots.comparison_figure(sc, {{'apf': iapf.plan(sc, 'apf')}}, {out!r}); "
        "assert 'matplotlib.pyplot' not in sys.modules"
    )
    # a GUI backend that cannot start here: only pyplot would try to
    env = {**os.environ, "MPLBACKEND": "qtagg", "DISPLAY": ""}
    subprocess.run([sys.executable, "-c", code], check=True, env=env)
    assert (tmp_path / "g.png").is_file()
