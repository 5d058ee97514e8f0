"""The map of a scenario as the planner sees it: obstacles inflated by the robot, start and goal."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ParameterError
from ..scenario import Scenario
from ..world.gridworld import GridWorld, dilate
from ..world.protocol import World
from ..world.shapes import ShapeWorld
from .style import OBSTACLE_COLOR, PANEL_WIDTH, axis_labels, print_style, save_figure, world_figure
from .world import (
    contour_buffer,
    convex_buffer,
    display_grid,
    draw_endpoints,
    draw_world,
    is_convex,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


INFLATED_COLOR = "#f4c2bb"
INFLATED_EDGE = "#c0392b"


def show_figure(
    scenario: Scenario, path: str | os.PathLike[str], *, inflation: float | None = None
) -> Path:
    """The map of a scenario as a PNG: obstacles, their inflation by the robot, start and goal.

    The band around every obstacle (and along the floor's edge) that the robot's centre
    cannot enter is shaded: the obstacles grown by the robot radius plus ``inflation``.
    A shape world shows the exact buffered outlines, a grid world the dilated cells
    (:func:`iapf.world.gridworld.dilate`).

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
    >>> from iapf.scenarios.builtin import builtin
    >>> show_figure(builtin("u-trap"), Path(tempfile.mkdtemp()) / "map.png", inflation=0.2).name
    'map.png'
    """
    margin = 0.0 if inflation is None else float(inflation)
    if not (np.isfinite(margin) and margin >= 0):
        raise ParameterError(f"inflation must be a distance >= 0 or None, got {inflation}")
    radius = float(scenario.robot.radius)
    with print_style():
        fig = world_figure(scenario.world, 1, _single_width(scenario.world))
        ax = fig.add_subplot()
        draw_world(ax, scenario.world)
        if radius + margin > 0:
            _draw_inflated(ax, scenario.world, radius + margin)
        draw_endpoints(ax, scenario)
        axis_labels(ax)
        x0, y0, x1, y1 = scenario.world.bounds
        ax.set_title(
            f"Scenario “{scenario.name}” — {x1 - x0:g} m × {y1 - y0:g} m, "
            f"robot radius {radius:g} m",
            fontweight="bold",
        )
        _map_legend(fig, ax, radius, margin)
        return save_figure(fig, path)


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
            if is_convex(verts):
                ax.add_patch(
                    Polygon(
                        convex_buffer(verts, grow),
                        closed=True,
                        facecolor=INFLATED_COLOR,
                        edgecolor="none",
                        zorder=1,
                    )
                )
            else:
                contour_buffer(ax, verts, grow, color=INFLATED_COLOR)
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
    base = display_grid(world.grid if isinstance(world, GridWorld) else world.occupancy(0.1, 0.0))
    grown = dilate(base, grow).occupied & ~base.occupied
    rgba = np.zeros((*grown.shape, 4))
    rgba[grown] = to_rgba(INFLATED_COLOR)
    x0, y0, x1, y1 = base.bounds
    ax.imshow(rgba, extent=(x0, x1, y0, y1), origin="upper", interpolation="nearest", zorder=1.5)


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
