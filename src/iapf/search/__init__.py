"""The search layer: optimal paths on 8-connected occupancy grids, without corner cutting.

Every search takes a boolean grid and two ``(row, col)`` cells and returns a
:class:`GridPath` (:mod:`~iapf.search.common`, which also holds the input checks and the
scratch buffers the searches share). :func:`~iapf.search.astar.astar` and
:func:`~iapf.search.jps.jps` (the public :func:`iapf.astar` and :func:`iapf.jps`) are
registered by name in :mod:`~iapf.search.registry`, where the planners and the command line
find them; :class:`GridSearch` answers many queries on one grid
(:mod:`~iapf.search.prepared`). The compiled pieces: node records and costs
(:mod:`~iapf.search.core`), the radix heap (:mod:`~iapf.search.heap`), JPS+ jump distances
(:mod:`~iapf.search.jumptable`) and landmark distances (:mod:`~iapf.search.landmarks`).
This layer imports nothing of iapf but the foundation: it knows no world, no planner, no
file.
"""

from .common import GridPath, path_cost, turning_points
from .prepared import GridSearch

__all__ = ["GridPath", "GridSearch", "path_cost", "turning_points"]
