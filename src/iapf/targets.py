"""Intermediate target points from A* (paper §3): turning points, thinned and spaced.

The A* grid is the world rasterised with obstacles inflated by the robot radius plus a
clearance margin. Its path's turning points are thinned by line of sight (a turning point
is dropped when the straight segment around it keeps the robot at least
``radius + margin / 2`` from every obstacle, checked exactly on the world), then long
straight stretches get evenly spaced extra targets so that no two targets are more than
``target_spacing`` apart (the paper's corridor sub-targets).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from . import limits
from .astar import astar, turning_points
from .config import IAPFConfig
from .errors import ParameterError
from .grid import OccupancyGrid
from .gridsearch import GridPath
from .gridworld import GridWorld
from .jps import jps
from .packed import Packed, packed_clearance, packed_segment_clearance
from .shapes import ShapeWorld
from .sightlines import thin_bounded
from .world import World

__all__ = [
    "PlanningGrids",
    "planning_grids",
    "grid_route",
    "thin_by_sight",
    "space_targets",
    "astar_targets",
    "centre_targets",
]


@dataclass(frozen=True, eq=False)
class PlanningGrids:
    """The A* grid (radius + margin) and the tighter fallback grid (radius only)."""

    margin: OccupancyGrid
    tight: OccupancyGrid


def planning_grids(world: World, radius: float, cfg: IAPFConfig) -> PlanningGrids:
    """Rasterise ``world`` for A*: obstacles inflated by ``radius + clearance_margin``."""
    if isinstance(world, GridWorld):
        res = world.grid.resolution
        return PlanningGrids(
            world.occupancy(res, radius + cfg.clearance_margin), world.occupancy(res, radius)
        )
    if isinstance(world, ShapeWorld):
        res = cfg.grid_resolution
        return PlanningGrids(
            world.occupancy(res, radius + cfg.clearance_margin), world.occupancy(res, radius)
        )
    raise TypeError(f"cannot rasterise a {type(world).__name__}")


def _free_cell(
    grids: PlanningGrids, xy: NDArray[np.float64]
) -> tuple[OccupancyGrid, tuple[int, int]]:
    """The grid to search and the cell of ``xy`` on it.

    A point that lies within the margin (but is valid for the robot) is searched on the
    tight grid; a point whose own cell is blocked only because the cell's centre is
    closer than the point itself gets that cell opened.
    """
    rc = grids.margin.xy_to_rc(xy)
    rows, cols = grids.margin.shape
    r = int(np.clip(rc[0], 0, rows - 1))
    c = int(np.clip(rc[1], 0, cols - 1))
    if not grids.margin.occupied[r, c]:
        return grids.margin, (r, c)
    return grids.tight, (r, c)


def grid_route(
    world: World,
    grids: PlanningGrids,
    start: NDArray[np.float64],
    goal: NDArray[np.float64],
    cfg: IAPFConfig,
) -> tuple[GridPath, OccupancyGrid]:
    """A* from the cell of ``start`` to the cell of ``goal``; returns the path and its grid."""
    grid_s, s = _free_cell(grids, start)
    grid_g, g = _free_cell(grids, goal)
    # the margin grid first; where the margin closes a passage, the radius-only grid
    candidates = [grids.tight] if grids.tight in (grid_s, grid_g) else [grids.margin, grids.tight]
    for grid in candidates:
        occ = grid.occupied
        if occ[s] or occ[g]:
            occ = occ.copy()
            occ[s] = False
            occ[g] = False
        search = jps if cfg.global_planner == "jps" else astar
        route = search(occ, s, g, heuristic=cfg.heuristic)
        if route:
            break
    return route, grid


def thin_by_sight(
    world: World, points: NDArray[np.float64], clearance: float
) -> NDArray[np.float64]:
    """Keep only the points needed so that every segment keeps ``clearance``.

    Greedy: from each kept point, jump to the farthest later point in sight.

    Examples
    --------
    >>> w = ShapeWorld((10.0, 10.0))
    >>> thin_by_sight(w, np.array([[1.0, 1.0], [2.0, 2.0], [3.0, 2.0], [5.0, 5.0]]), 0.5).tolist()
    [[1.0, 1.0], [5.0, 5.0]]
    """
    if len(points) <= 2:
        return points.copy()
    pts = np.ascontiguousarray(points, np.float64)
    # exact while within a work budget (every ordinary path), then in O(n log n) sight lines
    return points[thin_bounded(world.arrays, pts, clearance, limits.MAX_SIGHT_WORK)]


def centre_targets(
    world: World, points: NDArray[np.float64], clearance: float, reach: float
) -> NDArray[np.float64]:
    """Slide each inner point sideways to where it is clear of obstacles by ``reach``.

    A shortest path hugs obstacles, so its turning points sit near corners and walls,
    where the repulsion pushes the robot off the line it is attracted along. Each inner
    point moves along the normal of its neighbours' chord, by the smallest offset (at most
    ``reach``) that brings its clearance to ``reach`` or, where no offset does, that
    maximises it (the middle of a corridor or a door). A move that would bring a segment
    to its neighbours closer than ``clearance`` to an obstacle is not made.

    Examples
    --------
    >>> w = ShapeWorld((10.0, 4.0), rectangles=[(3.0, 0.0, 7.0, 1.5), (3.0, 2.5, 7.0, 4.0)])
    >>> centre_targets(w, np.array([[1.0, 2.0], [5.0, 1.7], [9.0, 2.0]]), 0.1, 1.5).tolist()
    [[1.0, 2.0], [5.0, 2.0], [9.0, 2.0]]
    """
    offsets = np.linspace(-reach, reach, 2 * int(np.ceil(reach / 0.05)) + 1)
    offsets = offsets[np.argsort(np.abs(offsets), kind="stable")]
    return _centre(world.arrays, np.array(points, dtype=np.float64), clearance, reach, offsets)


@numba.njit(cache=True)
def _centre(
    w: Packed,
    out: NDArray[np.float64],
    clearance: float,
    reach: float,
    offsets: NDArray[np.float64],
) -> NDArray[np.float64]:
    clear = np.empty(len(offsets))
    for i in range(1, len(out) - 1):
        cx, cy = out[i + 1, 0] - out[i - 1, 0], out[i + 1, 1] - out[i - 1, 1]
        length = math.hypot(cx, cy)
        if length == 0.0:
            continue
        nx, ny = -cy / length, cx / length
        # offsets go outwards from 0: the first that clears by reach is the answer
        j = 0
        while j < len(offsets):
            px, py = out[i, 0] + offsets[j] * nx, out[i, 1] + offsets[j] * ny
            clear[j] = min(packed_clearance(w, px, py, reach), reach)
            if clear[j] >= reach:
                break
            j += 1
        if j == len(offsets):  # none does: the most clearance, the smallest offset first
            top = clear.max() - 1e-9
            j = 0
            while clear[j] < top:
                j += 1
        bx, by = out[i, 0] + offsets[j] * nx, out[i, 1] + offsets[j] * ny
        if packed_segment_clearance(w, out[i - 1, 0], out[i - 1, 1], bx, by, clearance) >= (
            clearance
        ) and packed_segment_clearance(w, bx, by, out[i + 1, 0], out[i + 1, 1], clearance) >= (
            clearance
        ):
            out[i, 0] = bx
            out[i, 1] = by
    return out


def space_targets(points: NDArray[np.float64], spacing: float) -> NDArray[np.float64]:
    """Insert evenly spaced points so that no two consecutive points are over ``spacing`` apart.

    Examples
    --------
    >>> space_targets(np.array([[0.0, 0.0], [7.0, 0.0]]), 3.0).round(4).tolist()
    [[0.0, 0.0], [2.3333, 0.0], [4.6667, 0.0], [7.0, 0.0]]
    """
    # the count is known before a point is made: a spacing far below the path's length
    # (1e-6 m on a 20 m path) would make millions of targets
    legs = np.hypot(*np.diff(points, axis=0).T)
    count = float(np.sum(np.ceil(legs / spacing - 1e-9))) + 1
    if count > limits.MAX_TARGETS:
        raise ParameterError(
            f"target_spacing {spacing:g} m would set {count:.0f} targets on a path of "
            f"{float(legs.sum()):.4g} m, over the limit of {limits.MAX_TARGETS} "
            "(iapf.limits.MAX_TARGETS): use a larger target_spacing"
        )
    out = [points[0]]
    for a, b in zip(points[:-1], points[1:], strict=True):
        pieces = int(np.ceil(float(np.hypot(*(b - a))) / spacing - 1e-9))
        for k in range(1, pieces):
            out.append(a + (b - a) * (k / pieces))
        out.append(b)
    return np.array(out, dtype=np.float64)


def astar_targets(
    world: World,
    grids: PlanningGrids,
    start: NDArray[np.float64],
    goal: NDArray[np.float64],
    radius: float,
    cfg: IAPFConfig,
) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """Targets towards ``goal`` (start excluded, goal last) and the raw A* path in metres.

    None when A* finds no path.
    """
    route, grid = grid_route(world, grids, start, goal, cfg)
    if not route:
        return None
    path_xy = grid.rc_to_xy(route.cells)
    turns = grid.rc_to_xy(turning_points(route.cells))
    turns[0] = start
    turns[-1] = goal
    if len(turns) == 1:
        turns = np.array([start, goal])
    sight = radius + 0.5 * cfg.clearance_margin
    thinned = thin_by_sight(world, turns, sight)
    spaced = space_targets(thinned, cfg.target_spacing)
    centred = centre_targets(world, spaced, sight, radius + cfg.rho0)
    return centred[1:], path_xy
