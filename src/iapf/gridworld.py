"""An occupancy grid seen as a world: its obstacles are the connected blocked regions.

Cells are squares of side ``resolution``; distances are exact to those squares. Outside
the grid counts as blocked, so the map's edge is a wall (part of whatever region touches
it). Queries look only at a window around the point, so their cost does not grow with
the size of the map.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from .errors import ParameterError
from .grid import OccupancyGrid
from .world import Nearest

__all__ = ["GridWorld", "dilate"]


@dataclass(frozen=True, eq=False)
class GridWorld:
    """World view of an :class:`~iapf.grid.OccupancyGrid`.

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
    _padded: NDArray[np.bool_] = field(init=False, repr=False)
    _labels: NDArray[np.int64] = field(init=False, repr=False)
    _count: int = field(init=False, repr=False)
    _edt: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        padded = np.pad(self.grid.occupied, 1, constant_values=True)
        labels, count = ndimage.label(padded, structure=np.ones((3, 3), bool))
        edt = ndimage.distance_transform_edt(~padded)
        for name, val in (("_padded", padded), ("_labels", labels.astype(np.int64)), ("_edt", edt)):
            val.setflags(write=False)
            object.__setattr__(self, name, val)
        object.__setattr__(self, "_count", int(count))

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return self.grid.bounds

    @property
    def obstacle_count(self) -> int:
        return self._count

    def _cells_near(
        self, x: float, y: float, reach: float
    ) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Padded (row, col) of blocked cells in the square window of half-side ``reach``."""
        res = self.grid.resolution
        x0, y0 = self.grid.origin
        rows, cols = self._padded.shape
        # padded column j spans x0 + (j - 1) * res; padded row i counts from the top
        c_lo = max(int(np.floor((x - reach - x0) / res)) + 1, 0)
        c_hi = min(int(np.floor((x + reach - x0) / res)) + 1, cols - 1)
        r_top = rows - 2 - int(np.floor((y + reach - y0) / res))
        r_bot = rows - 2 - int(np.floor((y - reach - y0) / res))
        r_lo, r_hi = max(r_top, 0), min(r_bot, rows - 1)
        if c_lo > c_hi or r_lo > r_hi:
            return np.empty(0, np.int64), np.empty(0, np.int64)
        rr, cc = np.nonzero(self._padded[r_lo : r_hi + 1, c_lo : c_hi + 1])
        return rr + r_lo, cc + c_lo

    def _square_bounds(
        self, rr: NDArray[np.int64], cc: NDArray[np.int64]
    ) -> tuple[NDArray[np.float64], ...]:
        res = self.grid.resolution
        x0, y0 = self.grid.origin
        rows = self._padded.shape[0]
        xmin = (x0 + (cc - 1) * res).astype(np.float64)
        ymin = (y0 + (rows - 2 - rr) * res).astype(np.float64)
        return xmin, ymin, xmin + res, ymin + res

    def _reach_bound(self, x: float, y: float) -> float:
        """An upper bound on the distance from (x, y) to the nearest blocked square."""
        res = self.grid.resolution
        x0, y0 = self.grid.origin
        rows, cols = self._padded.shape
        c = min(max(int(np.floor((x - x0) / res)) + 1, 0), cols - 1)
        r = min(max(rows - 2 - int(np.floor((y - y0) / res)), 0), rows - 1)
        return float(self._edt[r, c] + 1.5) * res

    def nearest(self, xy: NDArray[np.float64], reach: float = np.inf) -> Nearest:
        """Nearest point of each blocked region within ``reach`` of ``xy``.

        With an infinite ``reach`` only the regions within a bound on the nearest
        distance are returned (the nearest one always among them).
        """
        x, y = float(xy[0]), float(xy[1])
        x0, y0, x1, y1 = self.grid.bounds
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            # outside the map: inside the blocked ring around it
            ring = int(self._labels[0, 0]) - 1
            return Nearest(np.array([ring]), np.zeros(1), np.array([[x, y]]))
        window = min(reach, self._reach_bound(x, y)) if not np.isfinite(reach) else reach
        rr, cc = self._cells_near(x, y, window)
        if len(rr) == 0:
            return Nearest(np.empty(0, np.int64), np.empty(0), np.empty((0, 2)))
        xmin, ymin, xmax, ymax = self._square_bounds(rr, cc)
        px = np.clip(x, xmin, xmax)
        py = np.clip(y, ymin, ymax)
        d = np.hypot(x - px, y - py)
        lab = self._labels[rr, cc]
        order = np.lexsort((d, lab))
        lab_sorted = lab[order]
        first = order[np.concatenate([[True], lab_sorted[1:] != lab_sorted[:-1]])]
        keep = d[first] <= reach
        first = first[keep]
        ids = lab[first] - 1
        return Nearest(ids.astype(np.int64), d[first], np.stack([px[first], py[first]], axis=1))

    def clearance(self, xy: NDArray[np.float64]) -> float:
        near = self.nearest(np.asarray(xy, dtype=np.float64))
        return float(near.distance.min()) if len(near.ids) else float("inf")

    def segment_clearance(self, a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
        a = np.asarray(a, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        mid = 0.5 * (a + b)
        half = 0.5 * float(np.hypot(*(b - a)))
        reach = half + min(self._reach_bound(*a), self._reach_bound(*b))
        rr, cc = self._cells_near(float(mid[0]), float(mid[1]), reach)
        if len(rr) == 0:
            return float("inf")
        xmin, ymin, xmax, ymax = self._square_bounds(rr, cc)
        return float(_segment_box_distance(a, b, xmin, ymin, xmax, ymax).min())

    def occupancy(self, resolution: float, inflation: float) -> OccupancyGrid:
        """The grid inflated by ``inflation`` metres (only at the grid's own resolution)."""
        if abs(resolution - self.grid.resolution) > 1e-12:
            raise ParameterError(
                f"a grid world rasterises only at its own resolution {self.grid.resolution}, "
                f"got {resolution}"
            )
        return dilate(self.grid, inflation)


def _segment_box_distance(
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    xmin: NDArray[np.float64],
    ymin: NDArray[np.float64],
    xmax: NDArray[np.float64],
    ymax: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Exact distance from segment a-b to each axis-aligned box (0 when they meet)."""
    # Liang-Barsky clip decides intersection
    d = b - a
    t0 = np.zeros_like(xmin)
    t1 = np.ones_like(xmin)
    hit = np.ones(xmin.shape, dtype=bool)
    for p, lo, hi in ((0, xmin, xmax), (1, ymin, ymax)):
        if d[p] == 0.0:
            hit &= (a[p] >= lo) & (a[p] <= hi)
        else:
            ta = (lo - a[p]) / d[p]
            tb = (hi - a[p]) / d[p]
            t0 = np.maximum(t0, np.minimum(ta, tb))
            t1 = np.minimum(t1, np.maximum(ta, tb))
    hit &= t0 <= t1
    # otherwise the distance is attained at a segment end or a box corner
    da = np.hypot(a[0] - np.clip(a[0], xmin, xmax), a[1] - np.clip(a[1], ymin, ymax))
    db = np.hypot(b[0] - np.clip(b[0], xmin, xmax), b[1] - np.clip(b[1], ymin, ymax))
    best = np.minimum(da, db)
    n = len(xmin)
    aa = np.broadcast_to(a, (n, 2))
    bb = np.broadcast_to(b, (n, 2))
    for cx, cy in ((xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax)):
        corner = np.stack([cx, cy], axis=1)
        best = np.minimum(best, _point_segment_rows(corner, aa, bb))
    return np.where(hit, 0.0, best)


def _point_segment_rows(
    p: NDArray[np.float64], a: NDArray[np.float64], b: NDArray[np.float64]
) -> NDArray[np.float64]:
    ab = b - a
    len2 = np.einsum("ij,ij->i", ab, ab)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.einsum("ij,ij->i", p - a, ab) / len2
    t = np.where(len2 > 0, np.clip(t, 0.0, 1.0), 0.0)
    q = a + t[:, None] * ab
    return np.hypot(p[:, 0] - q[:, 0], p[:, 1] - q[:, 1])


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
    k = int(np.ceil(inflation / grid.resolution + 0.5))
    off = np.arange(-k, k + 1)
    di, dj = np.meshgrid(off, off, indexing="ij")
    gap = np.hypot(np.maximum(np.abs(di) - 0.5, 0), np.maximum(np.abs(dj) - 0.5, 0))
    footprint = gap * grid.resolution <= inflation
    # outside the map is blocked, so the map's edge inflates like any wall
    padded = np.pad(grid.occupied, k, constant_values=True)
    grown = ndimage.binary_dilation(padded, structure=footprint)[k:-k, k:-k]
    return OccupancyGrid(grown, grid.resolution, grid.origin)
