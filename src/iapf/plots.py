"""Figures of worlds and planning runs: the classic APF beside the IAPF (the paper's Fig. 5).

A leaf module: nothing in the package imports it, and it imports matplotlib only inside
its functions, so ``import iapf`` stays light. Figures are drawn on a bare
:class:`matplotlib.figure.Figure` with the Agg canvas: no display, no pyplot state.
"""

from __future__ import annotations

import os
import shutil
import textwrap
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from .config import APFConfig, IAPFConfig
from .errors import ParameterError
from .fields import classic_repulsive_potential, improved_repulsive_potential
from .grid import OccupancyGrid
from .gridworld import GridWorld, dilate
from .planners import PLANNERS, default_config
from .result import PlanResult
from .scenarios.scenario import Scenario
from .shapes import ShapeWorld
from .status import Status
from .world import World

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "animate",
    "case_figure",
    "comparison_figure",
    "draw_result",
    "draw_world",
    "field_figure",
    "potential_grid",
    "show_figure",
]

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


def _contour_buffer(
    ax: Axes, verts: Vec, radius: float, samples: int = 300, color: str = ZONE_COLOR
) -> None:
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
    ax.contourf(gx, gy, dist.reshape(gx.shape), levels=[-1.0, radius], colors=[color], zorder=1)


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


# -- the map as the planner sees it ---------------------------------------------------------

INFLATED_COLOR = "#f4c2bb"
INFLATED_EDGE = "#c0392b"


def show_figure(
    scenario: Scenario, path: str | os.PathLike[str], *, inflation: float | None = None
) -> Path:
    """The map of a scenario as a PNG: obstacles, their inflation by the robot, start and goal.

    The band around every obstacle (and along the floor's edge) that the robot's centre
    cannot enter is shaded: the obstacles grown by the robot radius plus ``inflation``.
    A shape world shows the exact buffered outlines, a grid world the dilated cells
    (:func:`iapf.gridworld.dilate`).

    Parameters
    ----------
    scenario : Scenario
    path : path-like
        Where to write the PNG (parent directories are created).
    inflation : float, optional
        Extra margin beyond the robot radius, metres (e.g. the A* ``clearance_margin``).

    Returns
    -------
    pathlib.Path
        ``path``.

    Examples
    --------
    >>> import tempfile
    >>> from iapf.scenarios import builtin
    >>> show_figure(builtin("u-trap"), Path(tempfile.mkdtemp()) / "map.png", inflation=0.2).name
    'map.png'
    """
    margin = 0.0 if inflation is None else float(inflation)
    if not (np.isfinite(margin) and margin >= 0):
        raise ParameterError(f"inflation must be a distance >= 0 or None, got {inflation}")
    radius = float(scenario.robot.radius)
    with _style():
        fig = _new_figure(scenario.world, 1, _single_width(scenario.world))
        ax = fig.add_subplot()
        draw_world(ax, scenario.world)
        if radius + margin > 0:
            _draw_inflated(ax, scenario.world, radius + margin)
        _draw_endpoints(ax, scenario)
        _axis_labels(ax)
        x0, y0, x1, y1 = scenario.world.bounds
        ax.set_title(
            f"Scenario “{scenario.name}” — {x1 - x0:g} m × {y1 - y0:g} m, "
            f"robot radius {radius:g} m",
            fontweight="bold",
        )
        _map_legend(fig, ax, radius, margin)
        return _save(fig, path)


def _single_width(world: World) -> float:
    """Width in inches of a one-panel figure: tall maps narrower, wide maps wider."""
    x0, y0, x1, y1 = world.bounds
    return 7.0 if (y1 - y0) / (x1 - x0) > 0.6 else 1.35 * PANEL_WIDTH


def _draw_inflated(ax: Axes, world: World, grow: float) -> None:
    """Shade the points within ``grow`` of an obstacle or of the floor's edge."""
    from matplotlib.colors import to_rgba
    from matplotlib.patches import Polygon, Rectangle

    if isinstance(world, ShapeWorld):
        for verts in world.outlines()[: world.user_obstacle_count]:
            if _is_convex(verts):
                ax.add_patch(
                    Polygon(
                        _convex_buffer(verts, grow),
                        closed=True,
                        facecolor=INFLATED_COLOR,
                        edgecolor="none",
                        zorder=1,
                    )
                )
            else:
                _contour_buffer(ax, verts, grow, color=INFLATED_COLOR)
        x0, y0, x1, y1 = world.bounds
        w, h = x1 - x0, y1 - y0
        for x, y, bw, bh in (
            (x0, y0, w, grow),
            (x0, y1 - grow, w, grow),
            (x0, y0, grow, h),
            (x1 - grow, y0, grow, h),
        ):
            ax.add_patch(Rectangle((x, y), bw, bh, facecolor=INFLATED_COLOR, lw=0, zorder=1))
        return
    base = world.grid if isinstance(world, GridWorld) else world.occupancy(0.1, 0.0)
    grown = dilate(base, grow).occupied & ~base.occupied
    rgba = np.zeros((*grown.shape, 4))
    rgba[grown] = to_rgba(INFLATED_COLOR)
    x0, y0, x1, y1 = base.bounds
    ax.imshow(rgba, extent=(x0, x1, y0, y1), origin="upper", interpolation="nearest", zorder=1.5)


def _draw_endpoints(ax: Axes, scenario: Scenario) -> None:
    """Start (white circle) and goal (yellow star), as in the run figures."""
    ax.plot(*scenario.start, "o", ms=8, mfc="white", mec="black", mew=1.3, zorder=7, label="Start")
    ax.plot(*scenario.goal, "*", ms=15, mfc="#ffd21f", mec="black", mew=0.9, zorder=7, label="Goal")


def _map_legend(fig: Figure, ax: Axes, radius: float, margin: float) -> None:
    from matplotlib.patches import Patch

    grown = f"robot radius {radius:g} m" + (f" + margin {margin:g} m" if margin else "")
    handles: list[Any] = [Patch(facecolor=OBSTACLE_COLOR, edgecolor="#1e1e1e", label="Obstacle")]
    if radius + margin > 0:
        handles.append(
            Patch(
                facecolor=INFLATED_COLOR,
                edgecolor=INFLATED_EDGE,
                ls="--",
                label=f"Inflated by {grown}",
            )
        )
    handles += ax.get_legend_handles_labels()[0]
    fig.legend(handles=handles, loc="outside lower center", ncols=4, frameon=False)


# -- potentials and forces ------------------------------------------------------------------

FIELD_TITLES = {"apf": "Classic APF", "iapf": "Improved APF (eq. 1–3)"}
MINIMUM_COLOR = "#ff2fd0"
FIELD_SAMPLES = 120  # potential samples along the longer side of the map
ARROWS = 24  # force arrows along the longer side


def potential_grid(
    scenario: Scenario,
    cfg: APFConfig,
    target: tuple[float, float] | Vec,
    xs: Vec,
    ys: Vec,
) -> NDArray[np.float64]:
    """Total potential ``U_att + sum U_rep`` of a method at every point of a grid.

    ``U_att = xi rho_g**2 / 2`` attracts to ``target``; every obstacle with
    ``rho <= rho0`` adds Khatib's ``eta (1/rho - 1/rho0)**2 / 2`` (an :class:`APFConfig`)
    or eq. 1, that times ``rho_g**n`` (an :class:`IAPFConfig`; ``rho_g`` measured to
    ``target``, or to the goal when ``cfg.rho_g_reference == "goal"``). ``rho`` is the
    distance from the robot's boundary, so obstacles are inflated by its radius.

    Parameters
    ----------
    scenario : Scenario
    cfg : APFConfig or IAPFConfig
    target : (float, float)
        The attraction point, metres.
    xs, ys : (W,) and (H,) float64
        Sample coordinates, metres.

    Returns
    -------
    (H, W) float64
        ``U[i, j]`` at ``(xs[j], ys[i])``; NaN where the robot would overlap an obstacle.

    Examples
    --------
    >>> from iapf import APFConfig, IAPFConfig
    >>> from iapf.scenarios import builtin
    >>> sc = builtin("gnron")  # goal (10, 4), 0.3 m in front of an obstacle
    >>> xs, ys = np.linspace(9.0, 10.2, 13), np.array([4.0])
    >>> [float(xs[np.nanargmin(potential_grid(sc, c, sc.goal, xs, ys))])
    ...  for c in (APFConfig(), IAPFConfig())]  # classic: short of the goal
    [9.6, 10.0]
    """
    xs, ys = np.asarray(xs, np.float64).ravel(), np.asarray(ys, np.float64).ravel()
    aim = np.asarray(target, np.float64).reshape(2)
    imp = cfg if isinstance(cfg, IAPFConfig) else None
    ref = np.asarray(scenario.goal) if imp and imp.rho_g_reference == "goal" else aim
    gx, gy = np.meshgrid(xs, ys)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    radius = float(scenario.robot.radius)
    u = 0.5 * cfg.xi * np.sum((pts - aim) ** 2, axis=1)  # attractive_potential, vectorised
    for i, p in enumerate(pts):
        rho = scenario.world.nearest(p, reach=cfg.rho0 + radius).distance - radius
        if not rho.size:
            continue
        if rho.min() <= 0.0:
            u[i] = np.nan
        elif imp is not None:
            u[i] += improved_repulsive_potential(rho, p, ref, imp.eta, imp.rho0, imp.n)
        else:
            u[i] += classic_repulsive_potential(rho, cfg.eta, cfg.rho0)
    return u.reshape(gx.shape)


def field_figure(
    scenario: Scenario,
    path: str | os.PathLike[str],
    *,
    target: tuple[float, float] | None = None,
    resolution: float | None = None,
) -> Path:
    """The potential and force fields of both methods side by side, as a PNG.

    Each panel shows the total potential as a heat map (``log10(1 + U)``, the colour
    scale topped at the largest attraction on the floor, so that the repulsive zones
    saturate and both panels share one scale) with contour lines, its local minima
    (magenta rings), and the direction of the resultant force
    (:func:`iapf.simulate.resultant_force`) as arrows whose length grows with the log of
    its magnitude. The classic field attracts to the
    goal; the improved one to ``target`` (default the goal), with the tangential
    redirection of eq. 2 that carries the robot round obstacles. The scenario's planner
    overrides apply to both.

    Parameters
    ----------
    scenario : Scenario
    path : path-like
        Where to write the PNG (parent directories are created).
    target : (float, float), optional
        The improved field's attraction point (an intermediate target), metres.
    resolution : float, optional
        Spacing of the potential samples, metres; default: the longer side / 120.

    Returns
    -------
    pathlib.Path
        ``path``.

    Examples
    --------
    >>> import tempfile
    >>> from iapf.scenarios import builtin
    >>> field_figure(builtin("gnron"), Path(tempfile.mkdtemp()) / "field.png").suffix
    '.png'
    """
    goal = np.asarray(scenario.goal, np.float64)
    aim = goal if target is None else _xy("target", target)
    xs, ys = _sample_axes(scenario.world, resolution)
    with _style():
        fig = _new_figure(scenario.world, 2, PANEL_WIDTH + 0.9)  # room for the colour bars
        axes = fig.subplots(1, 2, squeeze=False)[0]
        configs = {m: default_config(m, dict(scenario.planner)) for m in ("apf", "iapf")}
        top = max(
            _attraction_ceiling(scenario.world, configs["apf"], goal),
            _attraction_ceiling(scenario.world, configs["iapf"], aim),
        )
        for ax, (method, cfg) in zip(axes, configs.items(), strict=True):
            point = goal if method == "apf" else aim
            _field_panel(fig, ax, scenario, cfg, point, (xs, ys), top)
            ax.set_title(FIELD_TITLES[method])
        axes[1].set_ylabel("")
        if target is not None:
            axes[1].plot(
                *aim,
                "^",
                ms=10,
                mfc=TARGET_COLOR,
                mec="black",
                mew=1.0,
                zorder=8,
                label="Target (improved field)",
            )
        fig.suptitle(f"Potential and force fields — scenario “{scenario.name}”", fontweight="bold")
        _field_legend(fig, axes)
        return _save(fig, path)


def _xy(name: str, value: Any) -> Vec:
    arr = np.asarray(value, dtype=np.float64).reshape(-1)
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be two finite numbers (x, y), got {value!r}")
    return arr


def _sample_axes(world: World, resolution: float | None) -> tuple[Vec, Vec]:
    """Cell-centre sample coordinates covering the floor, ``resolution`` metres apart."""
    x0, y0, x1, y1 = world.bounds
    step = max(x1 - x0, y1 - y0) / FIELD_SAMPLES if resolution is None else float(resolution)
    if not (np.isfinite(step) and step > 0):
        raise ParameterError(f"resolution must be > 0, got {resolution}")
    xs = np.arange(x0 + step / 2, x1, step)
    ys = np.arange(y0 + step / 2, y1, step)
    return xs, ys


def _field_panel(
    fig: Figure,
    ax: Axes,
    scenario: Scenario,
    cfg: APFConfig,
    aim: Vec,
    samples: tuple[Vec, Vec],
    top: float,
) -> None:
    """Heat map (colours up to ``top``), contours, minima and force arrows of one method."""
    xs, ys = samples
    import matplotlib

    u = potential_grid(scenario, cfg, aim, xs, ys)
    z = np.log10(1.0 + u)
    z = np.ma.masked_invalid(np.minimum(z, top))
    h = xs[1] - xs[0] if len(xs) > 1 else 1.0
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad=OBSTACLE_COLOR)
    draw_world(ax, scenario.world)
    img = ax.imshow(
        z,
        extent=(xs[0] - h / 2, xs[-1] + h / 2, ys[0] - h / 2, ys[-1] + h / 2),
        origin="lower",
        cmap=cmap,
        vmin=0.0,
        vmax=top,
        interpolation="bilinear",
        zorder=0.5,
    )
    ax.contour(xs, ys, z, levels=14, colors="white", linewidths=0.45, alpha=0.55, zorder=0.8)
    _draw_forces(ax, scenario, cfg, aim, xs[:: _stride(xs, ys)], ys[:: _stride(xs, ys)])
    rows, cols = _local_minima(u)
    ax.plot(
        xs[cols],
        ys[rows],
        "o",
        ms=13,
        mfc="none",
        mec=MINIMUM_COLOR,
        mew=2.2,
        zorder=9,
        label="Local minimum of U",
    )
    _draw_endpoints(ax, scenario)
    fig.colorbar(img, ax=ax, shrink=0.85, pad=0.02, label=r"$\log_{10}(1 + U)$")
    _axis_labels(ax)


def _attraction_ceiling(world: World, cfg: APFConfig, aim: Vec) -> float:
    """``log10(1 + max U_att)`` over the floor: the top of the colour scale, above which
    only repulsion reaches (so the obstacles' zones saturate, and both panels share it)."""
    x0, y0, x1, y1 = world.bounds
    corners = np.array([(x0, y0), (x0, y1), (x1, y0), (x1, y1)])
    return float(np.log10(1.0 + 0.5 * cfg.xi * np.max(np.sum((corners - aim) ** 2, axis=1))))


def _stride(xs: Vec, ys: Vec) -> int:
    return max(1, round(max(len(xs), len(ys)) / ARROWS))


def _draw_forces(ax: Axes, scenario: Scenario, cfg: APFConfig, aim: Vec, xs: Vec, ys: Vec) -> None:
    """Unit force directions at the free points of a coarse grid, longer where stronger."""
    from .simulate import resultant_force

    goal = np.asarray(scenario.goal, np.float64)
    radius = float(scenario.robot.radius)
    pts = np.array([(x, y) for y in ys for x in xs])
    pts = pts[[scenario.world.clearance(p) > radius for p in pts]]
    if not len(pts):
        return
    f = np.array([resultant_force(scenario.world, p, aim, goal, scenario.robot, cfg) for p in pts])
    mag = np.hypot(f[:, 0], f[:, 1])
    unit = f / np.where(mag > 0, mag, 1.0)[:, None]
    level = np.log10(1.0 + mag)
    span = float(level.max() - level.min()) or 1.0
    cell = xs[1] - xs[0] if len(xs) > 1 else 1.0
    length = (0.35 + 0.65 * (level - level.min()) / span) * 0.9 * cell
    ax.quiver(
        pts[:, 0],
        pts[:, 1],
        unit[:, 0] * length,
        unit[:, 1] * length,
        angles="xy",
        scale_units="xy",
        scale=1.0,
        pivot="middle",
        color="white",
        edgecolor="black",
        linewidth=0.4,
        width=0.0026,
        headwidth=3.4,
        headlength=3.6,
        headaxislength=3.2,
        zorder=4,
    )


def _local_minima(u: NDArray[np.float64]) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Rows and columns of the samples lowest within their 5 x 5 neighbourhood; of equal
    minima a few samples apart (a symmetric field), only one."""
    filled = np.where(np.isfinite(u), u, np.inf)
    low = ndimage.minimum_filter(filled, size=5, mode="constant", cval=np.inf)
    minima = (filled <= low) & np.isfinite(filled)
    groups, count = ndimage.label(ndimage.binary_dilation(minima, np.ones((5, 5), bool)))
    if not count:
        return np.empty(0, np.intp), np.empty(0, np.intp)
    where = ndimage.minimum_position(filled, groups, np.arange(1, count + 1))
    rc = np.array(where, dtype=np.intp).reshape(-1, 2)
    return rc[:, 0], rc[:, 1]


def _field_legend(fig: Figure, axes: Any) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles: list[Any] = [
        Patch(facecolor=OBSTACLE_COLOR, edgecolor="#1e1e1e", label="Obstacle"),
        Line2D(
            [],
            [],
            marker=r"$\rightarrow$",
            mfc="white",
            mec="black",
            mew=0.4,
            ls="none",
            ms=16,
            label="Force direction (length: log magnitude)",
        ),
    ]
    seen = {h.get_label() for h in handles}
    for ax in axes:
        for h, text in zip(*ax.get_legend_handles_labels(), strict=True):
            if text not in seen:
                seen.add(text)
                handles.append(h)
    fig.legend(handles=handles, loc="outside lower center", ncols=3, frameon=False)


# -- a run as a movie -----------------------------------------------------------------------

ANIMATION_DPI = 100
ROBOT_COLOR = "#1f5fb4"
FORCE_COLOR = "#e6550d"
ARROW_FRACTION = 0.07  # the force arrow's length, as a fraction of the map's longer side


def animate(
    scenario: Scenario,
    result: PlanResult,
    path: str | os.PathLike[str],
    *,
    fps: int = 15,
    max_frames: int = 300,
) -> Path:
    """A movie of a run: the robot moving, its current target and the force that drives it.

    Every frame shows the world, the path so far, the robot as a disc of its radius (a
    dot when the radius is 0), the target it is attracted to (a large green triangle;
    the goal when the run has none) and the direction of the resultant force as an
    arrow of fixed length. Long runs are subsampled to ``max_frames`` frames, the first
    and last position always included.

    Parameters
    ----------
    scenario : Scenario
    result : PlanResult
        A run of ``scenario``.
    path : path-like
        ``.gif`` (Pillow) or ``.mp4`` (needs ``ffmpeg`` on the PATH). Written atomically.
    fps : int
        Frames per second.
    max_frames : int
        Most frames to write.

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
    >>> out = Path(tempfile.mkdtemp()) / "run.gif"
    >>> animate(sc, plan(sc, "iapf"), out, max_frames=5).stat().st_size > 0
    True
    """
    out = Path(path)
    writer = _movie_writer(out.suffix.lower(), fps)
    if isinstance(max_frames, bool) or not isinstance(max_frames, int) or max_frames < 1:
        raise ParameterError(f"max_frames must be an integer >= 1, got {max_frames!r}")
    from matplotlib.animation import FuncAnimation

    with _style():
        fig = _new_figure(scenario.world, 1, 6.0)
        w, h = fig.get_size_inches()
        fig.set_size_inches(w, 2 * round(h * ANIMATION_DPI / 2) / ANIMATION_DPI)  # even pixels
        ax = fig.add_subplot()
        update, moving = _movie_frame(ax, scenario, result)
        _axis_labels(ax)
        ax.set_title(f"“{scenario.name}” — {_label(result.method)}", fontweight="bold")
        _movie_legend(fig, ax)
        _freeze_background(fig, moving)
        frames = _frame_indices(len(result.path), max_frames)
        movie = FuncAnimation(fig, update, frames=frames.tolist(), blit=False, repeat=False)
        return _save_movie(movie, writer, out)


def _movie_writer(suffix: str, fps: int) -> Any:
    """The matplotlib writer for ``suffix``; ParameterError when it cannot be written."""
    from matplotlib.animation import FFMpegWriter, PillowWriter

    if isinstance(fps, bool) or not isinstance(fps, int) or fps < 1:
        raise ParameterError(f"fps must be an integer >= 1, got {fps!r}")
    if suffix == ".gif":
        return PillowWriter(fps=fps)
    if suffix == ".mp4":
        if shutil.which("ffmpeg") is None:
            raise ParameterError(
                "writing an .mp4 needs ffmpeg, which is not on the PATH; install it or "
                "write a .gif instead"
            )
        return FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
    raise ParameterError(f"animation path must end in '.gif' or '.mp4', got {suffix!r}")


def _frame_indices(count: int, max_frames: int) -> NDArray[np.int64]:
    """At most ``max_frames`` evenly spread indices of ``0 .. count - 1``, both ends kept."""
    picked = np.linspace(0, count - 1, min(count, max_frames)).round().astype(np.int64)
    return np.unique(picked)


def _step_targets(scenario: Scenario, result: PlanResult) -> Vec:
    """``(N, 2)``: the point the robot was attracted to at each position (the goal if unknown)."""
    n = len(result.path)
    aims = np.tile(np.asarray(scenario.goal, np.float64), (n, 1))
    index = getattr(result, "target_index", None)
    if index is not None and len(index) and len(result.targets):
        index = np.asarray(index[: n - 1], dtype=np.int64)
        known = (index >= 0) & (index < len(result.targets))
        head = aims[: len(index)]  # a view: writing it writes aims
        head[known] = result.targets[index[known]]
        aims[len(index) :] = aims[len(index) - 1]  # the last position keeps the last target
    return aims


def _step_forces(result: PlanResult, count: int) -> Vec:
    """``(N, 2)``: the force applied at each position; zero where none was recorded."""
    forces = np.zeros((count, 2))
    if result.forces is not None and len(result.forces):
        m = min(len(result.forces), count)
        forces[:m] = result.forces[:m]
    return forces


def _movie_frame(ax: Axes, scenario: Scenario, result: PlanResult) -> tuple[Any, tuple[Any, ...]]:
    """Draw the static layers and the moving artists; return the frame update function
    and the moving artists."""
    _movie_static(ax, scenario, result)
    path = result.path
    aims, forces = _step_targets(scenario, result), _step_forces(result, len(path))
    x0, y0, x1, y1 = scenario.world.bounds
    length = ARROW_FRACTION * max(x1 - x0, y1 - y0)
    moving = _movie_artists(ax, path[0], float(scenario.robot.radius))
    trail, disc, dot, aim, arrow, clock = moving

    def update(i: int) -> tuple[Any, ...]:
        trail.set_data(path[: i + 1, 0], path[: i + 1, 1])
        disc.set_center((float(path[i, 0]), float(path[i, 1])))
        dot.set_data([path[i, 0]], [path[i, 1]])
        aim.set_data([aims[i, 0]], [aims[i, 1]])
        norm = float(np.hypot(*forces[i]))
        arrow.set_offsets(path[i : i + 1])
        arrow.set_UVC(*(forces[i] / norm * length if norm > 0 else np.zeros(2)))
        arrow.set_visible(norm > 0)
        last = f" — {result.status.value}" if i == len(path) - 1 else ""
        clock.set_text(f"step {i} / {len(path) - 1}{last}")
        return moving

    return update, moving


def _movie_static(ax: Axes, scenario: Scenario, result: PlanResult) -> None:
    """What does not move: the world, the A* path, every target, start and goal."""
    rho0 = getattr(result.config, "rho0", None) if result.method != "astar" else None
    draw_world(ax, scenario.world, influence=rho0)
    _draw_reference(ax, result)
    if len(result.targets):
        t = result.targets
        ax.plot(
            t[:, 0],
            t[:, 1],
            "^",
            ms=6,
            mfc="none",
            mec="#0b4d1e",
            mew=0.9,
            zorder=6,
            label="Intermediate targets",
        )
    _draw_endpoints(ax, scenario)


def _movie_artists(ax: Axes, start: Vec, radius: float) -> tuple[Any, ...]:
    """Trail, robot disc, robot dot, current target, force arrow and step counter."""
    from matplotlib.patches import Circle

    (trail,) = ax.plot([], [], "-", color=ROBOT_COLOR, lw=1.6, zorder=5, label="Path so far")
    disc = Circle(
        (float(start[0]), float(start[1])),
        radius,
        facecolor=ROBOT_COLOR,
        edgecolor="black",
        alpha=0.45,
        zorder=8,
    )
    ax.add_patch(disc)
    disc.set_visible(radius > 0)
    (dot,) = ax.plot([], [], "o", ms=7, color=ROBOT_COLOR, mec="black", zorder=9, label="Robot")
    (aim,) = ax.plot(
        [], [], "^", ms=12, mfc=TARGET_COLOR, mec="black", mew=1.3, zorder=9, label="Current target"
    )
    arrow = ax.quiver(
        [start[0]],
        [start[1]],
        [0.0],
        [0.0],
        angles="xy",
        scale_units="xy",
        scale=1.0,
        color=FORCE_COLOR,
        width=0.007,
        zorder=10,
    )
    box = {"facecolor": "white", "alpha": 0.85, "edgecolor": "none"}
    clock = ax.text(
        0.015, 0.985, "", transform=ax.transAxes, va="top", ha="left", zorder=11, bbox=box
    )
    return trail, disc, dot, aim, arrow, clock


def _freeze_background(fig: Figure, moving: tuple[Any, ...]) -> None:
    """Render everything but the ``moving`` artists once and show it as a raster.

    Each frame then draws one image and a few artists instead of the whole figure (the
    world's patches, the ticks, the legend): several times faster.
    """
    shown = [a.get_visible() for a in moving]
    for a in moving:
        a.set_visible(False)
    fig.set_dpi(ANIMATION_DPI)
    fig.canvas.draw()
    background = np.asarray(fig.canvas.buffer_rgba()).copy()  # type: ignore[attr-defined]
    fig.set_layout_engine("none")  # keep the axes where the background has them
    for ax in fig.axes:
        for child in ax.get_children():
            child.set_visible(False)
    for legend in fig.legends:
        legend.set_visible(False)
    fig.add_artist(_raster(background))
    for a, visible in zip(moving, shown, strict=True):
        a.set_visible(visible)


def _raster(rgba: NDArray[np.uint8]) -> Any:
    """An artist that paints ``rgba`` (a whole canvas, row 0 on top) pixel for pixel.

    Cheaper than :meth:`~matplotlib.figure.Figure.figimage`, which resamples every draw.
    """
    from matplotlib.artist import Artist

    rgba = np.ascontiguousarray(rgba[::-1])  # the renderer counts rows from the bottom

    class Raster(Artist):
        zorder = -1

        def draw(self, renderer: Any) -> None:
            gc = renderer.new_gc()
            renderer.draw_image(gc, 0, 0, rgba)
            gc.restore()

    return Raster()


def _movie_legend(fig: Figure, ax: Axes) -> None:
    from matplotlib.lines import Line2D

    arrow = Line2D(
        [],
        [],
        color=FORCE_COLOR,
        marker=r"$\rightarrow$",
        ls="none",
        ms=14,
        label="Force direction",
    )
    handles = [*ax.get_legend_handles_labels()[0], arrow]
    fig.legend(handles=handles, loc="outside lower center", ncols=4, frameon=False)


def _save_movie(movie: Any, writer: Any, path: Path) -> Path:
    """Write ``movie`` atomically: a temporary sibling (same suffix, for the writer), renamed."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        movie.save(
            str(tmp), writer=writer, dpi=ANIMATION_DPI, savefig_kwargs={"facecolor": "white"}
        )
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path
