"""Compiled pieces that every grid search shares: node records, costs, keys, the trace.

**Node records.** ``rec`` holds two int64 per cell of the padded flat grid: ``rec[2n]`` is
node ``n``'s cost g (as bits, below), ``rec[2n + 1]`` its mark in the high 32 bits and its
parent in the low 32. The mark is the search's generation ``gen`` while the node is open and
``gen + 1`` once it is closed; a smaller mark, left by an earlier search, means "not
reached", so nothing is cleared between searches. Keeping g, mark and parent side by side
costs one cache line per node visited, not three.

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

from .heap import radix_key

__all__ = ["float_of", "g_step", "g_less", "f_key", "trace", "pad_free"]

SQRT2 = math.sqrt(2.0)
LOW = np.int64(0xFFFFFFFF)
MARK = np.int64(1) << 32  # one generation, in a record's second word
MAX_GENERATION = 2**31 - 4  # marks stay positive int64 halves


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


@numba.njit(cache=True, nogil=True)
def pair_value(pair: int) -> float:
    """``a + sqrt(2) b`` of a count pair packed as ``a << 32 | b``."""
    return (pair >> 32) + SQRT2 * (pair & LOW)


@numba.njit(cache=True, nogil=True)
def g_step(g: int, steps: int, diagonal: bool, octile: bool) -> int:
    """The cost ``g`` (bits) plus ``steps`` straight or diagonal moves."""
    if octile:
        return g + (steps if diagonal else steps << 32)
    step = steps * 1.4142135623730951 if diagonal else float(steps)
    return bits_of(float_of(g) + step)  # type: ignore[call-arg]


@numba.njit(cache=True, nogil=True)
def g_less(a: int, b: int, octile: bool) -> bool:
    """Whether cost ``a`` is below cost ``b`` (both bits)."""
    if octile:
        return pair_value(a) < pair_value(b)
    return float_of(a) < float_of(b)  # type: ignore[call-arg]


@numba.njit(cache=True, nogil=True)
def f_key(g: int, dr: int, dc: int, octile: bool) -> np.uint64:
    """The heap key of ``g + h`` for a node ``dr`` rows and ``dc`` columns from the goal."""
    if octile:
        lo = min(dr, dc)
        return radix_key(pair_value(g + ((max(dr, dc) - lo) << 32) + lo))
    return radix_key(float_of(g) + math.sqrt(dr * dr + dc * dc))  # type: ignore[call-arg]


@numba.njit(cache=True, nogil=True)
def trace(rec: NDArray[np.int64], start: int, goal: int, cols: int) -> tuple:
    """Cells (row, col) of the unpadded grid from ``start`` to ``goal``, and their cost.

    Each node's parent lies on a straight line or a diagonal from it (a neighbour, or a
    jump point further away); every cell in between is filled in. The cost is counted from
    the moves, ``straight + sqrt(2) * diagonal``, exactly as :func:`iapf.path_cost` does.
    """
    length = 1
    straight = 0
    diagonal = 0
    node = goal
    while node != start:
        p = rec[2 * node + 1] & LOW
        dr = abs(node // cols - p // cols)
        dc = abs(node % cols - p % cols)
        if dr != 0 and dc != 0:
            diagonal += dr
        else:
            straight += dr + dc
        length += max(dr, dc)
        node = p
    cells = np.empty((length, 2), dtype=np.int64)
    i = length - 1
    r, c = goal // cols, goal % cols
    cells[i, 0] = r - 1
    cells[i, 1] = c - 1
    node = goal
    while node != start:
        p = rec[2 * node + 1] & LOW
        pr, pc = p // cols, p % cols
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
