"""Occupancy grids: a boolean array with a resolution and an origin.

Cells are ``(row, col)``; row 0 is the *top* of the map (as in images, ROS map
images and MovingAI files), while world points ``(x, y)`` have y up. The origin is the
world position of the lower-left corner of the lower-left cell, as in ROS map_server.
:func:`xy_to_rc` and :func:`rc_to_xy` are the one pair of conversions.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..checks import as_integer, as_real, shown
from ..errors import ArgumentTypeError, MapError

__all__ = ["OccupancyGrid", "xy_to_rc", "rc_to_xy", "grid_from_file"]


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """A rectangular grid of blocked (True) and free (False) cells.

    Parameters
    ----------
    occupied : (H, W) bool array
        True where a cell is blocked. Row 0 is the top of the map.
    resolution : float
        Cell side in metres.
    origin : (float, float)
        World position of the lower-left corner of the map, metres.

    Examples
    --------
    >>> g = OccupancyGrid(np.zeros((2, 3), bool), resolution=0.5, origin=(1.0, 2.0))
    >>> g.shape, g.width, g.height
    ((2, 3), 1.5, 1.0)
    """

    occupied: NDArray[np.bool_]
    resolution: float = 1.0
    origin: tuple[float, float] = field(default=(0.0, 0.0))

    def __post_init__(self) -> None:
        occ = np.asarray(self.occupied)
        if occ.ndim == 0:  # None, a number, a grid object: no array at all
            raise ArgumentTypeError(
                f"occupied must be a 2-D bool array, got {shown(self.occupied)}"
            )
        if occ.ndim != 2 or occ.shape[0] < 1 or occ.shape[1] < 1:
            raise MapError(f"occupied must be a non-empty 2-D array, got shape {occ.shape}")
        if occ.dtype != np.bool_:
            raise MapError(f"occupied must be a bool array, got dtype {occ.dtype}")
        res = as_real("resolution", self.resolution, MapError)
        if res <= 0:
            raise MapError(f"resolution must be > 0, got {self.resolution}")
        ox, oy = _origin(self.origin)
        # the map must span a finite region: 1e307 m cells would overflow its extent
        far = (abs(ox) + occ.shape[1] * res, abs(oy) + occ.shape[0] * res)
        if not (np.isfinite(far[0]) and np.isfinite(far[1]) and max(far) < 1e15):
            raise MapError(
                f"the map must lie within 1e15 m of (0, 0): resolution {res} x "
                f"{occ.shape[1]} x {occ.shape[0]} cells from origin {(ox, oy)}"
            )
        occ = np.ascontiguousarray(occ)
        occ.setflags(write=False)
        object.__setattr__(self, "occupied", occ)
        object.__setattr__(self, "resolution", res)
        object.__setattr__(self, "origin", (ox, oy))

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)``."""
        return (int(self.occupied.shape[0]), int(self.occupied.shape[1]))

    @property
    def width(self) -> float:
        """Extent along x, metres."""
        return self.shape[1] * self.resolution

    @property
    def height(self) -> float:
        """Extent along y, metres."""
        return self.shape[0] * self.resolution

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` in metres."""
        x0, y0 = self.origin
        return (x0, y0, x0 + self.width, y0 + self.height)

    def xy_to_rc(self, xy: ArrayLike) -> NDArray[np.int64]:
        """Cell holding each world point; see :func:`xy_to_rc`."""
        return xy_to_rc(xy, self.resolution, self.origin, self.shape[0])

    def rc_to_xy(self, rc: ArrayLike) -> NDArray[np.float64]:
        """World centre of each cell; see :func:`rc_to_xy`."""
        return rc_to_xy(rc, self.resolution, self.origin, self.shape[0])

    def contains_rc(self, rc: ArrayLike) -> bool:
        """True when the cell ``(row, col)`` lies on the grid."""
        r, c = (int(v) for v in np.asarray(rc).reshape(2))
        return 0 <= r < self.shape[0] and 0 <= c < self.shape[1]


def _origin(origin: Any) -> tuple[float, float]:
    """``(x, y)``: two finite numbers, Python's or NumPy's."""
    if isinstance(origin, str) or not isinstance(origin, Sequence | np.ndarray) or len(origin) != 2:
        raise ArgumentTypeError(f"origin must be (x, y), two numbers, got {shown(origin)}")
    return (as_real("origin", origin[0], MapError), as_real("origin", origin[1], MapError))


def _frame(resolution: Any, origin: Any, rows: Any) -> tuple[float, tuple[float, float], int]:
    res = as_real("resolution", resolution, MapError)
    if res <= 0:
        raise MapError(f"resolution must be > 0, got {resolution}")
    return res, _origin(origin), as_integer("rows", rows)


def _points(name: str, value: Any) -> NDArray[np.float64]:
    """``(..., 2)`` numbers, or an error naming ``name``."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ArgumentTypeError(f"{name} must be pairs of numbers, got {shown(value)}") from None
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise ArgumentTypeError(f"{name} must be pairs of numbers (..., 2), got {shown(value)}")
    return arr


def xy_to_rc(
    xy: ArrayLike, resolution: float, origin: tuple[float, float], rows: int
) -> NDArray[np.int64]:
    """Convert world points ``(x, y)`` to the ``(row, col)`` of the cells holding them.

    Examples
    --------
    >>> xy_to_rc([0.25, 0.25], 0.5, (0.0, 0.0), rows=4).tolist()
    [3, 0]
    >>> xy_to_rc([[1.9, 1.9]], 0.5, (0.0, 0.0), rows=4).tolist()
    [[0, 3]]
    """
    p = _points("xy", xy)
    resolution, origin, rows = _frame(resolution, origin, rows)
    col = np.floor((p[..., 0] - origin[0]) / resolution).astype(np.int64)
    row_from_bottom = np.floor((p[..., 1] - origin[1]) / resolution).astype(np.int64)
    return np.stack([rows - 1 - row_from_bottom, col], axis=-1)


def rc_to_xy(
    rc: ArrayLike, resolution: float, origin: tuple[float, float], rows: int
) -> NDArray[np.float64]:
    """Convert cells ``(row, col)`` to the world points at their centres.

    Examples
    --------
    >>> rc_to_xy([3, 0], 0.5, (0.0, 0.0), rows=4).tolist()
    [0.25, 0.25]
    """
    c = _points("rc", rc)
    resolution, origin, rows = _frame(resolution, origin, rows)
    x = origin[0] + (c[..., 1] + 0.5) * resolution
    y = origin[1] + (rows - 1 - c[..., 0] + 0.5) * resolution
    return np.stack([x, y], axis=-1)


def grid_from_file(
    where: object, occupied: NDArray[np.bool_], resolution: float, origin: tuple[float, float]
) -> OccupancyGrid:
    """An :class:`OccupancyGrid` read from ``where``: its errors name the file."""
    try:
        return OccupancyGrid(occupied, resolution=resolution, origin=origin)
    except MapError as exc:
        raise MapError(f"{where}: {exc}") from None
