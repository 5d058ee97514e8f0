"""Figures of online experiments (``iapf bench summarize`` of ``--drive`` records).

- :func:`drive_rates_figure`: success, collision and timeout rates with their Wilson
  intervals and the mean BARN score with its t interval, one bar per controller;
- :func:`density_figure`: success (and collisions with people) against the number of
  people on the floor, one line per controller;
- :func:`time_to_goal_figure`: the distribution of time to goal as the share of episodes
  that reached the goal within t (it levels off at the success rate), and, for BARN, of
  t / t_opt, with the bounds of BARN's score (2 t_opt: the best score; 8 t_opt: the least);
- :func:`gallery_figure`: the worst episodes replayed, each as its first frame and its
  last (the collision, the timeout, the place it was stuck): what the robot saw, what it
  believed, where it meant to go.

A leaf like the other plotting modules: matplotlib is imported inside the functions.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow as pa

from ..experiments.drive_summary import DriveSummary
from ..experiments.summary import group_rows, wilson
from .experiments import bare_figure
from .style import TARGET_COLOR, axis_labels, print_style

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..online.result import DriveResult
    from ..online.scenarios import OnlineScenario

__all__ = ["drive_rates_figure", "density_figure", "time_to_goal_figure", "gallery_figure"]

CONTROLLER_COLORS = {"iapf": "#1f5fb4", "apf": "#d62728", "dwa": "#ff7f00", "rpp": "#33a02c"}


def method_color(method: str) -> str:
    return CONTROLLER_COLORS.get(method, "black")


def drive_rates_figure(groups: Sequence[DriveSummary]) -> Figure:
    """Bars per group: success, collision and timeout rates (%) and the mean score."""
    panels = (
        ("success", "success (%)", 100.0, 115.0),
        ("collision", "collision (%)", 100.0, 115.0),
        ("timeout", "timeout, stuck, no path (%)", 100.0, 115.0),
        ("score", "BARN score (mean)", 1.0, 0.58),
    )
    with print_style():
        fig = bare_figure(13.0, 1.4 + 0.32 * len(groups))
        axes = fig.subplots(1, len(panels), sharey=True)
        y = np.arange(len(groups))[::-1]
        for ax, (attr, title, scale, top) in zip(axes, panels, strict=True):
            est = [getattr(g, attr) for g in groups]
            v = np.array([scale * e.value for e in est])
            lo = np.array([scale * e.low for e in est])
            hi = np.array([scale * e.high for e in est])
            err = np.nan_to_num(np.clip(np.vstack([v - lo, hi - v]), 0, None), nan=0.0)
            ax.barh(
                y,
                np.nan_to_num(v),
                xerr=err,
                color=[method_color(g.method) for g in groups],
                alpha=0.85,
                capsize=3,
                error_kw={"elinewidth": 1},
            )
            for yi, vi in zip(y, v, strict=True):
                if np.isfinite(vi):
                    text = f"{vi:.1f}" if scale == 100.0 else f"{vi:.3f}"
                    ax.text(min(vi, top * 0.8) + top * 0.015, yi, text, va="center", fontsize=8)
                else:
                    ax.text(top * 0.015, yi, "n/a", va="center", fontsize=8, color="grey")
            ax.set_xlim(0, top)
            ax.set_xlabel(f"{title}, 95% interval")
            ax.grid(axis="x", alpha=0.3)
        axes[0].set_yticks(y, [g.label for g in groups])
    return fig


def _series(table: pa.Table, groups: Sequence[DriveSummary]) -> list[tuple[str, str, pa.Table]]:
    """(method, label without the suite, records) per controller and parameter set."""
    seen: dict[tuple[str, str], DriveSummary] = {}
    for g in groups:
        seen.setdefault((g.method, g.params), g)
    out = []
    for (m, _), g in seen.items():
        whole = replace(g, suite=None)
        out.append((m, whole.label, group_rows(table, whole)))
    return out


def density_figure(table: pa.Table, groups: Sequence[DriveSummary]) -> Figure:
    """Success rate (and collisions with people) against the number of people, per group."""
    with print_style():
        fig = bare_figure(11.0, 4.0)
        ax_s, ax_c = fig.subplots(1, 2, sharex=True)
        for method, label, rows in _series(table, groups):
            people = np.asarray(rows.column("people").to_pylist(), dtype=float)
            status = np.asarray(rows.column("status").to_pylist(), dtype=object)
            hit = np.asarray(rows.column("collided_with").to_pylist(), dtype=object)
            valid = status != "error"
            xs = np.unique(people[valid & np.isfinite(people)])
            for ax, good in ((ax_s, status == "reached"), (ax_c, hit == "moving")):
                est = [
                    wilson(int((good & valid)[people == x].sum()), int(valid[people == x].sum()))
                    for x in xs
                ]
                v = np.array([100 * e.value for e in est])
                err = np.nan_to_num(
                    np.vstack([v - [100 * e.low for e in est], [100 * e.high for e in est] - v])
                )
                ax.errorbar(
                    xs,
                    v,
                    yerr=err,
                    marker="o",
                    ms=4,
                    capsize=3,
                    color=method_color(method),
                    label=label,
                )
        ax_s.set_ylabel("success (%), 95% Wilson interval")
        ax_c.set_ylabel("collisions with people (%)")
        for ax in (ax_s, ax_c):
            ax.set_xlabel("people on the floor")
            ax.grid(alpha=0.3)
        ax_s.set_ylim(0, 105)
        ax_c.set_ylim(bottom=0)
        _legend(ax_s, "lower left")
    return fig


def _legend(ax: Any, loc: str) -> None:
    """A legend of the labelled lines, if any (no episode reached: nothing to name)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8, loc=loc)


def time_to_goal_figure(table: pa.Table, groups: Sequence[DriveSummary]) -> Figure:
    """The share of valid episodes that reached the goal within t, per group; for BARN
    records also against t / t_opt."""
    t_opt = np.asarray(table.column("t_opt").cast(pa.float64()).to_numpy(zero_copy_only=False))
    barn = bool(np.isfinite(t_opt).any())
    with print_style():
        fig = bare_figure(11.0 if barn else 6.5, 4.2)
        axes = fig.subplots(1, 2 if barn else 1, squeeze=False)[0]
        for method, label, rows in _series(table, groups):
            status = np.asarray(rows.column("status").to_pylist(), dtype=object)
            valid = status != "error"
            t = np.asarray(rows.column("time_s").cast(pa.float64()).to_numpy(zero_copy_only=False))
            to = np.asarray(rows.column("t_opt").cast(pa.float64()).to_numpy(zero_copy_only=False))
            n = max(int(valid.sum()), 1)
            for ax, x in zip(axes, (t, t / to), strict=False):
                done = np.sort(x[(status == "reached") & np.isfinite(x)])
                if len(done):
                    xs = np.concatenate([[done[0]], done])
                    ys = 100 * np.concatenate([[0], np.arange(1, len(done) + 1)]) / n
                    ax.step(xs, ys, where="post", color=method_color(method), label=label)
        axes[0].set_xlabel("time to goal (s)")
        if barn:
            ax = axes[1]
            ax.set_xlabel("time to goal / BARN's optimal time")
            for bound, text in ((2.0, "2 t_opt: score 0.5"), (8.0, "8 t_opt: score 0.125")):
                ax.axvline(bound, color="grey", lw=0.8, ls="--")
                ax.text(bound, 2, f" {text}", fontsize=7.5, color="grey", rotation=90, va="bottom")
        for ax in axes:
            ax.set_ylabel("reached within (% of episodes)")
            ax.set_ylim(0, 103)
            ax.grid(alpha=0.3)
        _legend(axes[0], "lower right")
    return fig


def _frame(ax: Any, sc: OnlineScenario, res: DriveResult, i: int) -> None:
    from .online import drive_animator
    from .world import draw_world

    draw_world(ax, sc.truth)
    ax.plot(*sc.goal, "*", color=TARGET_COLOR, ms=11, zorder=6)
    drive_animator(ax, sc, res)(i)
    x0, y0, x1, y1 = sc.truth.bounds
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    axis_labels(ax)


def gallery_figure(
    items: Sequence[tuple[str, OnlineScenario, DriveResult]], *, columns: int | None = None
) -> Figure:
    """Each item ``(caption, scenario, recorded drive)`` as two panels: its first frame
    and its last. Tall worlds (BARN's 4.5 x 14 m) go side by side, others one per row."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure as _Figure

    if not items:
        raise ValueError("a gallery needs at least one episode")
    x0, y0, x1, y1 = items[0][1].truth.bounds
    aspect = (y1 - y0) / max(x1 - x0, 1e-9)
    per_row = columns or (4 if aspect > 1.8 else 1)
    rows = -(-len(items) // per_row)
    width = 2.2 if aspect > 1.8 else 4.2
    height = min(width * aspect, 9.0) + 0.9
    with print_style():
        fig = _Figure(figsize=(2 * per_row * width, rows * height), layout="constrained")
        FigureCanvasAgg(fig)
        grid = fig.add_gridspec(rows, per_row)
        for k, (caption, sc, res) in enumerate(items):
            sub = grid[k // per_row, k % per_row].subgridspec(1, 2)
            first, last = fig.add_subplot(sub[0, 0]), fig.add_subplot(sub[0, 1])
            n = len(res.trajectory)
            _frame(first, sc, res, 0)
            _frame(last, sc, res, max(n - 1, 0))
            first.set_title(f"{caption}\nt = 0 s", fontsize=8)
            last.set_title(
                f"{res.status.value}"
                f"{' (' + res.collided_with + ')' if res.collided_with else ''}"
                f" at t = {res.trajectory.time[-1]:.1f} s",
                fontsize=8,
            )
            for ax in (first, last):
                ax.tick_params(labelsize=6.5)
                ax.xaxis.label.set_fontsize(7)
                ax.yaxis.label.set_fontsize(7)
    return fig
