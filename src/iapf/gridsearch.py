"""What the compiled grid searches share: the result type, input checks, scratch arrays.

Moves: orthogonal cost 1, diagonal cost sqrt(2), and no corner cutting (a diagonal step
needs both orthogonal neighbours free), the MovingAI benchmark's rule. The kernels work on
the free mask padded with a blocked border and flattened, so that a neighbour is an index
offset and needs no bounds check.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ParameterError
from .status import Status

__all__ = ["GridPath", "path_cost", "HEURISTICS", "SQRT2", "run_search"]

SQRT2 = math.sqrt(2.0)
HEURISTICS = ("euclidean", "octile")


@dataclass(frozen=True, eq=False)
class GridPath:
    """Result of a grid search.

    Attributes
    ----------
    status : Status
        ``REACHED`` when a path was found, else ``NO_PATH``, ``INVALID_START`` or
        ``INVALID_GOAL``. ``bool(path)`` is True only for ``REACHED``.
    cells : (K, 2) int64
        ``(row, col)`` of every cell, start and goal included; empty without a path.
    cost : float
        Path length in cells (``inf`` without a path), computed as
        ``orthogonal_moves + sqrt(2) * diagonal_moves`` so that it carries no
        accumulated rounding.
    expanded : int
        Nodes taken off the open list.
    """

    status: Status
    cells: NDArray[np.int64]
    cost: float
    expanded: int = 0

    def __bool__(self) -> bool:
        return bool(self.status)


@numba.njit(cache=True)
def heuristic_cost(node: int, goal: int, cols: int, octile: bool) -> float:
    r = node // cols
    dr = abs(r - goal // cols)
    dc = abs(node - r * cols - goal % cols)
    if octile:
        return max(dr, dc) + 0.41421356237309515 * min(dr, dc)
    return math.sqrt(dr * dr + dc * dc)


@numba.njit(cache=True)
def trace(parent: NDArray[np.int32], start: int, goal: int, cols: int) -> NDArray[np.int64]:
    """Cells (row, col) of the unpadded grid from ``start`` to ``goal``."""
    length = 1
    node = goal
    while node != start:
        node = parent[node]
        length += 1
    cells = np.empty((length, 2), dtype=np.int64)
    node = goal
    for i in range(length - 1, -1, -1):
        cells[i, 0] = node // cols - 1
        cells[i, 1] = node % cols - 1
        node = parent[node]
    return cells


class Workspace:
    """Scratch arrays of one search over the grid padded with a blocked border."""

    def __init__(self, occ: NDArray[np.bool_]) -> None:
        self.free = np.pad(~occ, 1, constant_values=False).ravel()
        self.cols = occ.shape[1] + 2
        n = self.free.size
        self.closed = np.zeros(n, dtype=np.bool_)
        self.g = np.zeros(n)
        self.parent = np.empty(n, dtype=np.int32)

    def reset(self) -> None:
        """Back to the state of a new search."""
        self.closed[:] = False
        self.g[:] = 0.0

    def flat(self, rc: tuple[int, int]) -> int:
        return (rc[0] + 1) * self.cols + rc[1] + 1


def as_occupied(occupied: ArrayLike) -> NDArray[np.bool_]:
    occ = np.asarray(occupied)
    if occ.ndim != 2 or occ.size == 0:
        raise ParameterError(f"occupied must be a non-empty 2-D array, got shape {occ.shape}")
    if occ.dtype != np.bool_:
        if not np.issubdtype(occ.dtype, np.integer) or not np.isin(occ, (0, 1)).all():
            raise ParameterError(f"occupied must be a bool (or 0/1) array, got dtype {occ.dtype}")
        occ = occ.astype(bool)
    return np.ascontiguousarray(occ)


def as_cell(name: str, rc: ArrayLike, shape: tuple[int, ...]) -> tuple[int, int]:
    try:
        values = np.asarray(rc).reshape(2)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a (row, col) pair, got {rc!r}") from None
    # int() would raise OverflowError on inf and truncate -0.5 to the cell 0: refuse both
    if values.dtype.kind not in "iuf" or not all(
        math.isfinite(v) and float(v).is_integer() for v in values.tolist()
    ):
        raise ParameterError(f"{name} must be a (row, col) pair of integers, got {rc!r}")
    r, c = (int(v) for v in values.tolist())
    if not (0 <= r < shape[0] and 0 <= c < shape[1]):
        shown = tuple(values.tolist())  # as given: 1e+300, not its 301 digits
        raise ParameterError(f"{name} {shown} lies outside the grid of shape {tuple(shape)}")
    return r, c


def path_cost(cells: ArrayLike) -> float:
    """Length of a cell path: orthogonal moves count 1, diagonal moves sqrt(2).

    Examples
    --------
    >>> path_cost([[0, 0], [1, 1], [1, 2]])  # doctest: +ELLIPSIS
    2.414213562...
    """
    c = np.asarray(cells, dtype=np.int64)
    if len(c) < 2:
        return 0.0
    d = np.abs(np.diff(c, axis=0)).sum(axis=1)
    return float(np.count_nonzero(d == 1) + SQRT2 * np.count_nonzero(d == 2))


Kernel = Callable[..., int]
"""A compiled search ``(free, cols, start, goal, octile, closed, g, parent, capacity)``
returning the expansions, or -1 when ``capacity`` pushes were not enough."""


def run_search(
    occupied: ArrayLike,
    start: ArrayLike,
    goal: ArrayLike,
    heuristic: str,
    kernel: Kernel,
    tracer: Callable[[NDArray[np.int32], int, int, int], NDArray[np.int64]],
) -> GridPath:
    """Validate, run the compiled ``kernel`` and build the result."""
    if heuristic not in HEURISTICS:
        raise ParameterError(f"heuristic must be one of {HEURISTICS}, got {heuristic!r}")
    occ = as_occupied(occupied)
    s = as_cell("start", start, occ.shape)
    g = as_cell("goal", goal, occ.shape)
    empty = np.empty((0, 2), dtype=np.int64)
    if occ[s]:
        return GridPath(Status.INVALID_START, empty, math.inf)
    if occ[g]:
        return GridPath(Status.INVALID_GOAL, empty, math.inf)
    ws = Workspace(occ)
    start_i, goal_i = ws.flat(s), ws.flat(g)
    octile = heuristic == "octile"
    expanded = -1
    for capacity in (2 * ws.free.size + 64, 8 * ws.free.size + 64):
        # rarely a node is re-pushed so often that the first bound is short: the second
        # is the worst case (each node improved once from each of its 8 neighbours)
        expanded = int(
            kernel(ws.free, ws.cols, start_i, goal_i, octile, ws.closed, ws.g, ws.parent, capacity)
        )
        if expanded >= 0:
            break
        ws.reset()
    if not ws.closed[goal_i]:
        return GridPath(Status.NO_PATH, empty, math.inf, int(expanded))
    cells = tracer(ws.parent, start_i, goal_i, ws.cols)
    return GridPath(Status.REACHED, cells, path_cost(cells), int(expanded))
