"""A radix heap: the monotone priority queue of the compiled grid searches.

A* with a consistent heuristic pops keys that never decrease, which is what a radix heap
needs (Ahuja, Mehlhorn, Orlin and Tarjan, 1990). Keys are the bit patterns of
non-negative float64 values (as int64), which order like the numbers. Bucket ``b`` is a
linked list of the entries whose key first differs from the last popped key ``last`` in
bit ``b - 1``; bucket 0 holds the keys equal to it, last in, first out. A push is O(1); a
pop that finds bucket 0 empty takes the lowest non-empty bucket (one instruction on a bit
mask of the non-empty ones), whose smallest key is kept up to date by the pushes, and
moves its entries to lower buckets in one walk.

Arrays, kept by the searches from one query to the next: ``ent`` holds two int64 per entry
(its key, then the next entry of its bucket, -1 at the end), side by side so that a walk
touches one cache line per entry; ``nodes`` the node of each entry; ``heads`` the first entry
of each bucket, then each bucket's smallest key. A popped entry's slot goes on a list of
spare slots that the next push takes first, so the arrays need room only for the entries
alive at once, and the slots in use stay few and warm in the cache.

The counters are a tuple in the caller's local variables (so they live in registers):
each function takes it and returns the new one. The functions are compiled without
reference counting (``_nrt=False``): in a loop, every call that passes arrays would
otherwise cost an atomic increment and decrement per array.
"""

from __future__ import annotations

import numba
import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic
from numpy.typing import NDArray

from ..nrtfree import inlined, refcount_free

__all__ = [
    "BUCKETS",
    "HeapState",
    "RadixArrays",
    "radix_full",
    "radix_key",
    "radix_new",
    "radix_pop",
    "radix_push",
    "radix_start",
]

BUCKETS = 65  # bucket 0 (equal to the last key) and one per bit of a 64-bit key

RadixArrays = tuple[NDArray[np.int64], NDArray[np.int32], NDArray[np.int64]]
HeapState = tuple[int, int, np.uint64, int]
"""``(used, spare, occupied, last)``: slots ever taken, the head of the list of freed slots
(-1: none), a bit per non-empty bucket, and the last popped key."""


@numba.njit(cache=True, nogil=True)
def radix_new(capacity: int) -> RadixArrays:
    """``(ent, nodes, heads)`` for at most ``capacity`` live entries."""
    return (
        np.empty(2 * capacity, dtype=np.int64),
        np.empty(capacity, dtype=np.int32),
        np.full(2 * BUCKETS, -1, dtype=np.int64),
    )


@intrinsic
def _float_bits(typingctx, x):
    """The bit pattern of the float64 ``x`` as an int64 (a register move)."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@inlined
def radix_key(value: float) -> int:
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


@inlined
def _bucket(key: int, last: int) -> int:
    return _bit_length(np.uint64(key ^ last))  # type: ignore[call-arg]


@intrinsic
def lowest_set_bit(typingctx, x):
    """Index of the lowest set bit of the uint64 ``x`` (64 for 0): count-trailing-zeros."""
    sig = types.int64(types.uint64)

    def codegen(context, builder, signature, args):
        return builder.cttz(args[0], ir.Constant(ir.IntType(1), 0))

    return sig, codegen


@refcount_free
def radix_push(
    ent: NDArray[np.int64],
    nodes: NDArray[np.int32],
    heads: NDArray[np.int64],
    state: HeapState,
    key: int,
    node: int,
) -> HeapState:
    """Add ``node`` with ``key``; returns the new state.

    The caller checks first that a slot is left (:func:`radix_full`). A key below the
    last popped one (float rounding can put a child's f one ulp below its parent's under a
    consistent heuristic) is raised to it.
    """
    used, spare, occupied, last = state
    if key < last:
        key = last
    b = _bucket(key, last)
    if spare >= 0:
        e = spare
        spare = ent[2 * e + 1]
    else:
        e = used
        used += 1
    ent[2 * e] = key
    ent[2 * e + 1] = heads[b]
    heads[b] = e
    nodes[e] = node
    bit = np.uint64(1) << np.uint64(b)
    if not (occupied & bit) or key < heads[BUCKETS + b]:
        heads[BUCKETS + b] = key
    return used, spare, occupied | bit, last


@refcount_free
def radix_pop(
    ent: NDArray[np.int64],
    nodes: NDArray[np.int32],
    heads: NDArray[np.int64],
    state: HeapState,
) -> tuple[int, HeapState]:
    """Remove an entry with the smallest key (the heap must not be empty).

    Returns the node and the new state, with the popped entry's slot on the spare list.
    """
    used, spare, occupied, last = state
    if heads[0] == -1:
        # the lowest non-empty bucket: every lower one is empty, so its entries move to
        # buckets that start empty, each bucket's smallest key known as they arrive
        i: int = lowest_set_bit(occupied)  # type: ignore[call-arg]
        last = heads[BUCKETS + i]
        e = heads[i]
        heads[i] = -1
        occupied &= ~(np.uint64(1) << np.uint64(i))
        while e != -1:
            follow = ent[2 * e + 1]
            key = ent[2 * e]
            b = _bucket(key, last)
            ent[2 * e + 1] = heads[b]
            heads[b] = e
            bit = np.uint64(1) << np.uint64(b)
            if not (occupied & bit) or key < heads[BUCKETS + b]:
                heads[BUCKETS + b] = key
            occupied |= bit
            e = follow
    e = heads[0]
    heads[0] = ent[2 * e + 1]
    if heads[0] == -1:
        occupied &= ~np.uint64(1)
    ent[2 * e + 1] = spare
    # an int64 (``nodes`` holds int32): the callers' node variables keep one type, and
    # each kernel they pass it to compiles once
    return np.int64(nodes[e]), (used, e, occupied, last)  # type: ignore[return-value]


@inlined
def radix_full(ent: NDArray[np.int64], state: HeapState) -> bool:
    """Whether a push would find no slot left."""
    return state[1] < 0 and 2 * state[0] == ent.size


@inlined
def radix_start(heads: NDArray[np.int64]) -> HeapState:
    """Empty the heap (its arrays are reused as they are); the state of an empty heap."""
    for b in range(BUCKETS):
        heads[b] = -1
    # int64s, not literals: a state of literals would compile radix_push and radix_pop
    # once more each
    return np.int64(0), np.int64(-1), np.uint64(0), np.int64(0)  # type: ignore[return-value]
