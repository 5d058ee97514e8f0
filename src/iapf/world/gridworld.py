"""An occupancy grid seen as a world: its obstacles are the connected blocked regions.

Cells are squares of side ``resolution``; distances are exact to those squares. Outside
the grid counts as blocked, so the map's edge is a wall (part of whatever region touches
it). Queries look only at a window around the point, so their cost does not grow with
the size of the map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from .. import limits
from ..checks import require
from ..errors import ParameterError
from .grid import OccupancyGrid
from .packed import Packed, pack
from .protocol import Nearest
from .queries import PackedQueries, packed_nearest

__all__ = ["GridWorld", "dilate"]

INFLATIONS_KEPT = 8  # inflated grids a world keeps (the oldest goes first)


@dataclass(frozen=True, eq=False)
class GridWorld(PackedQueries):
    """World view of an :class:`~iapf.world.grid.OccupancyGrid`.

    Its obstacles are the 8-connected regions of blocked cells, numbered in the order
    :func:`scipy.ndimage.label` finds them on the grid padded with a blocked ring (the
    ring, outside the map, is part of the region that touches the map's edge). The
    regions are packed as runs of blocked cells along rows (:mod:`iapf.world.queries`).

    Examples
    --------
    >>> occ = np.zeros((9, 9), bool); occ[4, 4] = True
    >>> w = GridWorld(OccupancyGrid(occ, 1.0))
    >>> w.clearance(np.array([2.5, 4.5]))  # 1.5 m left of the blocked square (the map edge: 2.5)
    1.5
    >>> w.clearance(np.array([-3.0, 4.5]))  # outside the map is blocked
    0.0
    """

    grid: OccupancyGrid
    arrays: Packed = field(init=False, repr=False)
    _inflated: dict[float, OccupancyGrid] = field(init=False, repr=False, default_factory=dict)

    def __post_init__(self) -> None:
        require(
            "grid",
            self.grid,
            OccupancyGrid,
            "an OccupancyGrid (iapf.OccupancyGrid(occupied, resolution, origin))",
        )
        padded = np.pad(self.grid.occupied, 1, constant_values=True)
        labels, count = ndimage.label(padded, structure=np.ones((3, 3), bool))
        object.__setattr__(self, "arrays", _pack_grid(self.grid, labels, int(count)))

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return self.grid.bounds

    @property
    def obstacle_count(self) -> int:
        return self.arrays.obstacles

    def nearest(self, xy: NDArray[np.float64], reach: float = np.inf) -> Nearest:
        """Nearest point of each blocked region within ``reach`` of ``xy``.

        With an infinite ``reach``: the regions within the nearest one's distance.
        """
        return packed_nearest(self.arrays, xy, reach)

    def occupancy(self, resolution: float, inflation: float) -> OccupancyGrid:
        """The grid inflated by ``inflation`` metres (only at the grid's own resolution).

        Kept for the world's lifetime (the grids are read-only): a planner asks for the same
        few inflations on every run, and a map's many start/goal pairs share them."""
        if abs(resolution - self.grid.resolution) > 1e-12:
            raise ParameterError(
                f"a grid world rasterises only at its own resolution {self.grid.resolution}, "
                f"got {resolution}"
            )
        key = float(inflation)
        if key not in self._inflated:
            if len(self._inflated) >= INFLATIONS_KEPT:
                self._inflated.pop(next(iter(self._inflated)))
            self._inflated[key] = dilate(self.grid, key)
        return self._inflated[key]


def _pack_grid(grid: OccupancyGrid, labels: NDArray[np.int32], count: int) -> Packed:
    """Runs of blocked cells along each row as boxes, owned by their region; the ring
    outside the map as four boxes reaching far beyond it."""
    occ = grid.occupied
    rows, cols = occ.shape
    res = grid.resolution
    x0, y0 = grid.origin
    edges = np.diff(np.pad(occ, ((0, 0), (1, 1))).astype(np.int8), axis=1)
    r_start, c_start = np.nonzero(edges == 1)
    _, c_stop = np.nonzero(edges == -1)  # same rows, same order
    top, bottom = _stack_runs(r_start, c_start, c_stop)
    boxes = np.stack(
        [
            x0 + c_start[top] * res,
            y0 + (rows - 1 - bottom) * res,
            x0 + c_stop[top] * res,
            y0 + (rows - r_start[top]) * res,
        ],
        axis=1,
    )
    owners = labels[r_start[top] + 1, c_start[top] + 1].astype(np.int64) - 1
    w, h = cols * res, rows * res
    t = max(w, h) + res
    ring = np.array(
        [
            (x0 - t, y0 - t, x0, y0 + h + t),
            (x0 + w, y0 - t, x0 + w + t, y0 + h + t),
            (x0, y0 - t, x0 + w, y0),
            (x0, y0 + h, x0 + w, y0 + h + t),
        ]
    )
    ring_owner = int(labels[0, 0]) - 1
    bucket = max(8.0 * res, 1.0)
    packed = pack(
        np.vstack([boxes, ring]),
        np.concatenate([owners, np.full(4, ring_owner)]),
        [],
        np.empty(0, np.int64),
        count,
        (x0 - res, y0 - res, x0 + w + res, y0 + h + res),
        bucket,
    )
    for arr in packed:
        if isinstance(arr, np.ndarray):
            arr.setflags(write=False)
    return packed


def _stack_runs(
    rows: NDArray[np.int64], starts: NDArray[np.int64], stops: NDArray[np.int64]
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Merge runs that repeat the same columns on consecutive rows into one box.

    Runs come row by row, left to right. Returns, per box, the index of its first (top)
    run and the row of its last (bottom) run. A wall one cell thick along a column
    becomes one box instead of one per row.
    """
    open_box: dict[tuple[int, int], tuple[int, int]] = {}  # columns -> (first run, last row)
    first: list[int] = []
    last: list[int] = []
    for i, (r, a, b) in enumerate(zip(rows.tolist(), starts.tolist(), stops.tolist(), strict=True)):
        key = (a, b)
        prev = open_box.get(key)
        if prev is not None and prev[1] == r - 1:
            box = prev[0]
            last[box] = r
            open_box[key] = (box, r)
        else:
            open_box[key] = (len(first), r)
            first.append(i)
            last.append(r)
    return np.array(first, dtype=np.int64), np.array(last, dtype=np.int64)


def dilate(grid: OccupancyGrid, inflation: float) -> OccupancyGrid:
    """Block every cell whose centre lies within ``inflation`` metres of a blocked square.

    Examples
    --------
    >>> occ = np.zeros((3, 5), bool); occ[1, 2] = True
    >>> dilate(OccupancyGrid(occ, 1.0), 0.6).occupied.astype(int).tolist()
    [[1, 1, 1, 1, 1], [1, 1, 1, 1, 1], [1, 1, 1, 1, 1]]
    >>> occ = np.zeros((5, 7), bool); occ[2, 3] = True
    >>> dilate(OccupancyGrid(occ, 1.0), 0.6).occupied.astype(int)[1:4, 1:6].tolist()
    [[0, 0, 1, 0, 0], [0, 1, 1, 1, 0], [0, 0, 1, 0, 0]]
    """
    if inflation <= 0:
        return grid
    rows, cols = grid.shape
    cells = inflation / grid.resolution
    # every cell centre lies within min(rows, cols) / 2 cells of the blocked outside: all blocked
    if cells >= min(rows, cols) / 2:
        return OccupancyGrid(np.ones(grid.shape, dtype=bool), grid.resolution, grid.origin)
    k = int(np.ceil(cells + 0.5))
    work = float(rows) * cols * (2 * k + 1)
    if work > limits.MAX_INFLATION_WORK:
        raise ParameterError(
            f"inflating a map of {rows} x {cols} cells of {grid.resolution:g} m by {inflation:g} m "
            f"({k} cells) takes {work:.2g} cell tests, over the limit of "
            f"{limits.MAX_INFLATION_WORK:.2g} (iapf.limits.MAX_INFLATION_WORK): use a smaller "
            "robot radius or clearance_margin, or a coarser map"
        )
    # outside the map is blocked, so the map's edge inflates like any wall
    padded = np.pad(grid.occupied, k, constant_values=True)
    # the gap from a cell centre to the square (di, dj) cells away is
    # hypot(max(|di| - 1/2, 0), max(|dj| - 1/2, 0)): the widest |dj| in reach, row by row
    reach = np.array([_reach(abs(di), cells, k) for di in range(-k, k + 1)], dtype=np.int64)
    grown = _inflate(padded, reach, k)[k:-k, k:-k]
    return OccupancyGrid(grown, grid.resolution, grid.origin)


def _reach(di: int, cells: float, k: int) -> int:
    """The largest ``dj`` in ``0..k`` with ``hypot(max(di - 1/2, 0), max(dj - 1/2, 0))`` at most
    ``cells``, or -1: found from the square root, then settled by the same test."""

    def inside(dj: int) -> bool:
        return math.hypot(max(di - 0.5, 0.0), max(dj - 0.5, 0.0)) <= cells

    if not inside(0):
        return -1
    a = max(di - 0.5, 0.0)
    dj = min(k, int(math.sqrt(max(cells * cells - a * a, 0.0)) + 0.5))
    while dj < k and inside(dj + 1):
        dj += 1
    while dj > 0 and not inside(dj):
        dj -= 1
    return dj


@numba.njit(cache=True)
def _inflate(blocked: NDArray[np.bool_], reach: NDArray[np.int64], k: int) -> NDArray[np.bool_]:
    """Cells with a blocked square ``(di, dj)`` away where ``|dj| <= reach[di + k]``.

    The gap grows with each offset, so for each row offset only the nearest blocked square
    along that row matters: one pass finds it for every cell, a second tries the ``2k + 1``
    rows around each cell.
    """
    rows, cols = blocked.shape
    far = 2**40
    along = np.empty((rows, cols), dtype=np.int64)  # cells to the row's nearest blocked one
    for i in range(rows):
        last = -far
        for j in range(cols):
            if blocked[i, j]:
                last = j
            along[i, j] = j - last
        last = far
        for j in range(cols - 1, -1, -1):
            if blocked[i, j]:
                last = j
            along[i, j] = min(along[i, j], last - j)
    out = np.zeros((rows, cols), dtype=np.bool_)
    for i in range(rows):
        lo, hi = max(-k, -i), min(k, rows - 1 - i)
        for j in range(cols):
            for di in range(lo, hi + 1):
                if along[i + di, j] <= reach[di + k]:
                    out[i, j] = True
                    break
    return out
