"""A rectangular floor with rectangle and polygon obstacles, queried exactly.

The floor's border is a wall: four thin rectangles just outside it are obstacles too.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ParameterError, ScenarioError
from .geometry import closest_on_segments, crossings, polygon_is_simple, segments_distance
from .grid import OccupancyGrid
from .world import Nearest

__all__ = ["ShapeWorld"]

_BORDER = 1.0  # thickness of the border walls, metres (any positive value gives the same field)


def _rect_vertices(r: Sequence[float]) -> NDArray[np.float64]:
    x0, y0, x1, y1 = r
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64)


def _check_rectangle(i: int, r: Sequence[float], size: tuple[float, float]) -> tuple[float, ...]:
    try:
        vals = tuple(float(v) for v in r)
    except (TypeError, ValueError):
        raise ScenarioError(
            f"rectangle {i} must be 4 numbers [xmin, ymin, xmax, ymax], got {r!r}"
        ) from None
    if len(vals) != 4 or not all(np.isfinite(vals)):
        raise ScenarioError(
            f"rectangle {i} must be 4 finite numbers [xmin, ymin, xmax, ymax], got {list(r)}"
        )
    x0, y0, x1, y1 = vals
    if not (x1 > x0 and y1 > y0):
        raise ScenarioError(f"rectangle {i} must have xmax > xmin and ymax > ymin, got {list(r)}")
    return vals


def _check_polygon(i: int, p: ArrayLike) -> NDArray[np.float64]:
    try:
        v = np.array(p, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"polygon {i} must be a list of [x, y] points: {exc}") from None
    if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3:
        raise ScenarioError(f"polygon {i} must have at least 3 [x, y] points, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ScenarioError(f"polygon {i} has a non-finite coordinate")
    if not polygon_is_simple(v):
        raise ScenarioError(f"polygon {i} is not simple: two of its edges cross")
    area = 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    if abs(area) <= 1e-12:
        raise ScenarioError(f"polygon {i} has zero area")
    v.setflags(write=False)
    return v


@dataclass(frozen=True, eq=False)
class ShapeWorld:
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
    _a: NDArray[np.float64] = field(init=False, repr=False)
    _b: NDArray[np.float64] = field(init=False, repr=False)
    _owner: NDArray[np.int64] = field(init=False, repr=False)
    _starts: NDArray[np.int64] = field(init=False, repr=False)
    _boxes: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        try:
            w, h = (float(v) for v in self.size)
        except (TypeError, ValueError):
            raise ScenarioError(f"size must be [width, height], got {self.size!r}") from None
        if not (np.isfinite(w) and np.isfinite(h) and w > 0 and h > 0):
            raise ScenarioError(f"size must be two numbers > 0, got {list(self.size)}")
        size = (w, h)
        for label, value in (("rectangles", self.rectangles), ("polygons", self.polygons)):
            if isinstance(value, str | bytes) or not hasattr(value, "__iter__"):
                raise ScenarioError(f"{label} must be a list, got {value!r}")
        rects = tuple(_check_rectangle(i, r, size) for i, r in enumerate(self.rectangles))
        polys = tuple(_check_polygon(i, p) for i, p in enumerate(self.polygons))
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "rectangles", rects)
        object.__setattr__(self, "polygons", polys)
        t = _BORDER
        border = [
            (-t, -t, 0.0, h + t),
            (w, -t, w + t, h + t),
            (0.0, -t, w, 0.0),
            (0.0, h, w, h + t),
        ]
        shapes = (
            [_rect_vertices(r) for r in rects] + list(polys) + [_rect_vertices(r) for r in border]
        )
        a = np.concatenate(shapes)
        b = np.concatenate([np.roll(s, -1, axis=0) for s in shapes])
        owner = np.concatenate([np.full(len(s), i) for i, s in enumerate(shapes)]).astype(np.int64)
        starts = np.cumsum([0] + [len(s) for s in shapes[:-1]]).astype(np.int64)
        boxes = np.array([[*s.min(axis=0), *s.max(axis=0)] for s in shapes])
        for name, arr in (
            ("_a", a),
            ("_b", b),
            ("_owner", owner),
            ("_starts", starts),
            ("_boxes", boxes),
        ):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    # -- the World protocol -------------------------------------------------------------
    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return (0.0, 0.0, self.size[0], self.size[1])

    @property
    def obstacle_count(self) -> int:
        return len(self._starts)

    @property
    def user_obstacle_count(self) -> int:
        """Rectangles and polygons, without the four border walls."""
        return len(self.rectangles) + len(self.polygons)

    def outlines(self) -> list[NDArray[np.float64]]:
        """Vertex arrays of every obstacle, border walls included, in id order."""
        ends = list(self._starts[1:]) + [len(self._a)]
        return [self._a[s:e] for s, e in zip(self._starts, ends, strict=True)]

    def nearest(self, xy: NDArray[np.float64], reach: float = np.inf) -> Nearest:
        p = np.asarray(xy, dtype=np.float64)
        q, d = closest_on_segments(p, self._a, self._b)
        # per obstacle: the edge closest to p
        order = np.lexsort((d, self._owner))
        first = order[self._starts]  # edges are grouped by owner, so lexsort keeps groups
        dist = d[first]
        points = q[first]
        inside = np.add.reduceat(crossings(p, self._a, self._b), self._starts) % 2 == 1
        inside[-4:] |= self._beyond(p)
        dist = np.where(inside, 0.0, dist)
        points = np.where(inside[:, None], p, points)
        ids = np.arange(self.obstacle_count, dtype=np.int64)
        if np.isfinite(reach):
            keep = dist <= reach
            ids, dist, points = ids[keep], dist[keep], points[keep]
        return Nearest(ids, dist, points)

    def _beyond(self, p: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Which border walls (left, right, bottom, top) hold ``p``: all that is off the floor."""
        w, h = self.size
        return np.array([p[0] <= 0.0, p[0] >= w, p[1] <= 0.0, p[1] >= h])

    def clearance(self, xy: NDArray[np.float64]) -> float:
        return float(self.nearest(xy).distance.min())

    def segment_clearance(self, a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
        a = np.asarray(a, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        inside = np.add.reduceat(crossings(a, self._a, self._b), self._starts) % 2 == 1
        if inside.any() or self._beyond(a).any() or self._beyond(b).any():
            return 0.0
        return float(segments_distance(a, b, self._a, self._b).min())

    def occupancy(self, resolution: float, inflation: float) -> OccupancyGrid:
        """Rasterise: a cell is blocked when its centre is within ``inflation`` of an obstacle.

        Examples
        --------
        >>> w = ShapeWorld((4.0, 2.0), rectangles=[(1.0, 0.0, 2.0, 1.0)])
        >>> w.occupancy(1.0, 0.0).occupied.astype(int).tolist()
        [[0, 0, 0, 0], [0, 1, 0, 0]]
        """
        if not (np.isfinite(resolution) and resolution > 0):
            raise ParameterError(f"resolution must be > 0, got {resolution}")
        if not (np.isfinite(inflation) and inflation >= 0):
            raise ParameterError(f"inflation must be >= 0, got {inflation}")
        w, h = self.size
        cols = int(np.ceil(w / resolution - 1e-9))
        rows = int(np.ceil(h / resolution - 1e-9))
        occ = np.zeros((rows, cols), dtype=bool)
        xs = (np.arange(cols) + 0.5) * resolution
        ys = (rows - 1 - np.arange(rows) + 0.5) * resolution  # row 0 is the top
        ends = list(self._starts[1:]) + [len(self._a)]
        for k, (s, e) in enumerate(zip(self._starts, ends, strict=True)):
            x0, y0, x1, y1 = self._boxes[k]
            ci = np.nonzero((xs >= x0 - inflation) & (xs <= x1 + inflation))[0]
            ri = np.nonzero((ys >= y0 - inflation) & (ys <= y1 + inflation))[0]
            if len(ci) == 0 or len(ri) == 0:
                continue
            px, py = np.meshgrid(xs[ci], ys[ri])
            pts = np.stack([px.ravel(), py.ravel()], axis=1)
            a, b = self._a[s:e], self._b[s:e]
            blocked = _points_within(pts, a, b, inflation)
            occ[np.ix_(ri, ci)] |= blocked.reshape(len(ri), len(ci))
        return OccupancyGrid(occ, resolution=resolution, origin=(0.0, 0.0))


def _points_within(
    pts: NDArray[np.float64], a: NDArray[np.float64], b: NDArray[np.float64], inflation: float
) -> NDArray[np.bool_]:
    """Which points lie inside the polygon with edges ``a-b`` or within ``inflation`` of it."""
    ab = b - a
    len2 = np.einsum("ij,ij->i", ab, ab)
    ap = pts[:, None, :] - a[None, :, :]
    t = np.clip(np.einsum("nij,ij->ni", ap, ab) / len2, 0.0, 1.0)
    diff = ap - t[..., None] * ab[None]
    dist = np.sqrt(np.einsum("nij,nij->ni", diff, diff)).min(axis=1)
    ay, by = a[:, 1], b[:, 1]
    py = pts[:, 1:2]
    straddles = (ay > py) != (by > py)
    with np.errstate(invalid="ignore", divide="ignore"):
        x_at = a[:, 0] + (py - ay) * (b[:, 0] - a[:, 0]) / (by - ay)
    inside = (np.sum(straddles & (pts[:, 0:1] < x_at), axis=1) % 2) == 1
    return inside | (dist <= inflation)
