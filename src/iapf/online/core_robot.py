"""The robot side's only door to the core: grid search, inflation, the force kernel.

What the robot may use of the offline package: occupancy grids, the registered grid
searches (A*, JPS, any other), the exact inflation of a grid, the registry type (the
controllers are a registry like the planners), numba's inlining of small helpers, and the
compiled force law (eq. 1-3 with
tangential redirection and its side memory). None of these knows the truth; the layer test
(``tests/online/test_online_layers.py``) checks that no robot-side module imports anything else
of the core, nor the simulator.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..errors import IapfError, ParameterError, did_you_mean
from ..field.forces import AT_X, AT_Y, NEAR_X, NEAR_Y, SIDE, SIDE_COLUMNS, resultant
from ..nrtfree import inlined
from ..plugins import Registry
from ..search.astar import astar
from ..search.jps import jps
from ..search.registry import SEARCHES, get_search
from ..world.grid import OccupancyGrid
from ..world.gridworld import dilate

__all__ = [
    "AT_X",
    "AT_Y",
    "IapfError",
    "NEAR_X",
    "NEAR_Y",
    "OccupancyGrid",
    "ParameterError",
    "Registry",
    "SEARCHES",
    "SIDE",
    "SIDE_COLUMNS",
    "astar",
    "did_you_mean",
    "dilate",
    "field_force",
    "get_search",
    "inlined",
    "jps",
    "resultant",
]


def field_force(
    x: float,
    y: float,
    tx: float,
    ty: float,
    improved: bool,
    xi: float,
    eta: float,
    rho0: float,
    n: float,
    radius: float,
    ids: NDArray[np.int64],
    dist: NDArray[np.float64],
    qx: NDArray[np.float64],
    qy: NDArray[np.float64],
    sides: NDArray[np.float64],
    memory: NDArray[np.int64],
) -> tuple[float, float]:
    """The resultant force at (x, y) towards the target (tx, ty) of the sensed points.

    Each point is its own obstacle's nearest point (weight 1; a scan has no other sides of
    one obstacle), ``rho_g`` is measured to the target, an opposing ``F_rep1`` turns all
    the way to the tangent (the paper's rule, ``ramp`` 0) and the side memory is updated.

    >>> field_force(0.0, 0.0, 1.0, 0.0, True, 25.0, 8.0, 1.0, 2.0, 0.25,
    ...             np.zeros(0, np.int64), np.zeros(0), np.zeros(0), np.zeros(0),
    ...             np.zeros((1, SIDE_COLUMNS)), np.zeros(2, np.int64))
    (25.0, -0.0)
    """
    k = len(dist)
    return resultant(
        x,
        y,
        tx,
        ty,
        tx,
        ty,
        improved,
        xi,
        eta,
        rho0,
        n,
        radius,
        0.0,
        ids,
        dist,
        qx,
        qy,
        np.ones(k),
        k,
        k,
        sides,
        memory,
        True,
        np.empty(k),
    )
