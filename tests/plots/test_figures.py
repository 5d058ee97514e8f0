"""Map, field and animation figures: files of the right type, grid worlds, the GNRON field."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import iapf

pytest.importorskip("matplotlib")
from matplotlib.image import imread  # noqa: E402
from PIL import Image  # noqa: E402

from iapf import plots  # noqa: E402
from iapf.plots.animation import frame_indices, step_targets  # noqa: E402


def _grid_scenario() -> iapf.Scenario:
    """A 16 x 12 grid of 0.5 m cells, origin (1, 2); ``#`` is blocked, row 0 on top."""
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
        name="grid", world=world, start=(2.0, 5.0), goal=(8.5, 5.0), robot=iapf.Robot(radius=0.2)
    )


def _png(path: Path) -> tuple[int, ...]:
    assert path.is_file() and path.stat().st_size > 10_000
    return imread(path).shape


def _no_temp_files(folder: Path) -> None:
    assert not [p.name for p in folder.iterdir() if ".tmp" in p.name]


@pytest.mark.parametrize("name", ["u-trap", "grid"])
def test_show_figure_writes_a_png(tmp_path: Path, name: str) -> None:
    sc = _grid_scenario() if name == "grid" else iapf.builtin(name)
    out = plots.show_figure(sc, tmp_path / "sub" / "map.png", inflation=0.2)
    assert out == tmp_path / "sub" / "map.png"
    rows, cols, channels = _png(out)
    assert channels in (3, 4) and rows > 300 and cols > 300
    _no_temp_files(out.parent)


def test_show_figure_rejects_a_negative_inflation(tmp_path: Path) -> None:
    with pytest.raises(iapf.ParameterError, match=r"inflation must be a distance >= 0.*-1"):
        plots.show_figure(iapf.builtin("gnron"), tmp_path / "m.png", inflation=-1.0)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("name", ["gnron", "grid"])
def test_field_figure_writes_a_png(tmp_path: Path, name: str) -> None:
    sc = _grid_scenario() if name == "grid" else iapf.builtin(name)
    out = plots.field_figure(sc, tmp_path / "field.png", target=(6.0, 4.5), resolution=0.25)
    rows, cols, _ = _png(out)
    assert cols > rows  # two panels side by side
    _no_temp_files(tmp_path)


def test_field_figure_rejects_a_bad_resolution(tmp_path: Path) -> None:
    with pytest.raises(iapf.ParameterError, match="resolution must be > 0, got 0"):
        plots.field_figure(iapf.builtin("gnron"), tmp_path / "f.png", resolution=0)


def _gnron_minimum(cfg: iapf.APFConfig) -> tuple[float, float]:
    sc = iapf.builtin("gnron")  # goal (10, 4); obstacle face at x = 10.3
    xs = np.round(np.arange(8.0, 10.3, 0.05), 10)
    ys = np.round(np.arange(3.0, 5.0001, 0.05), 10)
    u = plots.potential_grid(sc, cfg, sc.goal, xs, ys)
    assert u.shape == (len(ys), len(xs))
    row, col = np.unravel_index(np.nanargmin(u), u.shape)
    return float(xs[col]), float(ys[row])


def test_improved_potential_has_its_minimum_at_the_goal() -> None:
    assert _gnron_minimum(iapf.IAPFConfig()) == (10.0, 4.0)


def test_classic_potential_has_its_minimum_short_of_the_goal() -> None:
    # 25 (10 - x) = 8 (1/d - 1/1.5) / d**2 with d = 10.3 - x: x ~ 9.55, 0.45 m short (GNRON)
    x, y = _gnron_minimum(iapf.APFConfig())
    assert y == 4.0 and 9.4 <= x <= 9.7


def test_potential_grid_values_and_mask() -> None:
    sc = iapf.builtin("gnron")
    cfg = iapf.APFConfig()
    u = plots.potential_grid(sc, cfg, sc.goal, np.array([5.0, 10.8]), np.array([4.0]))
    # (5, 4): 5 m from the goal, nothing within rho0: xi * 25 / 2; (10.8, 4) is inside
    assert u[0, 0] == pytest.approx(0.5 * 25.0 * 25.0)
    assert np.isnan(u[0, 1])
    # at 0.5 m from the face: Khatib's term is added, eq. 1 scales it by rho_g**2
    p = np.array([9.8, 4.0])
    classic = plots.potential_grid(sc, cfg, (9.0, 4.0), p[:1], p[1:])[0, 0]
    improved = plots.potential_grid(sc, iapf.IAPFConfig(), (9.0, 4.0), p[:1], p[1:])[0, 0]
    rep = 0.5 * 8.0 * (1 / 0.5 - 1 / 1.5) ** 2
    att = 0.5 * 25.0 * 0.8**2
    assert classic == pytest.approx(att + rep)
    assert improved == pytest.approx(att + rep * 0.8**2)


@pytest.mark.parametrize("name", ["gnron", "grid"])
def test_animate_writes_a_gif(tmp_path: Path, name: str) -> None:
    sc = _grid_scenario() if name == "grid" else iapf.builtin(name)
    result = iapf.plan(sc, "iapf")
    out = plots.animate(sc, result, tmp_path / "run.gif", fps=10, max_frames=6)
    assert out.stat().st_size > 0
    with Image.open(out) as gif:
        assert gif.format == "GIF"
        assert 1 < gif.n_frames <= 6
    _no_temp_files(tmp_path)


def test_animate_keeps_short_runs_whole(tmp_path: Path) -> None:
    sc = iapf.builtin("gnron")
    result = iapf.plan(sc, "apf")
    out = plots.animate(sc, result, tmp_path / "apf.gif", max_frames=1000)
    with Image.open(out) as gif:
        assert gif.n_frames == len(result.path)


def test_animate_mp4_without_ffmpeg_is_a_parameter_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(shutil, "which", lambda name: None)
    sc = iapf.builtin("gnron")
    with pytest.raises(iapf.ParameterError, match=r"ffmpeg.*\.gif"):
        plots.animate(sc, iapf.plan(sc, "apf"), tmp_path / "run.mp4")
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"path": "run.avi"}, "must end in '.gif' or '.mp4', got '.avi'"),
        ({"fps": 0}, "fps must be an integer >= 1, got 0"),
        ({"max_frames": 0}, "max_frames must be an integer >= 1, got 0"),
    ],
)
def test_animate_rejects_bad_options(tmp_path: Path, kwargs: dict, message: str) -> None:
    sc = iapf.builtin("gnron")
    options = {"path": "run.gif", **kwargs}
    path = tmp_path / options.pop("path")
    with pytest.raises(iapf.ParameterError, match=message):
        plots.animate(sc, iapf.plan(sc, "apf"), path, **options)
    assert not list(tmp_path.iterdir())


def test_frame_indices_keep_both_ends() -> None:
    assert frame_indices(10, 4).tolist() == [0, 3, 6, 9]
    assert frame_indices(3, 300).tolist() == [0, 1, 2]


def test_step_targets_follow_the_target_index() -> None:
    sc = iapf.builtin("u-trap")
    result = iapf.plan(sc, "iapf")
    aims = step_targets(sc, result)
    assert aims.shape == result.path.shape
    index = result.target_index
    assert np.array_equal(aims[:-1][index >= 0], result.targets[index[index >= 0]])
    assert np.allclose(aims[-1], sc.goal)  # the run ends attracted to the goal
