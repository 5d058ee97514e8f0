"""Intermediate target points from A* (paper §3): turning points, thinned and placed.

The A* grid is the world rasterised with obstacles inflated by the robot radius plus a
clearance margin (half and a quarter of it, then none, where the margin closes the way).
The path's turning points are thinned by line of sight (a turning point is dropped when
the straight segment past it keeps the robot the margin its route kept from every
obstacle, checked exactly on the world), then each inner target slides sideways to where
its two segments keep clear by up to ``rho0``. The robot is attracted to a point that
slides along this chain of targets (:mod:`iapf.field.chain`).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from .. import limits
from ..nrtfree import inlined
from ..search.astar import astar
from ..search.common import EMPTY_CELLS, GridPath, turning_points
from ..search.components import free_regions
from ..search.jps import jps
from ..search.registry import get_search
from ..status import Status
from ..world.grid import OccupancyGrid
from ..world.gridworld import GridWorld
from ..world.packed import Packed
from ..world.protocol import World
from ..world.queries import part_buffer, parts_in_box, segment_clearance_among
from .config import IAPFConfig
from .sightlines import thin_bounded

__all__ = [
    "PlanningGrids",
    "planning_grids",
    "grid_route",
    "thin_by_sight",
    "astar_targets",
    "centre_targets",
]


MARGIN_FALLBACKS = (0.5, 0.25)
"""Where the whole margin closes a passage, the route is searched again with these
fractions of it, before the grid inflated by the radius alone."""


@dataclass(frozen=True, eq=False)
class PlanningGrids:
    """The A* grid (obstacles inflated by ``radius + clearance``) and the tight fallback
    grid (``radius`` only)."""

    margin: OccupancyGrid
    tight: OccupancyGrid
    radius: float = 0.0
    clearance: float = 0.0


def planning_grids(world: World, radius: float, cfg: IAPFConfig) -> PlanningGrids:
    """Rasterise ``world`` for A*: obstacles inflated by ``radius + clearance_margin``."""
    # a grid world is searched at its own cells; any other world at the config's resolution
    res = world.grid.resolution if isinstance(world, GridWorld) else cfg.grid_resolution
    return PlanningGrids(
        world.occupancy(res, radius + cfg.clearance_margin),
        world.occupancy(res, radius),
        float(radius),
        float(cfg.clearance_margin),
    )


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


_REGIONS: weakref.WeakKeyDictionary[OccupancyGrid, NDArray[np.int32]] = weakref.WeakKeyDictionary()
"""The free regions (:func:`iapf.search.components.free_regions`) of each grid on which a
search found no path, for as long as the grid lives (a world keeps its grids)."""

_NO_ROUTE = GridPath(Status.NO_PATH, EMPTY_CELLS, math.inf)


def _search_route(
    grid: OccupancyGrid, s: tuple[int, int], g: tuple[int, int], cfg: IAPFConfig
) -> GridPath:
    """The search of ``cfg`` from cell ``s`` to cell ``g`` on ``grid`` (both opened).

    On a grid where a built-in search once found no path (it expanded the start's whole
    region to learn that), the grid's free regions are labelled; a later query between
    two regions is answered from them, with no search (A* and JPS move alike: a path
    exists exactly when the two cells share a region).
    """
    search = get_search(cfg.global_planner)
    occ = grid.occupied
    if occ[s] or occ[g]:
        occ = occ.copy()
        occ[s] = False
        occ[g] = False
        return search(occ, s, g, heuristic=cfg.heuristic)
    builtin = search is astar or search is jps
    regions = _REGIONS.get(grid) if builtin else None
    if regions is not None and regions[s] != regions[g]:
        return _NO_ROUTE
    route = search(occ, s, g, heuristic=cfg.heuristic)
    if not route and builtin and regions is None:
        _REGIONS[grid] = free_regions(occ)
    return route


def grid_route(
    world: World,
    grids: PlanningGrids,
    start: NDArray[np.float64],
    goal: NDArray[np.float64],
    cfg: IAPFConfig,
) -> tuple[GridPath, OccupancyGrid, float]:
    """A* from the cell of ``start`` to the cell of ``goal``: the path, its grid and the
    margin that grid keeps beyond the radius.

    The grid inflated by the whole margin first; where that closes a passage, by the
    fractions :data:`MARGIN_FALLBACKS` of it, then by the radius alone, so that a route keeps
    as much of the margin as the way allows.
    """
    grid_s, s = _free_cell(grids, start)
    grid_g, g = _free_cell(grids, goal)
    candidates: list[tuple[OccupancyGrid | None, float]] = [(grids.tight, 0.0)]
    if grids.tight not in (grid_s, grid_g) and grids.clearance > 0.0:
        fallbacks = [(None, f * grids.clearance) for f in MARGIN_FALLBACKS]
        candidates = [(grids.margin, grids.clearance), *fallbacks, (grids.tight, 0.0)]
    get_search(cfg.global_planner)  # an unknown name is an error before any rasterising
    res = grids.margin.resolution
    grid, margin = grids.tight, 0.0
    for candidate, margin in candidates:
        grid = candidate if candidate is not None else world.occupancy(res, grids.radius + margin)
        route = _search_route(grid, s, g, cfg)
        if route:
            break
    return route, grid, margin


def thin_by_sight(
    world: World, points: NDArray[np.float64], clearance: float
) -> NDArray[np.float64]:
    """Keep only the points needed so that every segment keeps ``clearance``.

    Greedy: from each kept point, jump to the farthest later point in sight.

    Examples
    --------
    >>> from iapf import ShapeWorld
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
    """Slide each inner point sideways to where its two segments keep clear by ``reach``.

    A shortest path hugs obstacles, so its turning points sit near corners and walls, and
    the segments between them graze what they turn round. Each inner point moves along
    the normal of its neighbours' chord (by at most ``reach``) to where the nearer of its
    two segments keeps the most clearance, up to ``reach`` (the smallest such move): the
    middle of a door or a corridor where the way is narrow, a berth of ``reach`` round a
    corner where there is room. A point moves only where that clearance grows and stays
    at least ``clearance``.

    Examples
    --------
    >>> from iapf import ShapeWorld
    >>> w = ShapeWorld((10.0, 4.0), rectangles=[(3.0, 0.0, 7.0, 1.5), (3.0, 2.5, 7.0, 4.0)])
    >>> centre_targets(w, np.array([[1.0, 2.0], [5.0, 1.7], [9.0, 2.0]]), 0.1, 1.5).tolist()
    [[1.0, 2.0], [5.0, 2.0], [9.0, 2.0]]
    """
    return _centre(world.arrays, np.array(points, dtype=np.float64), clearance, reach)


CENTRE_COARSE, CENTRE_FINE = 12, 10
"""The sideways search of :func:`centre_targets`: ``2 * CENTRE_COARSE + 1`` offsets across
``[-reach, reach]``, then ``2 * CENTRE_FINE + 1`` across the coarse step around the best."""


@inlined
def _bottleneck(
    w: Packed,
    ax: float,
    ay: float,
    px: float,
    py: float,
    bx: float,
    by: float,
    cap: float,
    near: NDArray[np.int64],
    count: int,
) -> float:
    """The clearance of segments a-p and p-b together, up to ``cap``, among the parts
    ``near[:count]`` (every part within ``cap`` of either segment)."""
    c = segment_clearance_among(w, near, count, ax, ay, px, py, cap)
    return segment_clearance_among(w, near, count, px, py, bx, by, c)


@inlined
def _best_offset(
    w: Packed,
    out: NDArray[np.float64],
    i: int,
    nx: float,
    ny: float,
    lo: float,
    hi: float,
    count: int,
    cap: float,
    near: NDArray[np.int64],
    parts: int,
) -> tuple[float, float]:
    """The offset in ``[lo, hi]`` (``count`` steps each way from their middle, outwards) of
    the greatest bottleneck, the first to reach ``cap``; with that bottleneck."""
    mid = 0.5 * (lo + hi)
    half = 0.5 * (hi - lo)
    best_o, best_c = mid, -1.0
    for k in range(count + 1):
        for sign in (1.0, -1.0):
            if k == 0 and sign < 0.0:
                continue
            o = mid + sign * half * k / count
            c = _bottleneck(
                w,
                out[i - 1, 0],
                out[i - 1, 1],
                out[i, 0] + o * nx,
                out[i, 1] + o * ny,
                out[i + 1, 0],
                out[i + 1, 1],
                cap,
                near,
                parts,
            )
            if c > best_c + 1e-12:
                best_o, best_c = o, c
            if best_c >= cap:
                return best_o, best_c
    return best_o, best_c


@numba.njit(cache=True)
def _centre(
    w: Packed, out: NDArray[np.float64], clearance: float, reach: float
) -> NDArray[np.float64]:
    step = reach / CENTRE_COARSE
    near = part_buffer(w)
    for i in range(1, len(out) - 1):
        cx, cy = out[i + 1, 0] - out[i - 1, 0], out[i + 1, 1] - out[i - 1, 1]
        length = math.hypot(cx, cy)
        if length == 0.0:
            continue
        nx, ny = -cy / length, cx / length
        # the parts within ``reach`` of any segment tried: the segments lie in the box of
        # both neighbours and the farthest offsets either way (the fine search reaches a
        # coarse step past the coarse one's ends); a little wider, so that no rounding of
        # an offset point can take a part within reach of it out of the list
        side = reach + step
        pad = 1.0001 * reach + 1e-6
        xlo = min(out[i - 1, 0], out[i + 1, 0], out[i, 0] - side * abs(nx)) - pad
        xhi = max(out[i - 1, 0], out[i + 1, 0], out[i, 0] + side * abs(nx)) + pad
        ylo = min(out[i - 1, 1], out[i + 1, 1], out[i, 1] - side * abs(ny)) - pad
        yhi = max(out[i - 1, 1], out[i + 1, 1], out[i, 1] + side * abs(ny)) + pad
        parts = parts_in_box(w, xlo, ylo, xhi, yhi, near)
        now = _bottleneck(
            w,
            out[i - 1, 0],
            out[i - 1, 1],
            out[i, 0],
            out[i, 1],
            out[i + 1, 0],
            out[i + 1, 1],
            reach,
            near,
            parts,
        )
        if now >= reach:
            continue
        o, c = _best_offset(w, out, i, nx, ny, -reach, reach, CENTRE_COARSE, reach, near, parts)
        if c < reach:
            o, c = _best_offset(
                w, out, i, nx, ny, o - step, o + step, CENTRE_FINE, reach, near, parts
            )
        if c > now + 1e-9 and c >= clearance:
            out[i, 0] += o * nx
            out[i, 1] += o * ny
    return out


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
    route, grid, margin = grid_route(world, grids, start, goal, cfg)
    if not route:
        return None
    path_xy = grid.rc_to_xy(route.cells)
    turns = grid.rc_to_xy(turning_points(route.cells))
    turns[0] = start
    turns[-1] = goal
    if len(turns) == 1:
        turns = np.array([start, goal])
    # the chain keeps the margin that its route kept
    sight = radius + margin
    thinned = thin_by_sight(world, turns, sight)
    centred = centre_targets(world, thinned, sight, radius + cfg.rho0)
    return centred[1:], path_xy
