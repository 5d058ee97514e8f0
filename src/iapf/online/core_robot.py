"""The robot side's only door to the core: grid search, inflation, the force kernel.

What the robot may use of the offline package: occupancy grids, A* and JPS, the exact
inflation of a grid, and the compiled force law (eq. 1-3 with tangential redirection and
its side memory). None of these knows the truth; the layer test
(``tests/test_online_layers.py``) checks that no robot-side module imports anything else
of the core, nor the simulator.
"""

from __future__ import annotations

from ..astar import astar
from ..errors import IapfError, ParameterError, did_you_mean
from ..fields import AT_X, AT_Y, NEAR_X, NEAR_Y, SIDE, SIDE_COLUMNS, resultant
from ..grid import OccupancyGrid
from ..gridworld import dilate
from ..jps import jps

__all__ = [
    "AT_X",
    "AT_Y",
    "IapfError",
    "NEAR_X",
    "NEAR_Y",
    "OccupancyGrid",
    "ParameterError",
    "SIDE",
    "SIDE_COLUMNS",
    "astar",
    "did_you_mean",
    "dilate",
    "jps",
    "resultant",
]
