"""What every world offers the planners: distances, directions, collision checks.

Two implementations: :class:`~iapf.world.shapes.ShapeWorld` (a floor with rectangles and
polygons, exact geometry) and :class:`~iapf.world.gridworld.GridWorld` (an occupancy grid whose
obstacles are the connected components of blocked cells).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from .grid import OccupancyGrid

if TYPE_CHECKING:
    from .packed import Packed

__all__ = ["World", "Nearest", "away_from_obstacles"]


@dataclass(frozen=True)
class Nearest:
    """Nearest points of the obstacles near a query point.

    Attributes
    ----------
    ids : (K,) int64
        Obstacle ids (stable for a given world).
    distance : (K,) float64
        Euclidean distance from the query point to each obstacle (0 when inside).
    points : (K, 2) float64
        The nearest point of each obstacle.

    Examples
    --------
    >>> from iapf.world.shapes import ShapeWorld
    >>> world = ShapeWorld((10.0, 10.0), rectangles=[(4, 4, 6, 6)])
    >>> near = world.nearest(np.array([2.0, 5.0]), 3.0)
    >>> near.distance.tolist(), near.points.tolist()  # the box, and the border's left wall
    ([2.0, 2.0], [[4.0, 5.0], [0.0, 5.0]])
    """

    ids: NDArray[np.int64]
    distance: NDArray[np.float64]
    points: NDArray[np.float64]


@runtime_checkable
class World(Protocol):
    """A 2-D environment: a bounded floor with obstacles."""

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the floor, metres."""
        ...

    @property
    def obstacle_count(self) -> int:
        """Number of distinct obstacles (ids are ``0 .. obstacle_count - 1``)."""
        ...

    @property
    def arrays(self) -> Packed:
        """The world packed for the compiled kernels (:mod:`iapf.world.queries`)."""
        ...

    def nearest(self, xy: NDArray[np.float64], reach: float = np.inf) -> Nearest:
        """Nearest point of every obstacle within ``reach`` of ``xy``."""
        ...

    def clearance(self, xy: NDArray[np.float64]) -> float:
        """Distance from ``xy`` to the nearest obstacle (0 inside one)."""
        ...

    def segment_clearance(self, a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
        """Distance from the segment ``a-b`` to the nearest obstacle."""
        ...

    def occupancy(self, resolution: float, inflation: float) -> OccupancyGrid:
        """A grid whose cells are blocked when their centre lies within ``inflation``."""
        ...


def away_from_obstacles(
    world: World, xy: NDArray[np.float64], radius: float, reach: float
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """Obstacles within ``reach`` of a robot's boundary: ids, distances and unit directions.

    Returns ``(ids (K,), rho (K,), grad (K, 2))``: ``rho`` is measured from the boundary of
    a robot of ``radius`` centred at ``xy`` (negative when it overlaps), ``grad`` is the unit
    vector from each obstacle's nearest point to ``xy`` (zero when ``xy`` is on or inside it).

    Examples
    --------
    >>> from iapf.world.shapes import ShapeWorld
    >>> w = ShapeWorld((10.0, 10.0), rectangles=[(4.0, 4.0, 6.0, 6.0)])
    >>> ids, rho, grad = away_from_obstacles(w, np.array([3.0, 5.0]), 0.5, 1.6)
    >>> ids.tolist(), rho.tolist(), grad.tolist()
    ([0], [0.5], [[-1.0, 0.0]])
    """
    near = world.nearest(xy, reach=reach + radius)
    with np.errstate(invalid="ignore", divide="ignore"):
        grad = (xy - near.points) / near.distance[:, None]
    grad = np.where(near.distance[:, None] > 0.0, grad, 0.0)
    return near.ids, near.distance - radius, grad
