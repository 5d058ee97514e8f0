"""What the compiled grid searches share: the result type, input checks, scratch buffers.

Moves: orthogonal cost 1, diagonal cost sqrt(2), and no corner cutting (a diagonal step
needs both orthogonal neighbours free), the MovingAI benchmark's rule. The kernels work on
the free mask padded with a blocked border and flattened, so that a neighbour is an index
offset and needs no bounds check.

Scratch buffers (:class:`Scratch`) are kept from one query to the next and never cleared:
a node's record counts only when its mark holds the current search's generation, so a
query costs what it explores, not what the map holds. The previous version allocated
about 62 bytes a cell per query (padded copy, calloc'd ``g`` and ``closed``, a heap of
twice the cells), whose cost depended on the allocator's state (docs/notes/grid-search.md, "Why the
A* seemed slower in a busy process").
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, SupportsIndex

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..checks import shown
from ..errors import ArgumentTypeError, ParameterError
from ..status import Status
from .core import MAX_GENERATION, OVERFLOW, REACHED, SQRT2, pad_free, read_only, same_cells
from .heap import BUCKETS

__all__ = ["GridPath", "path_cost", "turning_points", "HEURISTICS", "SQRT2"]

HEURISTICS = ("euclidean", "octile")
MAX_CELLS = 2**31 - 2**20  # node indices are int32; the padded grid must stay below this

STATUSES = (Status.REACHED, Status.NO_PATH, Status.INVALID_START, Status.INVALID_GOAL)
REACHED_STATUS = Status.REACHED
EMPTY_CELLS = np.empty((0, 2), dtype=np.int64)
EMPTY_CELLS.flags.writeable = False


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

    Examples
    --------
    >>> from iapf.search.astar import astar
    >>> p = astar(np.zeros((3, 3), bool), (0, 0), (2, 2))
    >>> bool(p), p.status.value, p.cells.tolist(), round(p.cost, 4)
    (True, 'reached', [[0, 0], [1, 1], [2, 2]], 2.8284)
    """

    status: Status
    cells: NDArray[np.int64]
    cost: float
    expanded: int = 0

    def __bool__(self) -> bool:
        return bool(self.status)

    @classmethod
    def _of(cls, status: Status, cells: NDArray[np.int64], cost: float, expanded: int) -> GridPath:
        """The same as the constructor, without its per-field ``object.__setattr__``.

        A search on a built grid costs a few microseconds, and the frozen dataclass's
        ``__init__`` was a quarter of that.
        """
        path = object.__new__(cls)
        path.__dict__.update(status=status, cells=cells, cost=cost, expanded=expanded)
        return path


class Scratch:
    """Per-cell buffers of one search at a time, reused without clearing.

    ``rec`` holds the node records of :mod:`iapf.search.core` (g, mark and parent of each
    cell), valid only where the mark is of the current generation ``gen``, so nothing
    needs a reset. ``ent``, ``nodes`` and ``heads`` hold the radix heap; ``free``
    the padded free mask, for the searches that take the grid per query, and what was
    derived from it: ``grid`` a flat copy of the grid (None before the first) and
    ``shape`` its shape, ``table`` its jump distances (:mod:`iapf.search.jumptable`,
    None until built) and ``scan_s`` the seconds scanning searches have spent on it.
    """

    __slots__ = ("cells", "gen", "rec", "ent", "nodes", "heads", "free", "grid", "shape",
                 "table", "scan_s")  # fmt: skip

    def __init__(self, cells: int) -> None:
        self.cells = cells
        self.gen = 0
        self.rec = np.zeros(2 * cells, dtype=np.int64)  # calloc: untouched pages stay free
        self.heads = np.empty(2 * BUCKETS, dtype=np.int64)
        self.free = np.empty(0, dtype=np.bool_)
        self.grid: NDArray[np.bool_] | None = None
        self.shape: tuple[int, ...] = ()
        self.table: NDArray[np.int32] | None = None
        self.scan_s = 0.0
        self.grow_heap(cells + 64)

    def grow_heap(self, capacity: int) -> None:
        self.ent = np.empty(2 * capacity, dtype=np.int64)
        self.nodes = np.empty(capacity, dtype=np.int32)

    def next_generation(self) -> int:
        """The generation of a new search: its marks exceed every mark left behind."""
        self.gen += 2
        if self.gen >= MAX_GENERATION:  # after a billion searches: start again, clean
            self.rec[1::2] = 0
            self.gen = 2
        return self.gen

    def padded_free(self, occ: NDArray[np.bool_]) -> NDArray[np.bool_]:
        """``occ``'s padded free mask, in this scratch's own buffer.

        When ``occ`` holds the cells of the last grid (compared with the copy kept of it,
        8 cells at a time), the mask is already there; otherwise it is written, and what
        was derived from the old grid (``table``, ``scan_s``) goes.
        """
        occ = read_only(occ)  # the kernels compile for one kind of array
        n = (occ.shape[0] + 2) * (occ.shape[1] + 2)
        flat = occ.reshape(-1)
        if self.free.size < n:
            self.free = np.empty(n, dtype=np.bool_)
        elif self.grid is not None and self.shape == occ.shape and same_cells(flat, self.grid):
            return self.free
        pad_free(occ, self.free)
        if self.grid is None or self.grid.size != flat.size:
            self.grid = flat.copy()
        else:
            np.copyto(self.grid, flat)
        self.shape = occ.shape
        self.table = None
        self.scan_s = 0.0
        return self.free


class ScratchPool:
    """Scratch buffers lent to one search at a time, so that concurrent threads never share.

    ``take`` hands out a pooled scratch with room for ``cells`` (or a new one) and ``give``
    takes it back; both are single list operations, atomic under the GIL. At most ``keep``
    are kept, and none over ``max_cells`` cells.
    """

    def __init__(self, keep: int = 2, max_cells: int = 2**62) -> None:
        self.keep = keep
        self.max_cells = max_cells
        self.spare: list[Scratch] = []

    def take(self, cells: int) -> Scratch:
        try:
            s = self.spare.pop()
        except IndexError:
            return Scratch(cells)
        return s if s.cells >= cells else Scratch(cells)

    def give(self, scratch: Scratch) -> None:
        if scratch.cells <= self.max_cells and len(self.spare) < self.keep:
            self.spare.append(scratch)


def as_occupied(occupied: ArrayLike) -> NDArray[np.bool_]:
    occ = np.asarray(occupied)
    if occ.ndim == 0:  # None, a number, a grid object: no array at all
        raise ArgumentTypeError(f"occupied must be a 2-D bool array, got {shown(occupied)}")
    if occ.ndim != 2 or occ.size == 0:
        raise ParameterError(f"occupied must be a non-empty 2-D array, got shape {occ.shape}")
    if occ.dtype != np.bool_:
        if not np.issubdtype(occ.dtype, np.integer) or not np.isin(occ, (0, 1)).all():
            raise ParameterError(f"occupied must be a bool (or 0/1) array, got dtype {occ.dtype}")
        occ = occ.astype(bool)
    if (occ.shape[0] + 2) * (occ.shape[1] + 2) > MAX_CELLS:
        raise ParameterError(f"occupied must have fewer than 2**31 cells, got shape {occ.shape}")
    return np.ascontiguousarray(occ)


def _slow_cell(name: str, rc: object) -> tuple[int, int, tuple[object, ...]]:
    """Anything with two numbers in it, as numpy reads it ([[3, 4]], (3.0, 4.0)): the ints
    and the values as given; int() would raise OverflowError on inf and truncate -0.5 to
    the cell 0, so both are refused."""
    try:
        values = np.asarray(rc).reshape(2)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a (row, col) pair, got {rc!r}") from None
    if values.dtype.kind not in "iuf" or not all(
        math.isfinite(v) and float(v).is_integer() for v in values.tolist()
    ):
        raise ParameterError(f"{name} must be a (row, col) pair of integers, got {rc!r}")
    r, c = (int(v) for v in values.tolist())
    return r, c, tuple(values.tolist())  # as given: 1e+300, not its 301 digits


def as_cell(name: str, rc: object, shape: tuple[int, ...]) -> tuple[int, int]:
    """``rc`` as a ``(row, col)`` of ints on a grid of ``shape``, or a ParameterError."""
    r: int
    c: int
    try:  # the common case, fast: a pair of Python or numpy integers
        pair: tuple[SupportsIndex, SupportsIndex] = rc  # type: ignore[assignment]
        r, c = operator.index(pair[0]), operator.index(pair[1])
        if len(pair) != 2 or not (-(2**63) <= r < 2**63 and -(2**63) <= c < 2**63):
            raise ValueError  # the slow way, which names an odd pair as given
        shown: tuple[object, ...] = (r, c)
    except (TypeError, ValueError, IndexError):
        r, c, shown = _slow_cell(name, rc)
    if not (0 <= r < shape[0] and 0 <= c < shape[1]):
        raise ParameterError(f"{name} {shown} lies outside the grid of shape {tuple(shape)}")
    return r, c


def as_heuristic(heuristic: str) -> bool:
    """True for ``"octile"``, False for ``"euclidean"``; a ParameterError otherwise."""
    if heuristic == "octile":
        return True
    if heuristic == "euclidean":
        return False
    raise ParameterError(f"heuristic must be one of {HEURISTICS}, got {heuristic!r}")


def _cells(cells: Any) -> NDArray[np.int64]:
    """A path's cells as ``(N, 2) int64``, or an error naming ``cells``."""
    try:
        c = np.asarray(cells)
        if c.dtype.kind not in "iu" and c.size:
            raise TypeError
        c = c.astype(np.int64).reshape(-1, 2)
    except (TypeError, ValueError):
        raise ArgumentTypeError(
            f"cells must be (row, col) pairs of integers, got {shown(cells)}"
        ) from None
    return c


def path_cost(cells: ArrayLike) -> float:
    """Length of a cell path: orthogonal moves count 1, diagonal moves sqrt(2).

    Examples
    --------
    >>> path_cost([[0, 0], [1, 1], [1, 2]])  # doctest: +ELLIPSIS
    2.414213562...
    """
    c = _cells(cells)
    if len(c) < 2:
        return 0.0
    d = np.abs(np.diff(c, axis=0)).sum(axis=1)
    return float(np.count_nonzero(d == 1) + SQRT2 * np.count_nonzero(d == 2))


def turning_points(cells: ArrayLike) -> NDArray[np.int64]:
    """Cells where a path changes direction, with its first and last cell.

    These are the paper's intermediate target points (§3).

    Examples
    --------
    >>> turning_points([[0, 0], [0, 1], [0, 2], [1, 3], [2, 4], [3, 4]]).tolist()
    [[0, 0], [0, 2], [2, 4], [3, 4]]
    """
    c = _cells(cells)
    if len(c) <= 2:
        return c.copy()
    d = np.diff(c, axis=0)
    change = np.any(d[1:] != d[:-1], axis=1)
    keep = np.concatenate([[True], change, [True]])
    return c[keep]


SHARED_POOL = ScratchPool(keep=2, max_cells=2**22)
"""The scratch of :func:`iapf.astar` and :func:`iapf.jps`: kept for grids up to about 2048²."""


def run(
    kernel: Callable[..., tuple[int, int, NDArray[np.int64], float]],
    free: NDArray[np.bool_],
    cols: int,
    start: int,
    goal: int,
    scratch: Scratch,
    *more: object,
) -> GridPath:
    """Run a compiled search on ``scratch`` and build its result.

    ``kernel(free, cols, start, goal, *more, rec, gen, ent, nodes, heads)`` (one of the
    ``search_*`` functions of :mod:`iapf.search.astar` and :mod:`iapf.search.jps`) returns
    ``(code, expanded, cells, cost)``; when its heap ran out of room (``OVERFLOW``, rare:
    the heap holds as many live entries as the grid has cells), it runs again with twice
    the room.
    """
    while True:
        gen = scratch.gen + 2
        if gen >= MAX_GENERATION:
            gen = scratch.next_generation()
        scratch.gen = gen
        code, expanded, cells, cost = kernel(
            free, cols, start, goal, *more, scratch.rec, gen, scratch.ent, scratch.nodes,
            scratch.heads,
        )  # fmt: skip
        if code == REACHED:
            return GridPath._of(REACHED_STATUS, cells, cost, expanded)
        if code != OVERFLOW:
            return GridPath._of(STATUSES[code], EMPTY_CELLS, math.inf, expanded)
        scratch.grow_heap(scratch.nodes.size * 2)
