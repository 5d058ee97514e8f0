"""Figures of planning runs: the classic APF beside the IAPF (the paper's Fig. 5), or overlaid."""

from __future__ import annotations

import os
import textwrap
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..planners import PLANNERS
from ..result import PlanResult
from ..scenario import Scenario
from ..status import Status
from .style import (
    OBSTACLE_COLOR,
    PANEL_WIDTH,
    TARGET_COLOR,
    TRAP_COLOR,
    ZONE_COLOR,
    axis_labels,
    method_color,
    method_label,
    print_style,
    save_figure,
    world_figure,
)
from .world import draw_world

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


def _grid_path(method: str) -> bool:
    """Whether the method's path steps from cell to cell (A*), not in robot steps."""
    return method in PLANNERS and PLANNERS[method].grid_path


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
    >>> from iapf.scenarios.builtin import builtin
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
    dots = not _grid_path(result.method)  # cell-by-cell paths: dots would merge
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


def draw_reference(ax: Axes, result: PlanResult) -> None:
    """The A* path the targets came from: thin, dashed, grey.

    Examples
    --------
    >>> from iapf import plan
    >>> from iapf.plots.experiments import bare_figure
    >>> from iapf.scenarios.builtin import builtin
    >>> ax = bare_figure(2.0, 2.0).add_subplot()
    >>> draw_reference(ax, plan(builtin("u-trap"), "iapf"))
    >>> len(ax.lines)
    1
    """
    ref = result.reference_path
    if ref is not None and len(ref) > 1 and not _grid_path(result.method):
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
    size = f"{m.path_length:.1f} m" if _grid_path(result.method) else f"{m.steps} steps"
    detail = f", clearance {m.min_clearance:.2f} m" if result.status is Status.REACHED else ""
    return f"{label} — {result.status.value} ({size}{detail})"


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
    >>> from iapf.scenarios.builtin import builtin
    >>> sc = builtin("gnron")
    >>> runs = {m: plan(sc, m) for m in ("apf", "iapf")}
    >>> comparison_figure(sc, runs, Path(tempfile.mkdtemp()) / "gnron.png").name
    'gnron.png'
    """
    runs = _ordered(results)
    with print_style():
        fig = world_figure(scenario.world, len(runs), PANEL_WIDTH)
        axes = fig.subplots(1, len(runs), squeeze=False)[0]
        for ax, (method, result) in zip(axes, runs, strict=True):
            _run_panel(ax, scenario, result, method_label(method))
        for ax in axes[1:]:
            ax.set_ylabel("")
        fig.suptitle(f"Scenario “{scenario.name}”", fontweight="bold")
        _legend(fig, axes, _influence(runs))
        return save_figure(fig, path)


def _run_panel(ax: Axes, scenario: Scenario, result: PlanResult, label: str) -> None:
    draw_world(ax, scenario.world, influence=float(result.config.rho0))
    draw_reference(ax, result)
    _draw_targets(ax, result, scenario.goal)
    draw_result(ax, result, color=method_color(result.method), label=label, goal=scenario.goal)
    ax.set_title(_title(result, label))
    axis_labels(ax)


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
    >>> from iapf.scenarios.builtin import builtin
    >>> sc = builtin("u-trap")
    >>> runs = {m: plan(sc, m) for m in ("apf", "iapf")}
    >>> case_figure(sc, runs, Path(tempfile.mkdtemp()) / "u.png").suffix
    '.png'
    """
    runs = _ordered(results)
    x0, y0, x1, y1 = scenario.world.bounds
    width = 7.0 if (y1 - y0) / (x1 - x0) > 0.6 else 1.35 * PANEL_WIDTH
    with print_style():
        fig = world_figure(scenario.world, 1, width)
        ax = fig.add_subplot()
        draw_world(ax, scenario.world, influence=_influence(runs))
        for i, (method, result) in enumerate(runs):
            draw_reference(ax, result)
            _draw_targets(ax, result, scenario.goal)
            _draw_run(
                ax,
                result,
                method_color(method),
                _title(result, method_label(method)),
                scenario.goal,
                width=1.5 + 1.6 * (len(runs) - 1 - i),
            )
        axis_labels(ax)
        fig.suptitle(f"Scenario “{scenario.name}”", fontweight="bold")
        if scenario.description:
            text = textwrap.fill(scenario.description, int(13 * width))
            ax.set_title(text, fontsize=9, style="italic")
        _legend(fig, [ax], _influence(runs))
        return save_figure(fig, path)


def _ordered(results: Mapping[str, PlanResult]) -> list[tuple[str, PlanResult]]:
    """Registered methods first, in their order (apf, iapf, astar), then the rest as given."""
    if not results:
        raise ValueError("results must hold at least one run, got an empty mapping")
    rank = {m: i for i, m in enumerate(PLANNERS)}
    return sorted(results.items(), key=lambda kv: rank.get(kv[0], len(rank)))


def _influence(runs: list[tuple[str, PlanResult]]) -> float:
    """``rho0`` of the field runs (the first one's when they differ); 1.5 m for A* alone."""
    for method, result in runs:
        if not _grid_path(method) and hasattr(result.config, "rho0"):
            return float(result.config.rho0)
    return float(getattr(runs[0][1].config, "rho0", 1.5))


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
