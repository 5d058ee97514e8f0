"""The connected regions of a grid's free cells, under the searches' moves.

A diagonal move needs both cells beside it free (no corner cutting, :mod:`iapf.search.common`),
so wherever a diagonal move goes, two straight moves go too: the cells an 8-connected search
can reach from a cell are its 4-connected region of free cells. Two cells of different regions
have no path between them, and a search between them would expand every cell of the start's
region before it says so; :func:`free_regions` labels the regions in one pass over the grid
(runs of free cells along rows, joined where they touch the row above), so that a caller can
answer such a query without searching.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = ["free_regions"]


@numba.njit(cache=True, nogil=True)
def _root(parent: NDArray[np.int32], i: int) -> int:
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@numba.njit(cache=True, nogil=True)
def free_regions(occupied: NDArray[np.bool_]) -> NDArray[np.int32]:
    """A label per cell: -1 on blocked cells, else the number of its region (0, 1, ...).

    Two free cells share a label exactly when a path of 4-connected free cells joins them,
    which is when an 8-connected search without corner cutting finds a path between them.

    Examples
    --------
    >>> occ = np.array([[0, 1, 0], [0, 1, 0], [0, 0, 1]], dtype=bool)
    >>> free_regions(occ).tolist()
    [[0, -1, 1], [0, -1, 1], [0, 0, -1]]
    """
    rows, cols = occupied.shape
    run = np.full((rows, cols), -1, dtype=np.int32)
    parent = np.empty(rows * ((cols + 1) // 2) + 1, dtype=np.int32)  # runs a row at most
    runs = np.int64(0)  # int64s (not a literal, nor run's int32): _root compiles once
    for r in range(rows):
        c = 0
        while c < cols:
            if occupied[r, c]:
                c += 1
                continue
            here = runs
            parent[here] = here
            runs += 1
            joined = -1  # the run above that this one was last joined to
            while c < cols and not occupied[r, c]:
                run[r, c] = here
                if r > 0:
                    above = run[r - 1, c]
                    if above >= 0 and above != joined:
                        joined = above
                        a, b = _root(parent, np.int64(above)), _root(parent, here)  # type: ignore[arg-type]
                        if a != b:
                            parent[max(a, b)] = min(a, b)
                c += 1
    label = np.full(runs, -1, dtype=np.int32)
    count = 0
    for i in range(runs):
        j = _root(parent, i)
        if label[j] < 0:
            label[j] = count
            count += 1
        label[i] = label[j]
    for r in range(rows):
        for c in range(cols):
            if run[r, c] >= 0:
                run[r, c] = label[run[r, c]]
    return run
