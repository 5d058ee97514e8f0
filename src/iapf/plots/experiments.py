"""Figures of an experiment's records: success and collision rates with their intervals,
and the distributions of the path measures, one row per method and parameter set."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow as pa

from ..experiments.summary import EXCLUDED, GroupSummary, group_rows
from .style import method_color, print_style

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["rates_figure", "distributions_figure"]

DISTRIBUTIONS = (
    ("length_ratio", "length / shortest", "reached"),
    ("smoothness_sum", "smoothness (rad)", "reached"),
    ("jitter", "jitter (sign changes)", "reached"),
    ("planning_time", "planning time (ms)", "valid"),
)


def bare_figure(width: float, height: float) -> Figure:
    """A bare figure on the Agg canvas, ``width`` x ``height`` inches, constrained layout (no
    pyplot, no display).

    Examples
    --------
    >>> bare_figure(4.0, 3.0).get_size_inches().tolist()
    [4.0, 3.0]
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _height(groups: list[GroupSummary]) -> float:
    return 1.4 + 0.32 * len(groups)


def rates_figure(groups: list[GroupSummary]) -> Figure:
    """Horizontal bars of the success and the collision rate per group, with 95% intervals."""
    with print_style():
        fig = bare_figure(9.5, _height(groups))
        axes = fig.subplots(1, 2, sharey=True)
        y = np.arange(len(groups))[::-1]
        for ax, attr, title in zip(
            axes, ("success", "collision"), ("success rate", "collision rate"), strict=True
        ):
            est = [getattr(g, attr) for g in groups]
            v = np.array([100 * e.value for e in est])
            lo = np.array([100 * e.low for e in est])
            hi = np.array([100 * e.high for e in est])
            err = np.nan_to_num(np.vstack([v - lo, hi - v]), nan=0.0)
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
                    ax.text(min(vi, 100) + 1.5, yi, f"{vi:.1f}%", va="center", fontsize=8)
            ax.set_xlim(0, 115)
            ax.set_xlabel(f"{title} (%), 95% Wilson interval")
            ax.grid(axis="x", alpha=0.3)
        axes[0].set_yticks(y, [g.label for g in groups])
    return fig


def _values(table: pa.Table, g: GroupSummary, column: str, which: str) -> np.ndarray[Any, Any]:
    t = group_rows(table, g)
    status = np.asarray(t.column("status").to_pylist(), dtype=object)
    keep = status == "reached" if which == "reached" else ~np.isin(status, EXCLUDED)
    x = np.asarray(t.column(column).cast(pa.float64()).to_numpy(zero_copy_only=False))[keep]
    x = x[np.isfinite(x)]
    return 1e3 * x if column == "planning_time" else x


def _horizontal() -> dict[str, Any]:
    """``orientation="horizontal"`` (matplotlib >= 3.10), else ``vert=False``."""
    import matplotlib

    major, minor = (int(v) for v in matplotlib.__version__.split(".")[:2])
    return {"orientation": "horizontal"} if (major, minor) >= (3, 10) else {"vert": False}


def distributions_figure(table: pa.Table, groups: list[GroupSummary]) -> Figure:
    """Box plots of length ratio, smoothness, jitter and planning time per group."""
    with print_style():
        fig = bare_figure(11.0, 2 * _height(groups) + 0.6)
        axes = fig.subplots(2, 2).ravel()
        labels = [g.label for g in groups][::-1]
        for ax, (column, title, which) in zip(axes, DISTRIBUTIONS, strict=True):
            data = [_values(table, g, column, which) for g in groups][::-1]
            shown = [d if len(d) else np.array([np.nan]) for d in data]
            box = ax.boxplot(
                shown,
                **_horizontal(),
                widths=0.6,
                patch_artist=True,
                showfliers=True,
                flierprops={"markersize": 2.5, "alpha": 0.5},
            )
            for patch, g in zip(box["boxes"], groups[::-1], strict=True):
                patch.set_facecolor(method_color(g.method))
                patch.set_alpha(0.55)
            ax.set_yticks(np.arange(1, len(groups) + 1), labels)
            ax.set_xlabel(f"{title}, {which} episodes")
            if column == "planning_time" and any(len(d) and d.min() > 0 for d in data):
                ax.set_xscale("log")
            ax.grid(axis="x", alpha=0.3)
    return fig
