"""A* on 8-connected occupancy grids, and the turning points of its paths.

Moves: orthogonal cost 1, diagonal cost sqrt(2), and no corner cutting (a diagonal step
needs both orthogonal neighbours free), the MovingAI benchmark's rule. Heuristics:
``"euclidean"`` (the paper's) and ``"octile"``; both are admissible and consistent, so
both return optimal paths. The search itself is one compiled kernel over plain arrays.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ParameterError
from .status import Status

__all__ = ["GridPath", "astar", "turning_points", "path_cost", "HEURISTICS"]

SQRT2 = math.sqrt(2.0)
HEURISTICS = ("euclidean", "octile")

# neighbour order fixes tie-breaking, hence the exact path returned
_DR = np.array([-1, 1, 0, 0, -1, -1, 1, 1], dtype=np.int64)
_DC = np.array([0, 0, -1, 1, -1, 1, -1, 1], dtype=np.int64)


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
def _search(
    occ: NDArray[np.bool_], sr: int, sc: int, gr: int, gc: int, octile: bool
) -> tuple[NDArray[np.int64], int]:
    rows, cols = occ.shape
    n = rows * cols
    g = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    closed = np.zeros(n, dtype=np.bool_)
    start = sr * cols + sc
    goal = gr * cols + gc
    g[start] = 0.0
    heap = [(0.0, 0.0, start)]
    expanded = 0
    while len(heap) > 0:
        f, neg_g, node = heapq.heappop(heap)
        if closed[node]:
            continue
        closed[node] = True
        expanded += 1
        if node == goal:
            break
        r = node // cols
        c = node - r * cols
        gn = g[node]
        for k in range(8):
            nr = r + _DR[k]
            nc = c + _DC[k]
            if nr < 0 or nr >= rows or nc < 0 or nc >= cols or occ[nr, nc]:
                continue
            if k >= 4:
                if occ[r, nc] or occ[nr, c]:
                    continue  # no corner cutting
                step = 1.4142135623730951
            else:
                step = 1.0
            nb = nr * cols + nc
            if closed[nb]:
                continue
            cand = gn + step
            if cand < g[nb]:
                g[nb] = cand
                parent[nb] = node
                dr = abs(nr - gr)
                dc = abs(nc - gc)
                if octile:
                    h = max(dr, dc) + 0.41421356237309515 * min(dr, dc)
                else:
                    h = math.sqrt(dr * dr + dc * dc)
                heapq.heappush(heap, (cand + h, -cand, nb))
    if not closed[goal]:
        return np.empty((0, 2), dtype=np.int64), expanded
    length = 1
    node = goal
    while node != start:
        node = parent[node]
        length += 1
    cells = np.empty((length, 2), dtype=np.int64)
    node = goal
    for i in range(length - 1, -1, -1):
        cells[i, 0] = node // cols
        cells[i, 1] = node % cols
        node = parent[node]
    return cells, expanded


def _as_occupied(occupied: ArrayLike) -> NDArray[np.bool_]:
    occ = np.asarray(occupied)
    if occ.ndim != 2 or occ.size == 0:
        raise ParameterError(f"occupied must be a non-empty 2-D array, got shape {occ.shape}")
    if occ.dtype != np.bool_:
        if not np.issubdtype(occ.dtype, np.integer) or not np.isin(occ, (0, 1)).all():
            raise ParameterError(f"occupied must be a bool (or 0/1) array, got dtype {occ.dtype}")
        occ = occ.astype(bool)
    return np.ascontiguousarray(occ)


def _as_cell(name: str, rc: ArrayLike, shape: tuple[int, ...]) -> tuple[int, int]:
    try:
        r, c = (int(v) for v in np.asarray(rc).reshape(2))
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a (row, col) pair, got {rc!r}") from None
    if not (0 <= r < shape[0] and 0 <= c < shape[1]):
        raise ParameterError(f"{name} {(r, c)} lies outside the grid of shape {tuple(shape)}")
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


def astar(
    occupied: ArrayLike,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    heuristic: str = "euclidean",
) -> GridPath:
    """Shortest 8-connected path without corner cutting from ``start`` to ``goal``.

    Parameters
    ----------
    occupied : (H, W) bool array
        True where a cell is blocked.
    start, goal : (row, col)
        Cells on the grid.
    heuristic : {"euclidean", "octile"}
        ``"euclidean"`` is the paper's choice; ``"octile"`` expands fewer nodes.

    Examples
    --------
    >>> grid = np.array([[0, 0, 0],  # no corner cutting: (0, 1) -> (1, 2) is not a move
    ...                  [1, 1, 0],
    ...                  [0, 0, 0]], dtype=bool)
    >>> p = astar(grid, (0, 0), (2, 0))
    >>> p.status, p.cells.tolist(), round(p.cost, 6)
    (<Status.REACHED: 'reached'>, [[0, 0], [0, 1], [0, 2], [1, 2], [2, 2], [2, 1], [2, 0]], 6.0)
    >>> bool(astar(grid, (0, 0), (1, 0)))
    False
    """
    if heuristic not in HEURISTICS:
        raise ParameterError(f"heuristic must be one of {HEURISTICS}, got {heuristic!r}")
    occ = _as_occupied(occupied)
    s = _as_cell("start", start, occ.shape)
    g = _as_cell("goal", goal, occ.shape)
    empty = np.empty((0, 2), dtype=np.int64)
    if occ[s]:
        return GridPath(Status.INVALID_START, empty, math.inf)
    if occ[g]:
        return GridPath(Status.INVALID_GOAL, empty, math.inf)
    cells, expanded = _search(occ, s[0], s[1], g[0], g[1], heuristic == "octile")
    if len(cells) == 0:
        return GridPath(Status.NO_PATH, empty, math.inf, int(expanded))
    return GridPath(Status.REACHED, cells, path_cost(cells), int(expanded))


def turning_points(cells: ArrayLike) -> NDArray[np.int64]:
    """Cells where a path changes direction, with its first and last cell.

    These are the paper's intermediate target points (§3).

    Examples
    --------
    >>> turning_points([[0, 0], [0, 1], [0, 2], [1, 3], [2, 4], [3, 4]]).tolist()
    [[0, 0], [0, 2], [2, 4], [3, 4]]
    """
    c = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    if len(c) <= 2:
        return c.copy()
    d = np.diff(c, axis=0)
    change = np.any(d[1:] != d[:-1], axis=1)
    keep = np.concatenate([[True], change, [True]])
    return c[keep]
