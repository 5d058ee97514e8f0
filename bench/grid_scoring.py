"""Re-scoring of grid paths, independent of every planner under test.

Whatever a planner says about its own path, the benchmark measures the path itself:
its length (orthogonal step 1, diagonal step sqrt(2)), whether it is a path at all (ends on
the start and the goal, every cell free and on the grid, every step to one of the 8
neighbours) and how many of its diagonal steps cut a corner (pass a blocked orthogonal
neighbour, which the MovingAI rule forbids). The optimal no-corner-cutting cost that it is
compared with comes from scipy's Dijkstra on an explicit graph of that move rule, so that
not even the reference is produced by the code being benchmarked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

SQRT2 = math.sqrt(2.0)
COST_TOLERANCE = 1e-6  # relative: a cost counts as optimal within 1e-6 * max(1, optimal)


@dataclass(frozen=True)
class PathScore:
    """What a returned path really is.

    Attributes
    ----------
    found : bool
        The planner returned a non-empty path.
    valid : bool
        Found, starts on the start, ends on the goal, every cell on the grid and free,
        every step to one of the 8 neighbours.
    problem : str
        Why the path is not valid ("" when it is).
    cost : float
        ``orthogonal + sqrt(2) * diagonal`` for a valid path; the sum of the Euclidean
        step lengths otherwise; ``inf`` when nothing was found.
    orthogonal, diagonal : int
        Step counts.
    corner_cuts : int
        Diagonal steps with at least one blocked orthogonal neighbour.
    """

    found: bool
    valid: bool
    problem: str
    cost: float
    orthogonal: int
    diagonal: int
    corner_cuts: int


def score_path(
    occupied: NDArray[np.bool_],
    cells: NDArray[np.integer] | None,
    start: tuple[int, int],
    goal: tuple[int, int],
) -> PathScore:
    """Measure a ``(K, 2)`` path of ``(row, col)`` cells on ``occupied`` (True = blocked).

    Examples
    --------
    >>> occ = np.array([[0, 1], [0, 0]], dtype=bool)
    >>> s = score_path(occ, np.array([[0, 0], [1, 1]]), (0, 0), (1, 1))
    >>> s.valid, s.corner_cuts, round(s.cost, 6)
    (True, 1, 1.414214)
    """
    if cells is None or len(cells) == 0:
        return PathScore(False, False, "no path", math.inf, 0, 0, 0)
    c = np.asarray(cells, dtype=np.int64)
    if c.ndim != 2 or c.shape[1] != 2:
        return PathScore(True, False, f"cells of shape {c.shape}", math.nan, 0, 0, 0)
    rows, cols = occupied.shape
    step = np.diff(c, axis=0)
    length = float(np.hypot(step[:, 0], step[:, 1]).sum())
    adr, adc = np.abs(step[:, 0]), np.abs(step[:, 1])
    orthogonal = int(np.count_nonzero(adr + adc == 1))
    diagonal = int(np.count_nonzero((adr == 1) & (adc == 1)))
    inside = (c[:, 0] >= 0) & (c[:, 0] < rows) & (c[:, 1] >= 0) & (c[:, 1] < cols)
    problem = ""
    if tuple(c[0]) != tuple(start):
        problem = f"starts at {tuple(c[0].tolist())}, not {tuple(start)}"
    elif tuple(c[-1]) != tuple(goal):
        problem = f"ends at {tuple(c[-1].tolist())}, not {tuple(goal)}"
    elif not inside.all():
        problem = f"cell {tuple(c[~inside][0].tolist())} is off the grid"
    elif occupied[c[:, 0], c[:, 1]].any():
        bad = c[occupied[c[:, 0], c[:, 1]]][0]
        problem = f"cell {tuple(bad.tolist())} is blocked"
    elif orthogonal + diagonal != len(step):
        k = int(np.flatnonzero(np.maximum(adr, adc) != 1)[0])
        problem = f"step {k} from {tuple(c[k].tolist())} to {tuple(c[k + 1].tolist())}"
    if problem:
        cuts = 0
        if inside.all():
            cuts = _corner_cuts(occupied, c, step)
        return PathScore(True, False, problem, length, orthogonal, diagonal, cuts)
    cost = orthogonal + SQRT2 * diagonal
    return PathScore(True, True, "", cost, orthogonal, diagonal, _corner_cuts(occupied, c, step))


def _corner_cuts(occ: NDArray[np.bool_], c: NDArray[np.int64], step: NDArray[np.int64]) -> int:
    diag = (np.abs(step[:, 0]) == 1) & (np.abs(step[:, 1]) == 1)
    if not diag.any():
        return 0
    frm, to = c[:-1][diag], c[1:][diag]
    side_a = occ[frm[:, 0], to[:, 1]]  # same row as the step's first cell
    side_b = occ[to[:, 0], frm[:, 1]]
    return int(np.count_nonzero(side_a | side_b))


def corner_free_edges(
    occupied: NDArray[np.bool_],
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
    """Every legal move once, as flat cell indices ``u < v`` and its length.

    Orthogonal moves between free cells cost 1; diagonal moves cost sqrt(2) and need both
    orthogonal neighbours free (no corner cutting).

    Examples
    --------
    >>> u, v, w = corner_free_edges(np.array([[0, 0], [0, 1]], dtype=bool))
    >>> sorted(zip(u.tolist(), v.tolist(), w.tolist()))
    [(0, 1, 1.0), (0, 2, 1.0)]
    """
    occ = np.asarray(occupied, dtype=bool)
    rows, cols = occ.shape
    free = ~occ
    index = np.arange(rows * cols, dtype=np.int64).reshape(rows, cols)
    parts = []
    # right, down, down-right, down-left
    right = free[:, :-1] & free[:, 1:]
    parts.append((index[:, :-1][right], index[:, 1:][right], 1.0))
    down = free[:-1, :] & free[1:, :]
    parts.append((index[:-1, :][down], index[1:, :][down], 1.0))
    square = free[:-1, :-1] & free[:-1, 1:] & free[1:, :-1] & free[1:, 1:]
    parts.append((index[:-1, :-1][square], index[1:, 1:][square], SQRT2))
    parts.append((index[:-1, 1:][square], index[1:, :-1][square], SQRT2))
    u = np.concatenate([p[0] for p in parts])
    v = np.concatenate([p[1] for p in parts])
    w = np.concatenate([np.full(len(p[0]), p[2]) for p in parts])
    return u, v, w


def move_graph(occupied: NDArray[np.bool_]) -> csr_matrix:
    """The no-corner-cutting move graph as a symmetric sparse matrix over flat cells."""
    n = occupied.size
    u, v, w = corner_free_edges(occupied)
    return csr_matrix(
        (np.concatenate([w, w]), (np.concatenate([u, v]), np.concatenate([v, u]))), shape=(n, n)
    )


def optimal_cost(
    graph: csr_matrix,
    shape: tuple[int, int],
    start: tuple[int, int],
    goal: tuple[int, int],
    *,
    bound: float = math.inf,
) -> float:
    """Shortest no-corner-cutting cost from ``start`` to ``goal`` (``inf`` if none).

    ``bound``, when given, stops Dijkstra at that distance (plus a margin), which bounds the
    work by the disc that the answer lies in; a cost above the bound comes back ``inf``.

    Examples
    --------
    >>> occ = np.array([[0, 0, 0], [1, 1, 0], [0, 0, 0]], dtype=bool)
    >>> optimal_cost(move_graph(occ), occ.shape, (0, 0), (2, 0))
    6.0
    """
    s = start[0] * shape[1] + start[1]
    g = goal[0] * shape[1] + goal[1]
    limit = bound * (1 + 1e-9) + 1e-6 if math.isfinite(bound) else np.inf
    dist = dijkstra(graph, directed=True, indices=s, limit=limit)
    return float(dist[g])


def cost_matches(cost: float, optimal: float, tolerance: float | None = None) -> bool:
    """True when ``cost`` equals ``optimal`` within ``tolerance`` (default relative 1e-6).

    Examples
    --------
    >>> cost_matches(2 + SQRT2, 3.4142135), cost_matches(3.5, 3.4142135)
    (True, False)
    """
    if not (math.isfinite(cost) and math.isfinite(optimal)):
        return False
    tol = COST_TOLERANCE * max(1.0, optimal) if tolerance is None else tolerance
    return abs(cost - optimal) <= tol


def growth_exponent(cells: list[float], seconds: list[float]) -> float:
    """Slope of ``log(seconds)`` against ``log(cells)``, least squares.

    Examples
    --------
    >>> round(growth_exponent([1e4, 1e5, 1e6], [1e-3, 1e-2, 1e-1]), 6)
    1.0
    """
    x = np.log(np.asarray(cells, dtype=float))
    y = np.log(np.asarray(seconds, dtype=float))
    return float(np.polyfit(x, y, 1)[0])
