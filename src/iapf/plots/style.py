"""Shared look of the figures: colours, print font sizes, the bare Agg figure, atomic saving."""

from __future__ import annotations

import os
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


METHOD_COLORS = {"apf": "#d62728", "iapf": "#1f5fb4", "astar": "#6a3d9a"}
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


def method_color(method: str) -> str:
    """The colour of ``method`` in every figure; black for one without its own.

    Examples
    --------
    >>> method_color("no-such-method")
    'black'
    """
    return METHOD_COLORS.get(method, "black")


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
