"""Drawing a world: obstacles, the floor outline, influence zones, a scenario's start and goal."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from ..scenario import Scenario
from ..world.grid import OccupancyGrid
from ..world.gridworld import GridWorld
from ..world.protocol import World
from ..world.shapes import ShapeWorld
from .style import OBSTACLE_COLOR, ZONE_COLOR, Vec

if TYPE_CHECKING:
    from matplotlib.axes import Axes


def draw_world(ax: Axes, world: World, *, influence: float | None = None) -> None:
    """Draw the obstacles (dark grey), the floor outline and optionally the influence zones.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    world : World
        A :class:`~iapf.world.shapes.ShapeWorld` (exact outlines; its border walls appear as the
        floor outline) or a :class:`~iapf.world.gridworld.GridWorld` (the occupancy image, origin
        and resolution honoured). Any other world is rasterised at 0.1 m.
    influence : float, optional
        ``rho0``, metres: shade every point within this distance of an obstacle (the
        border walls excepted).

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from iapf.scenarios.builtin import builtin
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
            if is_convex(verts):
                ax.add_patch(
                    Polygon(
                        convex_buffer(verts, influence),
                        closed=True,
                        facecolor=ZONE_COLOR,
                        edgecolor="none",
                        zorder=1,
                    )
                )
            else:
                contour_buffer(ax, verts, influence)
    for verts in outlines:
        ax.add_patch(
            Polygon(
                verts, closed=True, facecolor=OBSTACLE_COLOR, edgecolor="#1e1e1e", lw=0.6, zorder=2
            )
        )


def is_convex(verts: Vec) -> bool:
    """Whether the simple polygon ``verts`` (either orientation) is convex.

    Examples
    --------
    >>> is_convex(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]))
    True
    >>> is_convex(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, 1.0], [0.0, 2.0]]))
    False
    """
    e = np.roll(verts, -1, axis=0) - verts
    cross = e[:, 0] * np.roll(e[:, 1], -1) - e[:, 1] * np.roll(e[:, 0], -1)
    return bool(np.all(cross >= -1e-12) or np.all(cross <= 1e-12))


def convex_buffer(verts: Vec, radius: float, arc_points: int = 64) -> Vec:
    """Outline of a convex polygon grown by ``radius`` (its Minkowski sum with a disc).

    Examples
    --------
    >>> square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    >>> out = convex_buffer(square, 0.5)
    >>> out.min(axis=0).round(6).tolist(), out.max(axis=0).round(6).tolist()
    ([-0.5, -0.5], [1.5, 1.5])
    """
    from scipy.spatial import ConvexHull

    angles = np.linspace(0.0, 2 * np.pi, arc_points, endpoint=False)
    circle = radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    pts = (verts[:, None, :] + circle[None, :, :]).reshape(-1, 2)
    return np.asarray(pts[ConvexHull(pts).vertices], dtype=np.float64)


def contour_buffer(
    ax: Axes, verts: Vec, radius: float, samples: int = 300, color: str = ZONE_COLOR
) -> None:
    """Fill the points within ``radius`` of a non-convex polygon, by a distance contour.

    Examples
    --------
    >>> from iapf.plots.experiments import bare_figure
    >>> ax = bare_figure(2.0, 2.0).add_subplot()
    >>> l_shape = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]])
    >>> contour_buffer(ax, l_shape, 0.3, samples=40)
    >>> len(ax.collections) > 0
    True
    """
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


DISPLAY_CELLS = 1200  # a grid drawn has at most this many cells a side: a figure has fewer pixels


def display_grid(grid: OccupancyGrid) -> OccupancyGrid:
    """``grid`` as drawn: at most :data:`DISPLAY_CELLS` a side, a cell blocked when any cell
    it stands for is (a 4,000 x 4,000 map would be four times the figure's pixels and take
    gigabytes in the image code). Smaller grids come back unchanged.

    Examples
    --------
    >>> occ = np.zeros((3000, 10), bool); occ[2999, 0] = True
    >>> g = display_grid(OccupancyGrid(occ, 0.1))
    >>> g.shape, g.resolution, bool(g.occupied[-1, 0])
    ((1000, 4), 0.30000000000000004, True)
    """
    rows, cols = grid.shape
    f = -(-max(rows, cols) // DISPLAY_CELLS)
    if f <= 1:
        return grid
    r, c = -(-rows // f), -(-cols // f)
    # padded at the top (row 0) and the right, so that the origin (lower left) stays
    padded = np.zeros((r * f, c * f), dtype=bool)
    padded[r * f - rows :, :cols] = grid.occupied
    small = np.asarray(padded.reshape(r, f, c, f).any(axis=(1, 3)), dtype=bool)
    return OccupancyGrid(small, grid.resolution * f, grid.origin)


def _draw_grid(ax: Axes, grid: OccupancyGrid, influence: float | None) -> None:
    """The occupancy as an image; free cells within ``influence`` of a blocked one shaded."""
    from matplotlib.colors import to_rgba

    grid = display_grid(grid)
    occ = grid.occupied
    rgba = np.zeros((*occ.shape, 4))
    if influence is not None and occ.any():
        zone = _grid_zone(occ, grid.resolution, influence) & ~occ
        rgba[zone] = to_rgba(ZONE_COLOR)
    rgba[occ] = to_rgba(OBSTACLE_COLOR)
    x0, y0, x1, y1 = grid.bounds
    # row 0 is the top of the map, as in an image
    ax.imshow(rgba, extent=(x0, x1, y0, y1), origin="upper", interpolation="nearest", zorder=1)


ZONE_WORK = 2e8  # cells times stencil cells of the exact zone; past it, a distance transform


def _grid_zone(occ: NDArray[np.bool_], resolution: float, influence: float) -> NDArray[np.bool_]:
    """Cells whose centre lies within ``influence`` of a blocked square (map edge excepted).

    Exact by a dilation while that is cheap; an influence of hundreds of cells is shaded from
    the distance transform between cell centres instead (at most half a cell short)."""
    reach = influence / resolution
    if occ.size * (2 * reach + 2) ** 2 > ZONE_WORK:
        return np.asarray(ndimage.distance_transform_edt(~occ) - 0.5 <= reach, dtype=bool)
    k = int(np.ceil(influence / resolution + 0.5))
    off = np.arange(-k, k + 1)
    di, dj = np.meshgrid(off, off, indexing="ij")
    gap = np.hypot(np.maximum(np.abs(di) - 0.5, 0), np.maximum(np.abs(dj) - 0.5, 0))
    grown = ndimage.binary_dilation(occ, structure=gap * resolution <= influence)
    return np.asarray(grown, dtype=bool)


def draw_endpoints(ax: Axes, scenario: Scenario) -> None:
    """Start (white circle) and goal (yellow star), as in the run figures.

    Examples
    --------
    >>> from iapf.plots.experiments import bare_figure
    >>> from iapf.scenarios.builtin import builtin
    >>> ax = bare_figure(2.0, 2.0).add_subplot()
    >>> draw_endpoints(ax, builtin("gnron"))
    >>> [line.get_label() for line in ax.lines]
    ['Start', 'Goal']
    """
    ax.plot(*scenario.start, "o", ms=8, mfc="white", mec="black", mew=1.3, zorder=7, label="Start")
    ax.plot(*scenario.goal, "*", ms=15, mfc="#ffd21f", mec="black", mew=0.9, zorder=7, label="Goal")
