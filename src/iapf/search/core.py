"""Compiled pieces that every grid search shares: node records, costs, keys, the trace.

**Node records.** ``rec`` holds two int64 per cell of the padded flat grid: ``rec[2n]`` is
node ``n``'s cost g (as bits, below), ``rec[2n + 1]`` its mark in the high 32 bits and its
parent in the low 32. The mark is the search's generation ``gen`` while the node is open and
``gen + 1`` once it is closed; a smaller mark, left by an earlier search, means "not
reached", so nothing is cleared between searches. Keeping g, mark and parent side by side
costs one cache line per node visited, not three.

The searches are compiled twice, once per heuristic (:func:`iapf.search.astar.kernel`), so that the
choice costs no branch in their inner loops; the helpers here take ``octile`` as a
constant then.

**Costs.** With the Euclidean heuristic, g is a float64 (stored as its bits) summed one move
at a time, as every earlier version did, so that its paths stay the same. With the octile
heuristic, g is the exact pair (straight moves ``a``, diagonal moves ``b``) packed as
``a << 32 | b``: a move is one integer addition, its value ``a + sqrt(2) b`` is computed
afresh, so equal costs are equal floats, and so are equal f. Among equal keys the radix
heap pops the last pushed, so such a search runs straight along a plateau of equal f.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic
from numpy.typing import NDArray

from ..nrtfree import inlined
from .heap import radix_key

__all__ = [
    "canonical_moves",
    "f_key",
    "float_of",
    "g_less",
    "g_of",
    "g_step",
    "pad_free",
    "read_only",
    "row_of",
    "same_cells",
    "set_node",
    "set_word",
    "trace",
    "word_of",
]

SQRT2 = math.sqrt(2.0)
LOW = np.int64(0xFFFFFFFF)
# what a search returns as its first value
REACHED, NO_PATH, INVALID_START, INVALID_GOAL, OVERFLOW = 0, 1, 2, 3, -1
MARK = 1 << 32  # one generation, in a record's second word
MAX_GENERATION = 2**31 - 4  # marks stay positive int64 halves


@inlined
def word_of(rec: NDArray[np.int64], n: int) -> int:
    """Node ``n``'s mark and parent (an unsigned index: numba then adds no wrap-around)."""
    return rec[np.uint64(2 * n + 1)]


@inlined
def g_of(rec: NDArray[np.int64], n: int) -> int:
    """Node ``n``'s cost g, as bits."""
    return rec[np.uint64(2 * n)]


@inlined
def set_word(rec: NDArray[np.int64], n: int, word: int) -> None:
    rec[np.uint64(2 * n + 1)] = word


@inlined
def set_node(rec: NDArray[np.int64], n: int, g: int, word: int) -> None:
    """Node ``n`` reached with cost ``g`` (bits) and mark and parent ``word``."""
    rec[np.uint64(2 * n)] = g
    rec[np.uint64(2 * n + 1)] = word


@inlined
def move_index(sr: int, sc: int) -> int:
    """The index (order of ``DR``/``DC``) of the move by ``sr`` rows and ``sc`` columns."""
    if sr == 0:
        return 2 if sc < 0 else 3
    if sc == 0:
        return 0 if sr < 0 else 1
    return 4 + 2 * (sr > 0) + (sc > 0)


@inlined
def canonical_moves(free: NDArray[np.bool_], node: int, cols: int, sr: int, sc: int) -> int:
    """The canonical moves from a node entered along (sr, sc), as a bit mask.

    An optimal path can always be ordered so that it follows these (Harabor and Grastien's
    pruning rules without corner cutting); JPS scans along them, and A* with the octile
    heuristic relaxes only them.

    Diagonal arrival: the diagonal and its two straight parts. Straight arrival: ahead,
    and towards a side only where that side is *forced* -- its cell is free but the one
    behind it blocked (the end of a wall we just passed): the side and the diagonal
    forward to it. Where the cell behind is free, the path round that side through the
    cell behind is as short, so it is left to the scans from behind.
    """
    if sr != 0 and sc != 0:
        return (1 << move_index(sr, 0)) | (1 << move_index(0, sc)) | (1 << move_index(sr, sc))
    back = -(sr * cols + sc)  # one cell back along the arrival
    moves = 1 << move_index(sr, sc)
    for side in (-1, 1):
        offset = side if sr != 0 else side * cols
        if free[node + offset] and not free[node + offset + back]:
            if sr != 0:
                moves |= (1 << move_index(0, side)) | (1 << move_index(sr, side))
            else:
                moves |= (1 << move_index(side, 0)) | (1 << move_index(side, sc))
    return moves


@intrinsic
def float_of(typingctx, x):
    """The float64 whose bits are the int64 ``x`` (a register move)."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


@intrinsic
def bits_of(typingctx, x):
    """The bits of the float64 ``x`` as an int64 (a register move)."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@inlined
def row_of(node: int, inv_cols: float) -> int:
    """``node // cols`` by a multiplication, with ``inv_cols = 1 / cols``.

    Exact: ``(node + 0.5) / cols`` lies at least ``0.5 / cols`` from an integer, and the
    float error stays below that for any node under 2**51. A 64-bit division costs tens of
    cycles; the searches need a row for every node they expand.
    """
    return int((node + 0.5) * inv_cols)


@inlined
def pair_value(pair: int) -> float:
    """``a + sqrt(2) b`` of a count pair packed as ``a << 32 | b``."""
    return (pair >> 32) + SQRT2 * (pair & LOW)


@inlined
def g_step(g: int, steps: int, diagonal: bool, octile: bool) -> int:
    """The cost ``g`` (bits) plus ``steps`` straight or diagonal moves."""
    if octile:
        return g + (steps if diagonal else steps << 32)
    step = steps * 1.4142135623730951 if diagonal else float(steps)
    return bits_of(float_of(g) + step)  # type: ignore[call-arg]


@inlined
def g_less(a: int, b: int, octile: bool) -> bool:
    """Whether cost ``a`` is below cost ``b`` (both bits)."""
    if octile:
        return pair_value(a) < pair_value(b)
    return float_of(a) < float_of(b)  # type: ignore[call-arg]


@inlined
def g_value(g: int, octile: bool) -> float:
    """The cost ``g`` (bits) as a float."""
    if octile:
        return pair_value(g)
    return float_of(g)  # type: ignore[call-arg]


@inlined
def h_value(dr: int, dc: int, octile: bool) -> float:
    """The heuristic for ``dr`` rows and ``dc`` columns, as a float."""
    if octile:
        lo = min(dr, dc)
        return pair_value(((max(dr, dc) - lo) << 32) + lo)
    return math.sqrt(dr * dr + dc * dc)


@inlined
def f_key(g: int, dr: int, dc: int, octile: bool) -> int:
    """The heap key of ``g + h`` for a node ``dr`` rows and ``dc`` columns from the goal."""
    if octile:
        lo = min(dr, dc)
        return radix_key(pair_value(g + ((max(dr, dc) - lo) << 32) + lo))
    return radix_key(float_of(g) + math.sqrt(dr * dr + dc * dc))  # type: ignore[call-arg]


@inlined
def endpoints(free: NDArray[np.bool_], start: int, goal: int) -> int:
    """``REACHED`` when start and goal are free, else the code saying which is blocked."""
    if not free[start]:
        return INVALID_START
    if not free[goal]:
        return INVALID_GOAL
    return REACHED


@numba.njit(cache=True, nogil=True)
def outcome(code: int, expanded: int, rec, gen: int, start: int, goal: int, cols: int):
    """A search's answer ``(code, expanded, cells, cost)`` from its kernel's expansions.

    ``code`` is that of :func:`endpoints`; ``expanded`` -1 means that the heap overflowed.
    """
    none = np.empty((0, 2), dtype=np.int64)
    if code != REACHED:
        return code, 0, none, math.inf
    if expanded < 0:
        return OVERFLOW, 0, none, math.inf
    if rec[2 * goal + 1] < (gen + 1) << 32:
        return NO_PATH, expanded, none, math.inf
    cells, cost = trace(rec, start, goal, cols)
    return REACHED, expanded, cells, cost


@numba.njit(cache=True, nogil=True)
def trace(rec: NDArray[np.int64], start: int, goal: int, cols: int) -> tuple:
    """Cells (row, col) of the unpadded grid from ``start`` to ``goal``, and their cost.

    Each node's parent lies on a straight line or a diagonal from it (a neighbour, or a
    jump point further away); every cell in between is filled in. The cost is counted from
    the moves, ``straight + sqrt(2) * diagonal``, exactly as :func:`iapf.path_cost` does.
    """
    inv = 1.0 / cols
    length = 1
    straight = 0
    diagonal = 0
    node = goal
    while node != start:
        p = rec[2 * node + 1] & LOW
        nr, pr = row_of(node, inv), row_of(p, inv)
        dr = abs(nr - pr)
        dc = abs((node - nr * cols) - (p - pr * cols))
        if dr != 0 and dc != 0:
            diagonal += dr
        else:
            straight += dr + dc
        length += max(dr, dc)
        node = p
    cells = np.empty((length, 2), dtype=np.int64)
    i = length - 1
    r = row_of(goal, inv)
    c = goal - r * cols
    cells[i, 0] = r - 1
    cells[i, 1] = c - 1
    node = goal
    while node != start:
        p = rec[2 * node + 1] & LOW
        pr = row_of(p, inv)
        pc = p - pr * cols
        sr = (pr > r) - (pr < r)
        sc = (pc > c) - (pc < c)
        while r != pr or c != pc:
            r += sr
            c += sc
            i -= 1
            cells[i, 0] = r - 1
            cells[i, 1] = c - 1
        node = p
    return cells, straight + SQRT2 * diagonal


def read_only(a: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """``a`` itself when it is read-only, else a read-only view of it (no copy).

    The kernels that only read a grid take it through this, so that numba compiles them
    once, not once for writable grids and again for read-only ones.

    >>> read_only(np.zeros(3, dtype=bool)).flags.writeable
    False
    """
    if not a.flags.writeable:
        return a
    view = a.view()
    view.flags.writeable = False
    return view


@numba.njit(cache=True, nogil=True)
def pad_free(occ: NDArray[np.bool_], out: NDArray[np.bool_]) -> None:
    """Write the free mask of ``occ`` with a blocked border, flattened, into ``out``."""
    rows, cols = occ.shape
    width = cols + 2
    out[: width + 1] = False
    for r in range(rows):
        base = (r + 1) * width + 1
        for c in range(cols):
            out[base + c] = not occ[r, c]
        out[base + cols] = False
        out[base + cols + 1] = False
    out[(rows + 1) * width : (rows + 2) * width] = False


@numba.njit(cache=True, nogil=True)
def same_cells(a: NDArray[np.bool_], b: NDArray[np.bool_]) -> bool:
    """Whether two flat bool arrays of one size hold the same values, compared 8 at a
    time, stopping within 4 kB of the first difference.

    Examples
    --------
    >>> a = np.zeros(13, dtype=bool)
    >>> b = a.copy()
    >>> b[12] = True
    >>> bool(same_cells(a, a.copy())), bool(same_cells(a, b))
    (True, False)
    """
    n = a.size
    words = n // 8
    wa = a[: words * 8].view(np.uint64)
    wb = b[: words * 8].view(np.uint64)
    chunks = words // 512
    for k in range(chunks + 1):
        diff = np.uint64(0)
        lo = 512 * k
        if k < chunks:
            for i in range(512):  # a fixed count, so that the loop is vectorised
                diff |= wa[lo + i] ^ wb[lo + i]
        else:
            for i in range(lo, words):
                diff |= wa[i] ^ wb[i]
        if diff != 0:
            return False
    for i in range(words * 8, n):
        if a[i] != b[i]:
            return False
    return True
