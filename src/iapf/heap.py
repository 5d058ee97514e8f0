"""A radix heap: the monotone priority queue of the compiled grid searches.

A* with a consistent heuristic pops keys that never decrease, which is what a radix heap
needs (Ahuja, Mehlhorn, Orlin and Tarjan, 1990). Keys are the bit patterns of
non-negative float64 values, which order like the numbers. Entries live in preallocated
arrays (``keys``, ``nodes``, ``nxt``); bucket ``b`` is a linked list (``heads[b]``) of the
entries whose key first differs from the last popped key ``last`` in bit ``b - 1``, and
bucket 0 holds the keys equal to it. A push is O(1); a pop empties the lowest non-empty
bucket into lower ones. The counters stay in the caller's local variables (so they live
in registers): each function takes them and returns their new values.
"""

from __future__ import annotations

import numba
import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic
from numpy.typing import NDArray

__all__ = ["RadixArrays", "radix_new", "radix_key", "radix_push", "radix_pop"]

RadixArrays = tuple[NDArray[np.uint64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]


@numba.njit(cache=True)
def radix_new(capacity: int) -> RadixArrays:
    """Empty ``(keys, nodes, nxt, heads)`` for at most ``capacity`` pushes."""
    return (
        np.empty(capacity, dtype=np.uint64),
        np.empty(capacity, dtype=np.int64),
        np.empty(capacity, dtype=np.int64),
        np.full(65, -1, dtype=np.int64),
    )


@numba.njit(cache=True)
def radix_key(scratch: NDArray[np.float64], value: float) -> np.uint64:
    """The bits of a non-negative float, through a one-element buffer (no allocation)."""
    scratch[0] = value
    return scratch.view(np.uint64)[0]


@intrinsic
def _bit_length(typingctx, x):
    """Bits needed for the uint64 ``x`` (0 for 0): LLVM's count-leading-zeros, one instruction."""
    sig = types.int64(types.uint64)

    def codegen(context, builder, signature, args):
        zeros = builder.ctlz(args[0], ir.Constant(ir.IntType(1), 0))
        return builder.sub(ir.Constant(ir.IntType(64), 64), zeros)

    return sig, codegen


@numba.njit(cache=True)
def _bucket(key: np.uint64, last: np.uint64) -> int:
    return _bit_length(key ^ last)  # type: ignore[call-arg]


@numba.njit(cache=True)
def radix_push(
    keys: NDArray[np.uint64],
    nodes: NDArray[np.int64],
    nxt: NDArray[np.int64],
    heads: NDArray[np.int64],
    used: int,
    last: np.uint64,
    key: np.uint64,
    node: int,
) -> int:
    """Add ``node`` with ``key``; returns the new count of used entries.

    The caller checks ``used < len(keys)`` first. A key below ``last`` (float rounding
    can put a child's f one ulp below its parent's under a consistent heuristic) is
    raised to it.
    """
    if key < last:
        key = last
    b = _bucket(key, last)
    keys[used] = key
    nodes[used] = node
    nxt[used] = heads[b]
    heads[b] = used
    return used + 1


@numba.njit(cache=True)
def radix_pop(
    keys: NDArray[np.uint64],
    nodes: NDArray[np.int64],
    nxt: NDArray[np.int64],
    heads: NDArray[np.int64],
    last: np.uint64,
) -> tuple[int, np.uint64]:
    """Remove an entry with the smallest key (the heap must not be empty).

    Returns ``(node, last)`` with the new last popped key.
    """
    if heads[0] == -1:
        i = 1
        while heads[i] == -1:
            i += 1
        e = heads[i]
        low = keys[e]
        while e != -1:
            if keys[e] < low:
                low = keys[e]
            e = nxt[e]
        last = low
        e = heads[i]
        heads[i] = -1
        while e != -1:
            follow = nxt[e]
            b = _bucket(keys[e], last)
            nxt[e] = heads[b]
            heads[b] = e
            e = follow
    e = heads[0]
    heads[0] = nxt[e]
    return nodes[e], last
