"""Global planning on the robot's own map: a registered grid search (JPS by default, A*, or
any of :data:`iapf.search.registry.SEARCHES`) on the map inflated by the radius.

The map is inflated by ``radius + margin`` (exactly, :func:`iapf.world.gridworld.dilate`); where
that closes every way, by the radius alone (a footprint polygon tries its circumscribed
radius plus the margin first: :func:`plan_path`). The cells around the robot (within the
inflation, unless occupied) and the goal's cell are opened, since the robot stands there
validly. :func:`path_blocked` tells whether the path ahead now passes a cell that planning at the
radius would block (the same test as the inflation's): the loop's trigger to replan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numba
import numpy as np
from numpy.typing import NDArray

from .clearance_plan import clearance_path, open_around
from .core_robot import SEARCHES, OccupancyGrid, ParameterError, dilate, get_search
from .ranges import Range, check_fields

__all__ = [
    "PlanningConfig",
    "plan_path",
    "path_blocked",
    "cells_block_path",
    "nearest_index",
]

Vec = NDArray[np.float64]


@dataclass(frozen=True)
class PlanningConfig:
    """How the loop plans and replans.

    Attributes
    ----------
    planner : str
        A registered grid search (:data:`iapf.search.registry.SEARCHES`): ``jps``,
        ``astar``, or one a plugin adds.
    margin : float
        Inflation beyond the robot radius, metres.
    horizon : float
        How far along the path the blocked test looks, metres.
    confirm_steps : int
        Consecutive control steps that must find the path blocked before a replan
        (hysteresis: a noisy hit or a passing person does not trigger one).
    cooldown : float
        Seconds between two replans, whatever triggers them.
    no_path_patience : float
        Seconds the robot waits and retries while its map holds no path, before the run
        ends with ``no_path`` (15: a person standing in the only door is a wait, not a
        failure; Nav2's default behaviour tree retries six times with a 5 s wait among its
        recoveries).
    clearance_weight : float
        A footprint polygon's plan: the weight of the clearance cost between its inscribed
        and its circumscribed radius plus ``margin``
        (:func:`~iapf.online.clearance_plan.clearance_path`, a costmap's planner: the middle
        of a gap, the open side of a post); 0: the binary inflations of :func:`plan_path`
        and ``planner``'s search. A disc's plan does not use it.

    Examples
    --------
    >>> c = PlanningConfig()
    >>> c.planner, c.margin, c.confirm_steps
    ('jps', 0.1, 3)
    >>> PlanningConfig(cooldown=-1.0)
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: planning.cooldown must lie in [0, 3600] s, got -1.0
    """

    planner: str = "jps"
    margin: float = 0.1
    horizon: float = 4.0
    confirm_steps: int = 3
    cooldown: float = 1.0
    no_path_patience: float = 15.0
    clearance_weight: float = 0.0

    RANGES: ClassVar[dict[str, Range]] = {
        "margin": Range(0.0, 2.0, unit="m"),
        "horizon": Range(0.0, 100.0, unit="m"),
        "confirm_steps": Range(1, 1000, integer=True),
        "cooldown": Range(0.0, 3600.0, unit="s"),
        "no_path_patience": Range(0.0, 3600.0, unit="s"),
        "clearance_weight": Range(0.0, 1000.0),
    }

    def __post_init__(self) -> None:
        if not isinstance(self.planner, str) or self.planner not in SEARCHES:
            raise ParameterError(
                f"planning.planner must be one of {tuple(SEARCHES)}, got {self.planner!r}"
            )
        check_fields(self, self.RANGES, "planning.")


def plan_path(
    grid: OccupancyGrid,
    start: Vec,
    goal: Vec,
    radius: float,
    cfg: PlanningConfig,
    outer: float | None = None,
) -> Vec | None:
    """A path ``(K, 2)`` from ``start`` to ``goal`` on ``grid`` (the robot's occupied
    cells) kept ``radius + margin`` clear where it can be; None when there is none.

    A footprint polygon has two radii (:class:`~iapf.online.RobotModel`): ``radius``, the
    inscribed one, and ``outer``, the circumscribed one. Nav2's costmap marks the cells
    within the inscribed radius lethal and those within the circumscribed one "possibly
    in collision"; with ``cfg.clearance_weight`` > 0 (the default) the plan is Nav2's:
    the cheapest under a cost that falls from the inscribed radius to the circumscribed
    one plus the margin (:func:`~iapf.online.clearance_plan.clearance_path`); with 0, on a
    binary grid, the nearest is to prefer a path clear of the
    circumscribed radius (plus the margin: every orientation fits), then one clear of the
    inscribed radius plus the margin, then of the inscribed radius alone (the robot fits
    only when aligned with the way, which the controller's footprint check decides).

    Examples
    --------
    >>> occ = np.zeros((10, 10), bool); occ[2:10, 5] = True
    >>> p = plan_path(OccupancyGrid(occ, 1.0), np.array([1.5, 1.5]), np.array([8.5, 1.5]),
    ...               0.3, PlanningConfig())
    >>> p[0].tolist(), p[-1].tolist(), bool(p[:, 1].max() >= 8.5)  # round the wall's top
    ([1.5, 1.5], [8.5, 1.5], True)
    """
    if outer is not None and outer > radius and cfg.clearance_weight > 0:
        return clearance_path(grid, start, goal, radius, outer + cfg.margin, cfg.clearance_weight)
    raw = grid.occupied
    search = get_search(cfg.planner)
    tries = [radius + cfg.margin, radius]
    if outer is not None and outer > radius:
        tries.insert(0, outer + cfg.margin)
    for inflation in tries:
        occ = dilate(grid, inflation).occupied.copy()
        s = open_around(occ, raw, grid, start, inflation)
        g = open_around(occ, raw, grid, goal, 0.0)
        route = search(occ, s, g)
        if route:
            path = grid.rc_to_xy(route.cells)
            path[0], path[-1] = start, goal
            return path
        if inflation == radius:
            break
    return None


@numba.njit(cache=True)
def _blocked(
    cells: NDArray[np.int8],
    level: int,
    res: float,
    ox: float,
    oy: float,
    path: Vec,
    first: int,
    radius: float,
    horizon: float,
    rx: float,
    ry: float,
) -> int:
    """The first segment from ``first`` on that passes a cell the planner would now block
    at ``radius`` (:func:`iapf.world.gridworld.dilate`: an occupied square within ``radius``
    of the cell's centre), or -1. Around the robot at (rx, ry), within ``radius``, only
    occupied cells block: the planner opens the others (the robot stands there)."""
    rows, cols = cells.shape
    k = int(math.ceil(radius / res)) + 1
    travelled = 0.0
    for i in range(first, len(path) - 1):
        ax, ay, bx, by = path[i, 0], path[i, 1], path[i + 1, 0], path[i + 1, 1]
        seg = math.hypot(bx - ax, by - ay)
        n = max(1, int(math.ceil(seg / (0.5 * res))))
        for m in range(n + 1):
            px, py = ax + (bx - ax) * m / n, ay + (by - ay) * m / n
            c0 = int(math.floor((px - ox) / res))
            b0 = int(math.floor((py - oy) / res))
            if 0 <= b0 < rows and 0 <= c0 < cols and cells[rows - 1 - b0, c0] >= level:
                return i
            if math.hypot(px - rx, py - ry) <= radius:
                continue
            # the cell's centre, as the planner's inflation measures from it
            cx, cy = ox + (c0 + 0.5) * res, oy + (b0 + 0.5) * res
            for b in range(max(b0 - k, 0), min(b0 + k + 1, rows)):
                for c in range(max(c0 - k, 0), min(c0 + k + 1, cols)):
                    if cells[rows - 1 - b, c] >= level:
                        qx = min(max(cx, ox + c * res), ox + (c + 1) * res)
                        qy = min(max(cy, oy + b * res), oy + (b + 1) * res)
                        if math.hypot(cx - qx, cy - qy) <= radius:
                            return i
        travelled += seg
        if travelled > horizon:
            break
    return -1


def path_blocked(
    grid: OccupancyGrid,
    path: Vec,
    first: int,
    radius: float,
    horizon: float,
    robot: Vec | None = None,
) -> bool:
    """True when the path from vertex ``first`` on, over the next ``horizon`` metres, passes
    a cell that planning at ``radius`` would now block: an occupied square within
    ``radius`` of the cell's centre (as :func:`plan_path` inflates). Within ``radius`` of
    the ``robot``'s position (default: ``path[first]``) only occupied cells count, as the
    planner opens the rest.

    Examples
    --------
    >>> occ = np.zeros((5, 5), bool); occ[2, 2] = True
    >>> g = OccupancyGrid(occ, 1.0)
    >>> path_blocked(g, np.array([[0.5, 2.5], [4.5, 2.5]]), 0, 0.3, 10.0)
    True
    >>> path_blocked(g, np.array([[0.5, 0.5], [4.5, 0.5]]), 0, 0.3, 10.0)
    False
    """
    return cells_block_path(
        grid.occupied.view(np.int8),
        1,
        grid.resolution,
        grid.origin,
        np.ascontiguousarray(path, dtype=np.float64),
        first,
        radius,
        horizon,
        robot,
    )


def cells_block_path(
    cells: NDArray[np.int8],
    level: int,
    resolution: float,
    origin: tuple[float, float],
    path: Vec,
    first: int,
    radius: float,
    horizon: float,
    robot: Vec | None = None,
) -> bool:
    """:func:`path_blocked` on raw map cells: a cell ``>= level`` is occupied."""
    at = path[min(int(first), len(path) - 1)] if robot is None else robot
    return (
        _blocked(
            cells,
            int(level),
            float(resolution),
            float(origin[0]),
            float(origin[1]),
            np.ascontiguousarray(path, dtype=np.float64),
            int(first),
            float(radius),
            float(horizon),
            float(at[0]),
            float(at[1]),
        )
        >= 0
    )


def nearest_index(path: Vec, xy: Vec, first: int, window: int = 60) -> int:
    """Index of the path vertex nearest ``xy`` among ``first .. first + window``
    (progress along the path never goes back).

    Examples
    --------
    >>> nearest_index(np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]), np.array([1.2, 0.3]), 0)
    1
    """
    seg = path[first : first + window + 1]
    return first + int(np.argmin(np.hypot(seg[:, 0] - xy[0], seg[:, 1] - xy[1])))
