"""Figures of worlds and planning runs: the classic APF beside the IAPF (the paper's Fig. 5).

Only the command line imports this package (docs/architecture.md), and it imports
matplotlib only inside its functions, so ``import iapf`` (and ``import iapf.plots``) stays
light. It draws what the layers below computed: :mod:`~iapf.plots.report` turns experiment
summaries into figures. Figures are drawn
on a bare :class:`matplotlib.figure.Figure` with the Agg canvas: no display, no pyplot state.

Modules: :mod:`~iapf.plots.style` (colours, font sizes, the figure, atomic saving),
:mod:`~iapf.plots.world` (obstacles, influence zones, start and goal),
:mod:`~iapf.plots.runs` (:func:`draw_result`, :func:`comparison_figure`, :func:`case_figure`),
:mod:`~iapf.plots.maps` (:func:`show_figure`), :mod:`~iapf.plots.field`
(:func:`potential_grid`, :func:`field_figure`) and :mod:`~iapf.plots.animation`
(:func:`animate`).
"""

from __future__ import annotations

from .animation import ANIMATION_DPI as ANIMATION_DPI
from .animation import ARROW_FRACTION as ARROW_FRACTION
from .animation import FORCE_COLOR as FORCE_COLOR
from .animation import ROBOT_COLOR as ROBOT_COLOR
from .animation import animate
from .field import ARROWS as ARROWS
from .field import FIELD_SAMPLES as FIELD_SAMPLES
from .field import FIELD_TITLES as FIELD_TITLES
from .field import MINIMUM_COLOR as MINIMUM_COLOR
from .field import field_figure, potential_grid
from .maps import INFLATED_COLOR as INFLATED_COLOR
from .maps import INFLATED_EDGE as INFLATED_EDGE
from .maps import show_figure
from .runs import case_figure, comparison_figure, draw_result
from .style import DPI as DPI
from .style import METHOD_COLORS as METHOD_COLORS
from .style import OBSTACLE_COLOR as OBSTACLE_COLOR
from .style import PANEL_WIDTH as PANEL_WIDTH
from .style import TARGET_COLOR as TARGET_COLOR
from .style import TRAP_COLOR as TRAP_COLOR
from .style import ZONE_COLOR as ZONE_COLOR
from .world import draw_world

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
