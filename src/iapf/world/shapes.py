"""A rectangular floor with rectangle and polygon obstacles, queried exactly.

The floor's border is a wall: four thin rectangles just outside it are obstacles too.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import limits
from ..checks import as_real
from ..errors import MapError, ParameterError, ScenarioError
from .geometry import polygon_is_simple
from .grid import OccupancyGrid
from .packed import Packed, pack
from .protocol import Nearest
from .queries import PackedQueries, packed_nearest, packed_raster

__all__ = ["ShapeWorld", "index_entries", "raster_work"]

_BORDER = 1.0  # border walls as drawn, and the margin of the bucket grid, metres
BUCKET = 1.0  # side of a bucket of the obstacle index, metres
POLYGON_EDGE_COST = 10  # a polygon edge costs the rasteriser about ten box tests
RASTERS_KEPT = 4  # rasterised grids a world keeps, the oldest going first (a plan asks for
# up to four: the margin's, the radius's and two fallbacks between them)
RASTER_KEPT_CELLS = 2**22  # a larger grid (16 MB and more at 4,000 x 4,000) is not kept


def _is_number(v: object) -> bool:
    """An int or float (numpy's too), not a bool: ``[true, 10]`` is no size."""
    return not isinstance(v, bool | np.bool_) and isinstance(
        v, int | float | np.integer | np.floating
    )


def _reals(values: object, count: int | None) -> tuple[float, ...] | None:
    """``values`` as floats (perhaps not finite) when it is a sequence of ``count`` numbers."""
    if isinstance(values, np.ndarray):
        if values.ndim != 1 or values.dtype.kind not in "iuf":
            return None
        items = values.tolist()
    elif isinstance(values, str | bytes) or not hasattr(values, "__len__"):
        return None
    else:
        items = list(values)  # type: ignore[call-overload]
    if (count is not None and len(items) != count) or not all(_is_number(v) for v in items):
        return None
    try:
        return tuple(float(v) for v in items)
    except OverflowError:  # an int past float range
        return None


def index_entries(width: float, height: float, part_boxes: NDArray[np.float64]) -> float:
    """Entries of the obstacle index of a ``width x height`` floor holding parts with these
    bounding boxes ``(N, 4)``: a bucket per ``BUCKET`` metres of the floor and its margin, and
    one per bucket each part covers (as :func:`iapf.world.packed.pack` builds it). A float, so that
    an absurd floor gives a large number, not an overflow.

    Examples
    --------
    >>> index_entries(10.0, 5.0, np.array([[4.0, 0.0, 5.0, 3.0]]))
    99.0
    """
    cols, rows = math.ceil(width / BUCKET) + 2, math.ceil(height / BUCKET) + 2
    boxes = np.asarray(part_boxes, dtype=np.float64).reshape(-1, 4)
    x0, y0 = np.maximum(boxes[:, 0], -BUCKET), np.maximum(boxes[:, 1], -BUCKET)
    x1, y1 = np.minimum(boxes[:, 2], width + BUCKET), np.minimum(boxes[:, 3], height + BUCKET)
    ok = (x1 >= x0) & (y1 >= y0)
    covered = (np.floor((x1 - x0) / BUCKET) + 2) * (np.floor((y1 - y0) / BUCKET) + 2)
    return float(rows) * float(cols) + float(covered[ok].sum())


def raster_work(
    part_boxes: NDArray[np.float64],
    part_cost: NDArray[np.float64],
    shape: tuple[int, int],
    resolution: float,
    inflation: float,
) -> float:
    """Cell tests :func:`iapf.world.queries.packed_raster` makes on a grid of ``shape`` (rows, cols)
    from the origin: each part tests the cells of its inflated bounding box, at ``part_cost``
    each (1 for a box, ``POLYGON_EDGE_COST`` per edge for a polygon)."""
    rows, cols = shape
    boxes = np.asarray(part_boxes, dtype=np.float64).reshape(-1, 4)
    nx = (
        np.clip(
            np.minimum(boxes[:, 2] + inflation, cols * resolution)
            - np.maximum(boxes[:, 0] - inflation, 0.0),
            0.0,
            None,
        )
        / resolution
        + 1.0
    )
    ny = (
        np.clip(
            np.minimum(boxes[:, 3] + inflation, rows * resolution)
            - np.maximum(boxes[:, 1] - inflation, 0.0),
            0.0,
            None,
        )
        / resolution
        + 1.0
    )
    return float(np.sum(np.minimum(nx, cols) * np.minimum(ny, rows) * part_cost))


def _rect_vertices(r: Sequence[float]) -> NDArray[np.float64]:
    x0, y0, x1, y1 = r
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64)


def _shown(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _check_rectangle(i: int, r: Sequence[float], size: tuple[float, float]) -> tuple[float, ...]:
    vals = _reals(r, None)
    if vals is None:
        raise ScenarioError(
            f"rectangle {i} must be 4 numbers [xmin, ymin, xmax, ymax], got {_shown(r)}"
        )
    if len(vals) != 4 or not all(np.isfinite(vals)):
        raise ScenarioError(
            f"rectangle {i} must be 4 finite numbers [xmin, ymin, xmax, ymax], got {_shown(r)}"
        )
    x0, y0, x1, y1 = vals
    if not (x1 > x0 and y1 > y0):
        raise ScenarioError(f"rectangle {i} must have xmax > xmin and ymax > ymin, got {list(r)}")
    return vals


def _check_polygon(i: int, p: ArrayLike) -> NDArray[np.float64]:
    if isinstance(p, np.ndarray):
        if p.dtype.kind not in "iuf":
            raise ScenarioError(f"polygon {i} must hold numbers, got an array of {p.dtype}")
    elif isinstance(p, str | bytes) or not hasattr(p, "__len__"):
        raise ScenarioError(f"polygon {i} must be a list of [x, y] points, got {_shown(p)}")
    else:
        for k, point in enumerate(p):  # type: ignore[arg-type]
            if _reals(point, 2) is None:
                raise ScenarioError(
                    f"polygon {i} must be a list of [x, y] points, got {_shown(point)} at {k}"
                )
    try:
        v = np.array(p, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ScenarioError(f"polygon {i} must be a list of [x, y] points: {exc}") from None
    if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3:
        raise ScenarioError(f"polygon {i} must have at least 3 [x, y] points, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ScenarioError(f"polygon {i} has a non-finite coordinate")
    if len(v) > limits.MAX_POLYGON_VERTICES:
        raise ScenarioError(
            f"polygon {i} has {len(v)} vertices, over the limit of {limits.MAX_POLYGON_VERTICES} "
            "(iapf.limits.MAX_POLYGON_VERTICES)"
        )
    if not polygon_is_simple(v):
        raise ScenarioError(f"polygon {i} is not simple: two of its edges cross")
    area = 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    if abs(area) <= 1e-12:
        raise ScenarioError(f"polygon {i} has zero area")
    v.setflags(write=False)
    return v


@dataclass(frozen=True, eq=False)
class ShapeWorld(PackedQueries):
    """A floor ``[0, width] x [0, height]`` with rectangles and simple polygons.

    Obstacle ids: rectangles first, then polygons, then the four border walls
    (left, right, bottom, top).

    Examples
    --------
    >>> w = ShapeWorld((10.0, 5.0), rectangles=[(4.0, 1.0, 6.0, 3.0)])
    >>> w.obstacle_count
    5
    >>> round(w.clearance(np.array([2.0, 2.0])), 6)
    2.0
    >>> w.segment_clearance(np.array([3.0, 2.0]), np.array([7.0, 2.0]))
    0.0
    """

    size: tuple[float, float]
    rectangles: Sequence[Sequence[float]] = ()
    polygons: Sequence[ArrayLike] = ()
    arrays: Packed = field(init=False, repr=False)
    _rasters: dict[tuple[float, float], OccupancyGrid] = field(
        init=False, repr=False, default_factory=dict
    )

    def __post_init__(self) -> None:
        sides = _reals(self.size, 2)
        if sides is None:
            raise ScenarioError(
                f"size must be [width, height], two numbers, got {_shown(self.size)}"
            )
        w, h = sides
        if not (np.isfinite(w) and np.isfinite(h) and w > 0 and h > 0):
            raise ScenarioError(f"size must be two numbers > 0, got {list(self.size)}")
        if max(w, h) > limits.MAX_WORLD_SIDE:
            raise ScenarioError(
                f"size must be at most {limits.MAX_WORLD_SIDE:g} m a side, got [{w:g}, {h:g}] "
                "(iapf.limits.MAX_WORLD_SIDE)"
            )
        size = (w, h)
        for label, value in (("rectangles", self.rectangles), ("polygons", self.polygons)):
            if isinstance(value, str | bytes) or not hasattr(value, "__iter__"):
                raise ScenarioError(f"{label} must be a list, got {value!r}")
        rects = tuple(_check_rectangle(i, r, size) for i, r in enumerate(self.rectangles))
        polys = tuple(_check_polygon(i, p) for i, p in enumerate(self.polygons))
        part_boxes = np.array(
            [*rects, *([*p.min(axis=0), *p.max(axis=0)] for p in polys)], dtype=np.float64
        ).reshape(-1, 4)
        entries = index_entries(w, h, part_boxes)
        if entries > limits.MAX_SHAPE_INDEX:
            raise ScenarioError(
                f"a floor of {w:g} x {h:g} m with these obstacles needs an index of "
                f"{entries:.0f} buckets, over the limit of {limits.MAX_SHAPE_INDEX} "
                "(iapf.limits.MAX_SHAPE_INDEX)"
            )
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "rectangles", rects)
        object.__setattr__(self, "polygons", polys)
        # border walls thick enough that anything off the floor lies inside one
        t = max(w, h) + _BORDER
        border = np.array(
            [(-t, -t, 0.0, h + t), (w, -t, w + t, h + t), (0.0, -t, w, 0.0), (0.0, h, w, h + t)]
        )
        boxes = np.vstack([np.array(rects, dtype=np.float64).reshape(-1, 4), border])
        owners = np.concatenate([np.arange(len(rects)), len(rects) + len(polys) + np.arange(4)])
        packed = pack(
            boxes,
            owners.astype(np.int64),
            [np.asarray(p) for p in polys],
            len(rects) + np.arange(len(polys), dtype=np.int64),
            len(rects) + len(polys) + 4,
            (-_BORDER, -_BORDER, w + _BORDER, h + _BORDER),
            BUCKET,
        )
        for arr in packed:
            if isinstance(arr, np.ndarray):
                arr.setflags(write=False)
        object.__setattr__(self, "arrays", packed)

    # -- the World protocol -------------------------------------------------------------
    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return (0.0, 0.0, self.size[0], self.size[1])

    @property
    def obstacle_count(self) -> int:
        return self.arrays.obstacles

    @property
    def user_obstacle_count(self) -> int:
        """Rectangles and polygons, without the four border walls."""
        return len(self.rectangles) + len(self.polygons)

    def outlines(self) -> list[NDArray[np.float64]]:
        """Vertex arrays of every obstacle in id order; the border walls drawn 1 m thick
        (everything off the floor counts as inside them)."""
        w, h = self.size
        t = _BORDER
        border = [
            (-t, -t, 0.0, h + t),
            (w, -t, w + t, h + t),
            (0.0, -t, w, 0.0),
            (0.0, h, w, h + t),
        ]
        polys = [np.asarray(p, dtype=np.float64) for p in self.polygons]
        rects = [_rect_vertices(r) for r in self.rectangles]
        return rects + polys + [_rect_vertices(r) for r in border]

    def nearest(self, xy: NDArray[np.float64], reach: float = np.inf) -> Nearest:
        # a shape world has few obstacles: an infinite reach lists them all
        return packed_nearest(self.arrays, xy, reach if np.isfinite(reach) else 1e300)

    def occupancy(self, resolution: float, inflation: float) -> OccupancyGrid:
        """Rasterise: a cell is blocked when its centre is within ``inflation`` of an obstacle.

        Kept for the world's lifetime (the grids are read-only, the world never changes): a
        plan asks for the same few inflations (the margin's, the radius's), and so does
        every later plan on the world.

        Examples
        --------
        >>> w = ShapeWorld((4.0, 2.0), rectangles=[(1.0, 0.0, 2.0, 1.0)])
        >>> w.occupancy(1.0, 0.0).occupied.astype(int).tolist()
        [[0, 0, 0, 0], [0, 1, 0, 0]]
        """
        resolution = as_real("resolution", resolution, ParameterError)
        inflation = as_real("inflation", inflation, ParameterError)
        if resolution <= 0:
            raise ParameterError(f"resolution must be > 0, got {resolution}")
        if inflation < 0:
            raise ParameterError(f"inflation must be >= 0, got {inflation}")
        key = (float(resolution), float(inflation))
        kept = self._rasters.get(key)
        if kept is None:
            kept = self._rasterise(*key)
            if kept.occupied.size <= RASTER_KEPT_CELLS:
                if len(self._rasters) >= RASTERS_KEPT:
                    self._rasters.pop(next(iter(self._rasters)))
                self._rasters[key] = kept
        return kept

    def __getstate__(self) -> dict[str, object]:
        # the kept grids stay behind: a pickled world (sent to a worker) is its obstacles
        return {k: v for k, v in self.__dict__.items() if k != "_rasters"}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state, _rasters={})

    def _rasterise(self, resolution: float, inflation: float) -> OccupancyGrid:
        w, h = self.size
        try:
            rows, cols = limits.check_grid_size(w, h, resolution, "rasterising the world")
        except MapError as exc:
            raise ParameterError(f"{exc}; use a coarser resolution") from None
        a = self.arrays
        cost = np.concatenate(
            [np.ones(len(a.box)), POLYGON_EDGE_COST * np.diff(a.poly_start).astype(np.float64)]
        )
        work = raster_work(a.part_box, cost, (rows, cols), resolution, inflation)
        if work > limits.MAX_RASTER_WORK:
            raise ParameterError(
                f"rasterising the world at {resolution:g} m takes {work:.2g} cell tests, over the "
                f"limit of {limits.MAX_RASTER_WORK:.2g} (iapf.limits.MAX_RASTER_WORK): use a "
                "coarser resolution, or polygons of fewer vertices"
            )
        occ = packed_raster(self.arrays, rows, cols, float(resolution), 0.0, 0.0, float(inflation))
        return OccupancyGrid(occ, resolution=resolution, origin=(0.0, 0.0))
