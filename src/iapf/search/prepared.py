"""Many searches on one fixed grid: :class:`GridSearch`.

The grid is checked, copied, padded and preprocessed once; each query then costs what it
explores, and nothing that grows with the map. Two preprocessings serve
:meth:`GridSearch.jps`: JPS+'s table of jump distances (:mod:`iapf.search.jumptable`), so that
scans are looked up instead of walked, and exact distances from a few landmarks
(:mod:`iapf.search.landmarks`), whose bounds sharpen the heuristic where walls make the octile
distance optimistic. :meth:`GridSearch.astar` runs the kernel of :func:`iapf.astar` on the
padded grid. Scratch buffers are reused from one query to the next without being cleared
(:class:`~iapf.search.common.Scratch`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError
from .astar import SEARCHES as ASTAR_SEARCHES
from .common import GridPath, ScratchPool, as_cell, as_heuristic, as_occupied, run
from .core import pad_free, read_only
from .jps import NO_DIST
from .jps import TABLE_SEARCHES as JPS_SEARCHES
from .jumptable import build_table
from .landmarks import landmark_distances

__all__ = ["GridSearch"]

LANDMARK_BYTES = 2**26  # the landmark distances of the default take at most 64 MiB
MAX_LANDMARKS = 16


def default_landmarks(cells: int) -> int:
    """Landmarks for a padded grid of ``cells``: 16 up to about 724², fewer beyond.

    Examples
    --------
    >>> default_landmarks(514 * 514), default_landmarks(1026 * 1026), default_landmarks(4100**2)
    (16, 7, 0)
    """
    return min(MAX_LANDMARKS, LANDMARK_BYTES // (8 * cells))


class GridSearch:
    """A* and Jump Point Search over one fixed occupancy grid, built once, queried often.

    Parameters
    ----------
    occupied : (H, W) bool (or 0/1) array
        True where a cell is blocked. It is copied: changing the array later does not
        change the search (build a new ``GridSearch`` for a new grid).
    landmarks : int, optional
        Landmark distance fields for :meth:`jps` (8 bytes a cell each); by default 16,
        fewer on grids over about 724² so that they take at most 64 MiB, none over about
        2,900². ``0`` turns them off.

    Notes
    -----
    Moves, costs and statuses are those of :func:`iapf.astar` and :func:`iapf.jps`, and so
    are the paths of :meth:`astar` (``GridSearch(grid).astar(s, g)`` returns exactly
    ``iapf.astar(grid, s, g)``, for either heuristic) and of :meth:`jps` without
    landmarks. With landmarks, :meth:`jps` expands fewer nodes and may return another of
    several equally short paths.

    Building (measured on 512² maps: 0.1-0.9 s, most of it the landmarks' Dijkstra
    searches) copies and pads the grid, computes 8 jump distances a cell (32 bytes a
    cell) and the landmark fields; :attr:`nbytes` says what it holds. The first query
    allocates a scratch (about 36 bytes a cell, touched only where searched); later
    queries reuse it.

    An instance is immutable. It may be shared between threads: each query borrows a
    scratch of its own (from a small pool, or a new one when all are lent out), and the
    compiled searches release the GIL, so queries in several threads run in parallel.

    Examples
    --------
    >>> grid = np.array([[0, 0, 0, 0],
    ...                  [0, 1, 1, 0],
    ...                  [0, 0, 0, 0]], dtype=bool)
    >>> search = GridSearch(grid)
    >>> p = search.jps((1, 0), (1, 3))
    >>> p.status.value, p.cells.tolist(), p.cost
    ('reached', [[1, 0], [0, 0], [0, 1], [0, 2], [0, 3], [1, 3]], 5.0)
    >>> search.astar((1, 0), (1, 3)).cost, search.astar((1, 1), (0, 0)).status.value
    (5.0, 'invalid_start')
    """

    __slots__ = ("_occupied", "_free", "_cols", "_cells", "_table", "_dist", "_landmarks", "_pool")
    _occupied: NDArray[np.bool_]  # the caller's grid, copied, read-only
    _free: NDArray[np.bool_]  # padded flat free mask (private: the kernels take it writable)
    _cols: int  # padded width
    _cells: int  # padded cells
    _table: NDArray[np.int32]  # jump distances, iapf.search.jumptable
    _dist: NDArray[np.float64]  # landmark distances, iapf.search.landmarks
    _landmarks: int
    _pool: ScratchPool

    def __init__(self, occupied: ArrayLike, *, landmarks: int | None = None) -> None:
        if landmarks is not None and (
            isinstance(landmarks, bool) or not isinstance(landmarks, int) or landmarks < 0
        ):
            raise ParameterError(f"landmarks must be None or an int >= 0, got {landmarks!r}")
        occ = as_occupied(occupied).copy()
        occ.flags.writeable = False
        rows, cols = occ.shape[0] + 2, occ.shape[1] + 2
        if landmarks is None:
            landmarks = default_landmarks(rows * cols)
        free = np.empty(rows * cols, dtype=np.bool_)
        pad_free(read_only(occ), free)
        init = object.__setattr__
        init(self, "_occupied", occ)
        init(self, "_free", free)
        init(self, "_cols", cols)
        init(self, "_cells", rows * cols)
        init(self, "_table", build_table(free, rows, cols))
        if not free.any():
            landmarks = 0
        init(self, "_landmarks", landmarks)
        init(self, "_dist", landmark_distances(free, cols, landmarks) if landmarks else NO_DIST)
        init(self, "_pool", ScratchPool(keep=4))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"GridSearch is immutable: cannot set {name!r}")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"GridSearch is immutable: cannot delete {name!r}")

    def __repr__(self) -> str:
        rows, cols = self._occupied.shape
        blocked = int(np.count_nonzero(self._occupied))
        return f"GridSearch({rows}x{cols} cells, {blocked} blocked)"

    @property
    def occupied(self) -> NDArray[np.bool_]:
        """The grid searched, ``(H, W)`` bool, read-only."""
        return self._occupied

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)`` of the grid."""
        rows, cols = self._occupied.shape
        return rows, cols

    @property
    def landmarks(self) -> int:
        """How many landmark distance fields sharpen :meth:`jps`'s heuristic."""
        return self._landmarks

    @property
    def nbytes(self) -> int:
        """Bytes held by the grid, its padded copy and the jump table (not the scratch)."""
        return int(
            self._occupied.nbytes + self._free.nbytes + self._table.nbytes + self._dist.nbytes
        )

    def astar(self, start: ArrayLike, goal: ArrayLike, *, heuristic: str = "octile") -> GridPath:
        """A* from ``start`` to ``goal``: the result of :func:`iapf.astar` on this grid.

        Parameters
        ----------
        start, goal : (row, col)
            Cells on the grid; a blocked one gives status ``INVALID_START`` or
            ``INVALID_GOAL``, one outside the grid a ParameterError.
        heuristic : {"octile", "euclidean"}
            As in :func:`iapf.astar`.
        """
        return self._query(ASTAR_SEARCHES[as_heuristic(heuristic)], start, goal, ())

    def jps(self, start: ArrayLike, goal: ArrayLike, *, heuristic: str = "octile") -> GridPath:
        """Jump Point Search on the jump table: the result of :func:`iapf.jps` on this grid.

        Same parameters as :meth:`astar`; ``expanded`` counts jump points.
        """
        kernel = JPS_SEARCHES[as_heuristic(heuristic)]
        return self._query(kernel, start, goal, (self._table, self._dist, self._landmarks))

    def _query(self, kernel: Any, start: ArrayLike, goal: ArrayLike, more: tuple) -> GridPath:
        shape = self._occupied.shape
        r0, c0 = as_cell("start", start, shape)
        r1, c1 = as_cell("goal", goal, shape)
        cols = self._cols
        scratch = self._pool.take(self._cells)
        try:
            s, g = (r0 + 1) * cols + c0 + 1, (r1 + 1) * cols + c1 + 1
            return run(kernel, self._free, cols, s, g, scratch, *more)
        finally:
            self._pool.give(scratch)
