"""The world layer: what the robot moves in, and the exact geometry of it.

The :class:`World` protocol (:mod:`~iapf.world.protocol`) is all that the layers above
ask of an environment: bounds, exact distances and nearest points, collision checks of
segments, and rasters for the grid searches. Two implementations: :class:`ShapeWorld`
(rectangles and polygons, :mod:`~iapf.world.shapes`) and :class:`GridWorld` (an
occupancy grid, :mod:`~iapf.world.gridworld`). Both become the same packed arrays
(:mod:`~iapf.world.packed`) on which the compiled queries run (:mod:`~iapf.world.queries`);
grids are inflated by :func:`~iapf.world.gridworld.dilate`, :mod:`~iapf.world.geometry`
holds the exact numpy geometry of the shapes, and :mod:`~iapf.world.grid` converts between
world points and cells. This layer imports nothing of iapf but the foundation
(errors, limits, the kernel decorators).
"""

from .grid import OccupancyGrid, rc_to_xy, xy_to_rc
from .gridworld import GridWorld
from .protocol import Nearest, World, away_from_obstacles
from .shapes import ShapeWorld

__all__ = [
    "GridWorld",
    "Nearest",
    "OccupancyGrid",
    "ShapeWorld",
    "World",
    "away_from_obstacles",
    "rc_to_xy",
    "xy_to_rc",
]
