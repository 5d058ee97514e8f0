"""Figures of worlds and planning runs: the classic APF beside the IAPF (the paper's Fig. 5).

A leaf module: nothing in the package imports it, and it imports matplotlib only inside
its functions, so ``import iapf`` stays light. Figures are drawn on a bare
:class:`matplotlib.figure.Figure` with the Agg canvas: no display, no pyplot state.
"""

from __future__ import annotations

import os
import textwrap
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from .grid import OccupancyGrid
from .gridworld import GridWorld
from .planners import PLANNERS
from .result import PlanResult
from .scenarios.scenario import Scenario
from .shapes import ShapeWorld
from .status import Status
from .world import World

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["case_figure", "comparison_figure", "draw_result", "draw_world"]

"""How each method is named in titles and legends."""

METHOD_COLORS = {"apf": "#d62728", "iapf": "#1f5fb4", "astar": "#6a3d9a"}
OBSTACLE_COLOR = "#474747"
ZONE_COLOR = "#fbe2b8"  # opaque on white, so overlapping zones do not darken each other
TARGET_COLOR = "#1a9641"
TRAP_COLOR = "#e00000"
DPI = 150
PANEL_WIDTH = 5.6  # inches, one panel of a side-by-side figure
_ORDER = ("apf", "iapf", "astar")

Vec = NDArray[np.float64]


# -- the world ------------------------------------------------------------------------------


def draw_world(ax: Axes, world: World, *, influence: float | None = None) -> None:
    """Draw the obstacles (dark grey), the floor outline and optionally the influence zones.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    world : World
        A :class:`~iapf.shapes.ShapeWorld` (exact outlines; its border walls appear as the
        floor outline) or a :class:`~iapf.gridworld.GridWorld` (the occupancy image, origin
        and resolution honoured). Any other world is rasterised at 0.1 m.
    influence : float, optional
        ``rho0``, metres: shade every point within this distance of an obstacle (the
        border walls excepted).

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from iapf.scenarios import builtin
    >>> ax = Figure().add_subplot()
    >>> draw_world(ax, builtin("u-trap").world, influence=1.5)
    >>> [float(v) for v in ax.get_xlim()], len(ax.patches)  # 3 obstacles, 3 zones
    ([0.0, 20.0], 6)
    """
    if influence is not None and not (np.isfinite(influence) and influence > 0):
        raise ValueError(f"influence must be a distance > 0 or None, got {influence}")
    if isinstance(world, ShapeWorld):
        _draw_shapes(ax, world, influence)
    elif isinstance(world, GridWorld):
        _draw_grid(ax, world.grid, influence)
    else:
        _draw_grid(ax, world.occupancy(0.1, 0.0), influence)
    x0, y0, x1, y1 = world.bounds
    ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="black", lw=1.4, zorder=3)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")


def _draw_shapes(ax: Axes, world: ShapeWorld, influence: float | None) -> None:
    """Filled outlines of the user obstacles, and their buffers by ``influence``."""
    from matplotlib.patches import Polygon

    outlines = world.outlines()[: world.user_obstacle_count]
    if influence is not None:
        for verts in outlines:
            if _is_convex(verts):
                ax.add_patch(
                    Polygon(
                        _convex_buffer(verts, influence),
                        closed=True,
                        facecolor=ZONE_COLOR,
                        edgecolor="none",
                        zorder=1,
                    )
                )
            else:
                _contour_buffer(ax, verts, influence)
    for verts in outlines:
        ax.add_patch(
            Polygon(
                verts, closed=True, facecolor=OBSTACLE_COLOR, edgecolor="#1e1e1e", lw=0.6, zorder=2
            )
        )


def _is_convex(verts: Vec) -> bool:
    """Whether the simple polygon ``verts`` (either orientation) is convex."""
    e = np.roll(verts, -1, axis=0) - verts
    cross = e[:, 0] * np.roll(e[:, 1], -1) - e[:, 1] * np.roll(e[:, 0], -1)
    return bool(np.all(cross >= -1e-12) or np.all(cross <= 1e-12))


def _convex_buffer(verts: Vec, radius: float, arc_points: int = 64) -> Vec:
    """Outline of a convex polygon grown by ``radius`` (its Minkowski sum with a disc)."""
    from scipy.spatial import ConvexHull

    angles = np.linspace(0.0, 2 * np.pi, arc_points, endpoint=False)
    circle = radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    pts = (verts[:, None, :] + circle[None, :, :]).reshape(-1, 2)
    return np.asarray(pts[ConvexHull(pts).vertices], dtype=np.float64)


def _contour_buffer(ax: Axes, verts: Vec, radius: float, samples: int = 300) -> None:
    """Fill the points within ``radius`` of a non-convex polygon, by a distance contour."""
    from matplotlib.path import Path as MplPath

    lo = verts.min(axis=0) - 1.2 * radius
    hi = verts.max(axis=0) + 1.2 * radius
    step = float((hi - lo).max()) / samples
    xs = np.arange(lo[0], hi[0] + step, step)
    ys = np.arange(lo[1], hi[1] + step, step)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    dist = _distance_to_edges(pts, verts)
    dist[MplPath(verts).contains_points(pts)] = 0.0
    ax.contourf(
        gx, gy, dist.reshape(gx.shape), levels=[-1.0, radius], colors=[ZONE_COLOR], zorder=1
    )


def _distance_to_edges(pts: Vec, verts: Vec) -> Vec:
    """Distance from each of ``pts`` (P, 2) to the closed outline ``verts`` (V, 2)."""
    best = np.full(len(pts), np.inf)
    for a, b in zip(verts, np.roll(verts, -1, axis=0), strict=True):  # O(P) memory per edge
        ab = b - a
        t = np.clip((pts - a) @ ab / float(ab @ ab), 0.0, 1.0)
        gap = pts - (a + t[:, None] * ab)
        best = np.minimum(best, np.hypot(gap[:, 0], gap[:, 1]))
    return best


def _draw_grid(ax: Axes, grid: OccupancyGrid, influence: float | None) -> None:
    """The occupancy as an image; free cells within ``influence`` of a blocked one shaded."""
    from matplotlib.colors import to_rgba

    occ = grid.occupied
    rgba = np.zeros((*occ.shape, 4))
    if influence is not None and occ.any():
        zone = _grid_zone(occ, grid.resolution, influence) & ~occ
        rgba[zone] = to_rgba(ZONE_COLOR)
    rgba[occ] = to_rgba(OBSTACLE_COLOR)
    x0, y0, x1, y1 = grid.bounds
    # row 0 is the top of the map, as in an image
    ax.imshow(rgba, extent=(x0, x1, y0, y1), origin="upper", interpolation="nearest", zorder=1)


def _grid_zone(occ: NDArray[np.bool_], resolution: float, influence: float) -> NDArray[np.bool_]:
    """Cells whose centre lies within ``influence`` of a blocked square (map edge excepted)."""
    k = int(np.ceil(influence / resolution + 0.5))
    off = np.arange(-k, k + 1)
    di, dj = np.meshgrid(off, off, indexing="ij")
    gap = np.hypot(np.maximum(np.abs(di) - 0.5, 0), np.maximum(np.abs(dj) - 0.5, 0))
    grown = ndimage.binary_dilation(occ, structure=gap * resolution <= influence)
    return np.asarray(grown, dtype=bool)


# -- a run ----------------------------------------------------------------------------------


def draw_result(
    ax: Axes,
    result: PlanResult,
    *,
    color: str,
    label: str,
    goal: tuple[float, float] | None = None,
) -> None:
    """Draw a run: its trajectory, start (circle), goal (star) and detected traps (red crosses).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    result : PlanResult
    color : str
        Colour of the trajectory.
    label : str
        Legend name of the method; the run's status is appended.
    goal : (float, float), optional
        Where to draw the goal; by default the run's last target (none for the classic APF).

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from iapf import plan
    >>> from iapf.scenarios import builtin
    >>> ax = Figure().add_subplot()
    >>> draw_result(ax, plan(builtin("gnron"), "apf"), color="red", label="Classic APF")
    >>> ax.get_legend_handles_labels()[1][:2]
    ['Classic APF (trapped)', 'Start']
    """
    _draw_run(ax, result, color, f"{label} ({result.status.value})", goal)


def _draw_run(
    ax: Axes,
    result: PlanResult,
    color: str,
    legend: str,
    goal: tuple[float, float] | None,
    width: float = 1.5,
) -> None:
    """:func:`draw_result` with the legend text of the trajectory given whole."""
    path = result.path
    dots = result.method != "astar"  # A* paths step cell by cell: dots would merge
    # gid marks the trajectories, so that the legend can list them last
    ax.plot(
        path[:, 0],
        path[:, 1],
        "-",
        color=color,
        lw=width,
        zorder=5,
        label=legend,
        marker="o" if dots else "",
        ms=2.4 + 0.4 * (width - 1.5),
        alpha=1.0 if width <= 1.5 else 0.7,
        gid="trajectory",
    )
    ax.plot(*path[0], "o", ms=8, mfc="white", mec="black", mew=1.3, zorder=7, label="Start")
    if goal is None and len(result.targets):
        goal = (float(result.targets[-1, 0]), float(result.targets[-1, 1]))
    if goal is not None:
        ax.plot(*goal, "*", ms=15, mfc="#ffd21f", mec="black", mew=0.9, zorder=7, label="Goal")
    if result.trap_events:
        xy = np.array([e.xy for e in result.trap_events])
        ax.plot(
            xy[:, 0],
            xy[:, 1],
            "x",
            color=TRAP_COLOR,
            ms=11,
            mew=2.6,
            zorder=8,
            label="Trap detected",
        )
    if result.status is Status.COLLIDED:
        ax.plot(*path[-1], "X", ms=11, mfc=TRAP_COLOR, mec="black", zorder=8, label="Collision")


def _draw_reference(ax: Axes, result: PlanResult) -> None:
    """The A* path the targets came from: thin, dashed, grey."""
    ref = result.reference_path
    if ref is not None and len(ref) > 1 and result.method != "astar":
        ax.plot(
            ref[:, 0], ref[:, 1], "--", color="0.35", lw=1.0, zorder=4, label="A* reference path"
        )


def _draw_targets(ax: Axes, result: PlanResult, goal: tuple[float, float]) -> None:
    """Intermediate targets as numbered green triangles (the goal, last, has its star)."""
    targets = result.targets
    if len(targets) and np.allclose(targets[-1], goal):
        targets = targets[:-1]
    if not len(targets):
        return
    ax.plot(
        targets[:, 0],
        targets[:, 1],
        "^",
        ms=7.5,
        mfc=TARGET_COLOR,
        mec="#0b4d1e",
        mew=0.8,
        zorder=6,
        label="Intermediate targets",
    )
    for i, (x, y) in enumerate(targets, start=1):
        ax.annotate(
            str(i),
            (x, y),
            xytext=(4, 3),
            textcoords="offset points",
            fontsize=7,
            color="#0b4d1e",
            zorder=9,
        )


def _title(result: PlanResult, label: str) -> str:
    """``"IAPF — reached (119 steps, clearance 0.70 m)"``."""
    m = result.metrics
    size = f"{m.path_length:.1f} m" if result.method == "astar" else f"{m.steps} steps"
    detail = f", clearance {m.min_clearance:.2f} m" if result.status is Status.REACHED else ""
    return f"{label} — {result.status.value} ({size}{detail})"


def _label(method: str) -> str:
    return PLANNERS[method].label if method in PLANNERS else method


def _color(method: str) -> str:
    return METHOD_COLORS.get(method, "black")


# -- figures --------------------------------------------------------------------------------


def comparison_figure(
    scenario: Scenario, results: Mapping[str, PlanResult], path: str | os.PathLike[str]
) -> Path:
    """One panel per run, side by side (classic APF left, IAPF right), saved as a PNG.

    Each panel shows the world with its influence zones, the A* reference path and the
    intermediate targets of the run (when it has them), and the trajectory; its title
    gives the status, the steps and, when reached, the clearance.

    Parameters
    ----------
    scenario : Scenario
    results : mapping of method name to PlanResult
        e.g. ``{"apf": ..., "iapf": ...}``; known methods are ordered apf, iapf, astar.
    path : path-like
        Where to write the PNG (parent directories are created).

    Returns
    -------
    pathlib.Path
        ``path``.

    Examples
    --------
    >>> import tempfile
    >>> from iapf import plan
    >>> from iapf.scenarios import builtin
    >>> sc = builtin("gnron")
    >>> runs = {m: plan(sc, m) for m in ("apf", "iapf")}
    >>> comparison_figure(sc, runs, Path(tempfile.mkdtemp()) / "gnron.png").name
    'gnron.png'
    """
    runs = _ordered(results)
    with _style():
        fig = _new_figure(scenario.world, len(runs), PANEL_WIDTH)
        axes = fig.subplots(1, len(runs), squeeze=False)[0]
        for ax, (method, result) in zip(axes, runs, strict=True):
            _run_panel(ax, scenario, result, _label(method))
        for ax in axes[1:]:
            ax.set_ylabel("")
        fig.suptitle(f"Scenario “{scenario.name}”", fontweight="bold")
        _legend(fig, axes, _influence(runs))
        return _save(fig, path)


def _run_panel(ax: Axes, scenario: Scenario, result: PlanResult, label: str) -> None:
    draw_world(ax, scenario.world, influence=float(result.config.rho0))
    _draw_reference(ax, result)
    _draw_targets(ax, result, scenario.goal)
    draw_result(ax, result, color=_color(result.method), label=label, goal=scenario.goal)
    ax.set_title(_title(result, label))
    _axis_labels(ax)


def case_figure(
    scenario: Scenario, results: Mapping[str, PlanResult], path: str | os.PathLike[str]
) -> Path:
    """One problem case: every run overlaid on one panel (classic red, IAPF blue), as a PNG.

    The panel shows the world with its influence zones, the A* reference path and the
    targets of the runs that have them, and each trajectory (earlier ones wider, so that
    coinciding stretches stay visible); the scenario's description is the subtitle.

    Parameters
    ----------
    scenario : Scenario
    results : mapping of method name to PlanResult
    path : path-like
        Where to write the PNG (parent directories are created).

    Returns
    -------
    pathlib.Path
        ``path``.

    Examples
    --------
    >>> import tempfile
    >>> from iapf import plan
    >>> from iapf.scenarios import builtin
    >>> sc = builtin("u-trap")
    >>> runs = {m: plan(sc, m) for m in ("apf", "iapf")}
    >>> case_figure(sc, runs, Path(tempfile.mkdtemp()) / "u.png").suffix
    '.png'
    """
    runs = _ordered(results)
    x0, y0, x1, y1 = scenario.world.bounds
    width = 7.0 if (y1 - y0) / (x1 - x0) > 0.6 else 1.35 * PANEL_WIDTH
    with _style():
        fig = _new_figure(scenario.world, 1, width)
        ax = fig.add_subplot()
        draw_world(ax, scenario.world, influence=_influence(runs))
        for i, (method, result) in enumerate(runs):
            _draw_reference(ax, result)
            _draw_targets(ax, result, scenario.goal)
            _draw_run(
                ax,
                result,
                _color(method),
                _title(result, _label(method)),
                scenario.goal,
                width=1.5 + 1.6 * (len(runs) - 1 - i),
            )
        _axis_labels(ax)
        fig.suptitle(f"Scenario “{scenario.name}”", fontweight="bold")
        if scenario.description:
            text = textwrap.fill(scenario.description, int(13 * width))
            ax.set_title(text, fontsize=9, style="italic")
        _legend(fig, [ax], _influence(runs))
        return _save(fig, path)


def _ordered(results: Mapping[str, PlanResult]) -> list[tuple[str, PlanResult]]:
    """Known methods first (apf, iapf, astar), then the rest as given."""
    if not results:
        raise ValueError("results must hold at least one run, got an empty mapping")
    rank = {m: i for i, m in enumerate(_ORDER)}
    return sorted(results.items(), key=lambda kv: rank.get(kv[0], len(_ORDER)))


def _influence(runs: list[tuple[str, PlanResult]]) -> float:
    """``rho0`` of the field runs (the first one's when they differ); 1.5 m for A* alone."""
    for method, result in runs:
        if method != "astar" and hasattr(result.config, "rho0"):
            return float(result.config.rho0)
    return float(getattr(runs[0][1].config, "rho0", 1.5))


def _new_figure(world: World, ncols: int, width: float) -> Figure:
    """A bare Agg figure: ``ncols`` panels ``width`` inches wide that keep the world's aspect."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    x0, y0, x1, y1 = world.bounds
    height = max(width * (y1 - y0) / (x1 - x0), 1.6) + 1.8  # titles and the legend
    fig = Figure(figsize=(width * ncols, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _style() -> Any:
    """Font sizes for print; matplotlib's global settings are restored on exit."""
    import matplotlib

    return matplotlib.rc_context(
        {
            "font.size": 9.5,
            "axes.titlesize": 10.5,
            "axes.labelsize": 9.5,
            "legend.fontsize": 9,
            "xtick.labelsize": 8.5,
            "ytick.labelsize": 8.5,
        }
    )


def _axis_labels(ax: Axes) -> None:
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _legend(fig: Figure, axes: Any, influence: float) -> None:
    """One legend below all panels: the world's swatches, markers, then the trajectories."""
    from matplotlib.patches import Patch

    handles: list[Any] = [
        Patch(facecolor=OBSTACLE_COLOR, edgecolor="#1e1e1e", label="Obstacle"),
        Patch(
            facecolor=ZONE_COLOR,
            edgecolor="#d9b98a",
            label=rf"Influence zone ($\rho_0$ = {influence:g} m)",
        ),
    ]
    seen = {h.get_label() for h in handles}
    for ax in axes:
        for h, text in zip(*ax.get_legend_handles_labels(), strict=True):
            if text not in seen:
                seen.add(text)
                handles.append(h)
    handles.sort(key=lambda h: h.get_gid() == "trajectory")  # stable: trajectories last
    fig.legend(handles=handles, loc="outside lower center", ncols=3, frameon=False)


def _save(fig: Figure, path: str | os.PathLike[str]) -> Path:
    """Write ``fig`` as a PNG atomically: a failed save leaves no half-written file."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    # a sibling name, so the rename is atomic and the file gets the usual permissions
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    try:
        fig.savefig(
            tmp, dpi=DPI, format="png", facecolor="white", bbox_inches="tight", pad_inches=0.08
        )
        os.replace(tmp, out)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return out
