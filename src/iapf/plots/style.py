"""Shared look of the figures: colours, print font sizes, the bare Agg figure, atomic saving."""

from __future__ import annotations

import os
import zlib
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from ..planners import PLANNERS
from ..world.protocol import World

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


NAME_COLORS = (
    "#17becf",
    "#8c564b",
    "#e377c2",
    "#bcbd22",
    "#7f7f7f",
    "#9467bd",
    "#2ca02c",
    "#b15928",
    "#a6cee3",
    "#fb9a99",
)
"""Colours of a registered method or controller that names none (chosen by its name)."""
OBSTACLE_COLOR = "#474747"
ZONE_COLOR = "#fbe2b8"  # opaque on white, so overlapping zones do not darken each other
TARGET_COLOR = "#1a9641"
TRAP_COLOR = "#e00000"
DPI = 150
PANEL_WIDTH = 5.6  # inches, one panel of a side-by-side figure
Vec = NDArray[np.float64]


def method_label(method: str) -> str:
    """How each method is named in titles and legends.

    Examples
    --------
    >>> method_label("iapf"), method_label("no-such-method")
    ('IAPF', 'no-such-method')
    """
    return PLANNERS[method].label if method in PLANNERS else method


def name_color(name: str, color: str | None = None) -> str:
    """``color``, or else one of :data:`NAME_COLORS` chosen by ``name``: the same in every
    figure, on every machine.

    Examples
    --------
    >>> name_color("iapf", "#1f5fb4"), name_color("mppi") == name_color("mppi")
    ('#1f5fb4', True)
    """
    if color is not None:
        return color
    return NAME_COLORS[zlib.crc32(name.encode("utf-8")) % len(NAME_COLORS)]


def method_color(method: str) -> str:
    """The colour of planner ``method`` in figures (its registered one, or one chosen by
    its name).

    Examples
    --------
    >>> method_color("no-such-method") == name_color("no-such-method")
    True
    """
    planner = PLANNERS.get(method)
    return name_color(method, planner.color if planner is not None else None)


def world_figure(world: World, ncols: int, width: float) -> Figure:
    """A bare Agg figure: ``ncols`` panels ``width`` inches wide that keep the world's aspect.

    Examples
    --------
    >>> from iapf.scenarios.builtin import builtin
    >>> float(world_figure(builtin("gnron").world, 2, 4.0).get_figwidth())
    8.0
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    x0, y0, x1, y1 = world.bounds
    height = max(width * (y1 - y0) / (x1 - x0), 1.6) + 1.8  # titles and the legend
    fig = Figure(figsize=(width * ncols, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def print_style() -> Any:
    """Font sizes for print; matplotlib's global settings are restored on exit.

    Examples
    --------
    >>> import matplotlib
    >>> with print_style():
    ...     matplotlib.rcParams["font.size"]
    9.5
    """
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


def axis_labels(ax: Axes) -> None:
    """Label the axes of a world panel in metres.

    Examples
    --------
    >>> from iapf.plots.experiments import bare_figure
    >>> ax = bare_figure(2.0, 2.0).add_subplot()
    >>> axis_labels(ax)
    >>> ax.get_xlabel(), ax.get_ylabel()
    ('x (m)', 'y (m)')
    """
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


FIGURE_FORMATS = {
    ".png": "png",
    ".pdf": "pdf",
    ".svg": "svg",
    ".jpg": "jpg",
    ".jpeg": "jpg",
    ".eps": "eps",
    ".ps": "ps",
    ".tif": "tiff",
    ".tiff": "tiff",
}
"""Figure file suffixes (case-insensitive) and the format each is written in."""


def figure_format(path: str | os.PathLike[str], what: str = "figure") -> str:
    """The format a figure file's suffix names; ParameterError for any other suffix.

    Examples
    --------
    >>> figure_format("fig.PDF"), figure_format("a/b.png")
    ('pdf', 'png')
    >>> figure_format("fig.txt")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: figure fig.txt: the suffix must name a format: .png, .pdf, ...
    """
    suffix = Path(path).suffix.lower()
    if suffix not in FIGURE_FORMATS:
        raise ParameterError(
            f"{what} {path}: the suffix must name a format: {', '.join(FIGURE_FORMATS)}"
        )
    return FIGURE_FORMATS[suffix]


def save_figure(fig: Figure, path: str | os.PathLike[str]) -> Path:
    """Write ``fig`` atomically, in the format its suffix names.

    Examples
    --------
    >>> import os, tempfile
    >>> from iapf.plots.experiments import bare_figure
    >>> out = save_figure(bare_figure(2.0, 1.0), os.path.join(tempfile.mkdtemp(), "f.svg"))
    >>> out.suffix, out.stat().st_size > 0
    ('.svg', True)
    """
    from ..io.files import atomic_path

    out = Path(path)
    fmt = figure_format(out)
    with atomic_path(out) as tmp:
        fig.savefig(
            tmp, dpi=DPI, format=fmt, facecolor="white", bbox_inches="tight", pad_inches=0.08
        )
    return out
