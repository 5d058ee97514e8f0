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
from ..search.astar import SEARCHES as ASTAR_KERNELS
from ..search.astar import astar
from ..search.common import EMPTY_CELLS, SHARED_POOL, GridPath, as_heuristic, run
from ..search.components import free_regions
from ..search.core import pad_free, read_only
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
    grid = grids.margin
    rows, cols = grid.shape
    ox, oy = grid.origin
    # the cell of OccupancyGrid.xy_to_rc, in plain floats (the same floor of the same quotient)
    col = math.floor((float(xy[0]) - ox) / grid.resolution)
    row = rows - 1 - math.floor((float(xy[1]) - oy) / grid.resolution)
    r = min(max(row, 0), rows - 1)
    c = min(max(col, 0), cols - 1)
    if not grid.occupied[r, c]:
        return grids.margin, (r, c)
    return grids.tight, (r, c)


_REGIONS: weakref.WeakKeyDictionary[OccupancyGrid, NDArray[np.int32]] = weakref.WeakKeyDictionary()
"""The free regions (:func:`iapf.search.components.free_regions`) of each grid on which a
search found no path, for as long as the grid lives (a world keeps its grids)."""

_NO_ROUTE = GridPath(Status.NO_PATH, EMPTY_CELLS, math.inf)

_PADDED: weakref.WeakKeyDictionary[OccupancyGrid, NDArray[np.bool_]] = weakref.WeakKeyDictionary()
"""The padded free mask that :func:`iapf.astar` builds on every call, kept with each grid
it searched (a world keeps its grids, so later plans on it search at once)."""


def _astar(grid: OccupancyGrid, s: tuple[int, int], g: tuple[int, int], heuristic: str) -> GridPath:
    """``iapf.astar(grid.occupied, s, g, heuristic=heuristic)`` for two cells on the grid,
    on the grid's kept padded mask."""
    octile = as_heuristic(heuristic)
    free = _PADDED.get(grid)
    rows, cols = grid.shape[0] + 2, grid.shape[1] + 2
    if free is None:
        free = np.empty(rows * cols, dtype=np.bool_)
        pad_free(read_only(grid.occupied), free)
        _PADDED[grid] = free
    scratch = SHARED_POOL.take(rows * cols)
    try:
        flat_s = (s[0] + 1) * cols + s[1] + 1
        flat_g = (g[0] + 1) * cols + g[1] + 1
        return run(ASTAR_KERNELS[octile], free, cols, flat_s, flat_g, scratch)
    finally:
        SHARED_POOL.give(scratch)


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
    if search is astar:
        route = _astar(grid, s, g, cfg.heuristic)
    else:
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


@numba.njit(cache=True)
def _cell_centres(
    cells: NDArray[np.int64], res: float, ox: float, oy: float, rows: int
) -> NDArray[np.float64]:
    """The centres of ``cells`` in metres, as :meth:`OccupancyGrid.rc_to_xy` computes them."""
    out = np.empty((len(cells), 2))
    for k in range(len(cells)):
        out[k, 0] = ox + (cells[k, 1] + 0.5) * res
        out[k, 1] = oy + (rows - 1 - cells[k, 0] + 0.5) * res
    return out


@inlined
def _set_ends(
    points: NDArray[np.float64], start: NDArray[np.float64], goal: NDArray[np.float64]
) -> None:
    """``points[0] = start`` and ``points[-1] = goal``, coordinate by coordinate: a row
    assigned from an array would compile numba's shape-mismatch error (its message
    formatting: seconds on a first run)."""
    last = len(points) - 1
    points[0, 0], points[0, 1] = start[0], start[1]
    points[last, 0], points[last, 1] = goal[0], goal[1]


@numba.njit(cache=True)
def _thinned(
    w: Packed, points: NDArray[np.float64], clearance: float, budget: float
) -> NDArray[np.float64]:
    """:func:`thin_by_sight` of ``points``, compiled."""
    if len(points) <= 2:
        return points.copy()
    return points[thin_bounded(w, points, clearance, budget)]


@numba.njit(cache=True)
def _route_targets(
    w: Packed,
    cells: NDArray[np.int64],
    res: float,
    ox: float,
    oy: float,
    rows: int,
    start: NDArray[np.float64],
    goal: NDArray[np.float64],
    sight: float,
    reach: float,
    budget: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A route's cells in metres, and its targets: the turning points (the route's first
    and last cell replaced by ``start`` and ``goal``), thinned by line of sight keeping
    ``sight``, centred up to ``reach``, without the start. In one call, as
    :func:`astar_targets` describes them."""
    path = _cell_centres(cells, res, ox, oy, rows)
    n = len(cells)
    keep = np.ones(n, dtype=np.bool_)
    for k in range(1, n - 1):  # the cells where the route changes direction
        keep[k] = (
            cells[k + 1, 0] - cells[k, 0] != cells[k, 0] - cells[k - 1, 0]
            or cells[k + 1, 1] - cells[k, 1] != cells[k, 1] - cells[k - 1, 1]
        )
    turns = path[keep] if n > 1 else np.empty((2, 2))
    _set_ends(turns, start, goal)
    thinned = _thinned(w, turns, sight, budget)
    return path, _centre(w, thinned, sight, reach)[1:]


@numba.njit(cache=True)
def _pulled(
    w: Packed,
    cells: NDArray[np.int64],
    res: float,
    ox: float,
    oy: float,
    rows: int,
    start: NDArray[np.float64],
    goal: NDArray[np.float64],
    clearance: float,
    budget: float,
) -> NDArray[np.float64]:
    """A route's every cell in metres, its first and last replaced by ``start`` and
    ``goal``, thinned by line of sight keeping ``clearance``."""
    pts = _cell_centres(cells, res, ox, oy, rows) if len(cells) > 1 else np.empty((2, 2))
    _set_ends(pts, start, goal)
    return _thinned(w, pts, clearance, budget)


def string_pulled(
    world: World,
    grid: OccupancyGrid,
    route: GridPath,
    start: NDArray[np.float64],
    goal: NDArray[np.float64],
    clearance: float,
) -> NDArray[np.float64]:
    """The points of a route from ``start`` to ``goal`` on ``grid`` that
    :func:`thin_by_sight` keeps (every cell a candidate).

    Examples
    --------
    >>> from iapf import ShapeWorld
    >>> w = ShapeWorld((4.0, 4.0))
    >>> grids = planning_grids(w, 0.0, IAPFConfig(grid_resolution=1.0, clearance_margin=0.0))
    >>> route, grid, _ = grid_route(w, grids, np.array([0.5, 0.5]), np.array([3.5, 2.5]),
    ...                             IAPFConfig(grid_resolution=1.0, clearance_margin=0.0))
    >>> string_pulled(w, grid, route, np.array([0.5, 0.5]), np.array([3.5, 2.5]), 0.1).tolist()
    [[0.5, 0.5], [3.5, 2.5]]
    """
    ox, oy = grid.origin
    return _pulled(
        world.arrays, route.cells, grid.resolution, ox, oy, grid.shape[0],
        np.asarray(start, np.float64), np.asarray(goal, np.float64), clearance,
        limits.MAX_SIGHT_WORK,
    )  # fmt: skip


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
    ox, oy = grid.origin
    # the chain keeps the margin that its route kept
    path_xy, targets = _route_targets(
        world.arrays, route.cells, grid.resolution, ox, oy, grid.shape[0],
        np.asarray(start, np.float64), np.asarray(goal, np.float64), radius + margin,
        radius + cfg.rho0, limits.MAX_SIGHT_WORK,
    )  # fmt: skip
    return targets, path_xy
