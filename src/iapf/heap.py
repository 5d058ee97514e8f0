"""A radix heap: the monotone priority queue of the compiled grid searches.

A* with a consistent heuristic pops keys that never decrease, which is what a radix heap
needs (Ahuja, Mehlhorn, Orlin and Tarjan, 1990). Keys are the bit patterns of
non-negative float64 values, which order like the numbers. Entries live in preallocated
arrays (``keys``, ``nodes``, ``nxt``) that the searches keep from one query to the next;
bucket ``b`` is a linked list (``heads[b]``) of the entries whose key first differs from
the last popped key ``last`` in bit ``b - 1``, and bucket 0 holds the keys equal to it, last
in, first out. A push is O(1); a pop empties the lowest non-empty bucket into lower ones.
A popped entry's slot goes on a list of spare slots (``spare``) that the next push takes
first, so the arrays need room only for the entries alive at once, and the slots in use
stay few and warm in the cache. The counters stay in the caller's local variables (so
they live in registers): each function takes them and returns their new values.
"""

from __future__ import annotations

import numba
import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic
from numpy.typing import NDArray

__all__ = ["RadixArrays", "radix_new", "radix_key", "radix_push", "radix_pop", "BUCKETS"]

BUCKETS = 65  # bucket 0 (equal to the last key) and one per bit of a 64-bit key

RadixArrays = tuple[NDArray[np.uint64], NDArray[np.int32], NDArray[np.int32], NDArray[np.int32]]


@numba.njit(cache=True)
def radix_new(capacity: int) -> RadixArrays:
    """Empty ``(keys, nodes, nxt, heads)`` for at most ``capacity`` live entries."""
    return (
        np.empty(capacity, dtype=np.uint64),
        np.empty(capacity, dtype=np.int32),
        np.empty(capacity, dtype=np.int32),
        np.full(BUCKETS, -1, dtype=np.int32),
    )


@intrinsic
def _float_bits(typingctx, x):
    """The bit pattern of the float64 ``x`` as a uint64 (a register move)."""
    sig = types.uint64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@numba.njit(cache=True)
def radix_key(value: float) -> np.uint64:
    """The key of a non-negative float: its bits, which order as the numbers do."""
    return _float_bits(value)  # type: ignore[call-arg]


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
    nodes: NDArray[np.int32],
    nxt: NDArray[np.int32],
    heads: NDArray[np.int32],
    used: int,
    spare: int,
    last: np.uint64,
    key: np.uint64,
    node: int,
) -> tuple[int, int]:
    """Add ``node`` with ``key``; returns the new ``(used, spare)``.

    ``used`` counts the slots ever taken, ``spare`` heads the list of freed slots (-1:
    none). The caller checks first that a slot is left (``spare >= 0 or used <
    len(keys)``). A key below ``last`` (float rounding can put a child's f one ulp below
    its parent's under a consistent heuristic) is raised to it.
    """
    if key < last:
        key = last
    b = _bucket(key, last)
    if spare >= 0:
        e = spare
        spare = nxt[e]
    else:
        e = used
        used += 1
    keys[e] = key
    nodes[e] = node
    nxt[e] = heads[b]
    heads[b] = e
    return used, spare


@numba.njit(cache=True)
def radix_pop(
    keys: NDArray[np.uint64],
    nodes: NDArray[np.int32],
    nxt: NDArray[np.int32],
    heads: NDArray[np.int32],
    spare: int,
    last: np.uint64,
) -> tuple[int, np.uint64, int]:
    """Remove an entry with the smallest key (the heap must not be empty).

    Returns ``(node, last, spare)``: the node, the new last popped key, and the spare
    list with the popped entry's slot on it.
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
    nxt[e] = spare
    return nodes[e], last, e
