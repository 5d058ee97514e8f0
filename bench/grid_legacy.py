"""The A* of revision 58a928e, kept only to measure why it slowed down in a busy process.

A faithful copy, trimmed to the octile/Euclidean A* (no input checks, no statuses): per
query it pads the grid (``np.pad``), calloc's ``g`` and ``closed`` (``np.zeros``),
allocates ``parent``, and inside the kernel a radix heap of ``2 * cells + 64`` entries of
24 bytes (``np.empty``) -- about 62 bytes a cell, 65 MB on a 1024² grid, per query.
``bench/grid_allocator.py`` runs it beside the same kernel on arrays allocated once
(:func:`legacy_astar_kept`) and today's :func:`iapf.astar`.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic
from numpy.typing import NDArray

__all__ = ["BYTES_PER_CELL", "KeptBuffers", "legacy_astar", "legacy_astar_kept"]

BYTES_PER_CELL = 1 + 1 + 8 + 4 + 3 * 2 * 8  # padded mask, closed, g, parent, heap entries


@numba.njit(cache=True)
def _radix_new(capacity: int):
    return (
        np.empty(capacity, dtype=np.uint64),
        np.empty(capacity, dtype=np.int64),
        np.empty(capacity, dtype=np.int64),
        np.full(65, -1, dtype=np.int64),
    )


@numba.njit(cache=True)
def _radix_key(scratch: NDArray[np.float64], value: float) -> np.uint64:
    scratch[0] = value
    return scratch.view(np.uint64)[0]


@intrinsic
def _bit_length(typingctx, x):
    sig = types.int64(types.uint64)

    def codegen(context, builder, signature, args):
        zeros = builder.ctlz(args[0], ir.Constant(ir.IntType(1), 0))
        return builder.sub(ir.Constant(ir.IntType(64), 64), zeros)

    return sig, codegen


@numba.njit(cache=True)
def _push(keys, nodes, nxt, heads, used, last, key, node) -> int:
    if key < last:
        key = last
    b = _bit_length(key ^ last)
    keys[used] = key
    nodes[used] = node
    nxt[used] = heads[b]
    heads[b] = used
    return used + 1


@numba.njit(cache=True)
def _pop(keys, nodes, nxt, heads, last):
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
            b = _bit_length(keys[e] ^ last)
            nxt[e] = heads[b]
            heads[b] = e
            e = follow
    e = heads[0]
    heads[0] = nxt[e]
    return nodes[e], last


@numba.njit(cache=True)
def _h(node: int, goal: int, cols: int, octile: bool) -> float:
    r = node // cols
    dr = abs(r - goal // cols)
    dc = abs(node - r * cols - goal % cols)
    if octile:
        return max(dr, dc) + 0.41421356237309515 * min(dr, dc)
    return math.sqrt(dr * dr + dc * dc)


@numba.njit(cache=True)
def _search(free, cols, start, goal, octile, closed, g, parent, capacity) -> int:
    """The old kernel as it was: its heap allocated inside, per query."""
    keys, nodes, nxt, heads = _radix_new(capacity)
    return _core(free, cols, start, goal, octile, closed, g, parent, keys, nodes, nxt, heads)


@numba.njit(cache=True)
def _core(free, cols, start, goal, octile, closed, g, parent, keys, nodes, nxt, heads) -> int:
    capacity = keys.size
    heads[:] = -1
    offsets = np.array([-cols, cols, -1, 1, -cols - 1, -cols + 1, cols - 1, cols + 1])
    scratch = np.zeros(1)
    last = np.uint64(0)
    g[start] = 0.0
    parent[start] = -1
    key = _radix_key(scratch, _h(start, goal, cols, octile))
    used = _push(keys, nodes, nxt, heads, 0, last, key, start)
    live = 1
    expanded = 0
    while live > 0:
        node, last = _pop(keys, nodes, nxt, heads, last)
        live -= 1
        if closed[node]:
            continue
        closed[node] = True
        expanded += 1
        if node == goal:
            break
        gn = g[node]
        for k in range(8):
            nb = node + offsets[k]
            if not free[nb] or closed[nb]:
                continue
            if k >= 4:
                side = offsets[2 + (k & 1)]
                if not (free[node + side] and free[nb - side]):
                    continue
                cand = gn + 1.4142135623730951
            else:
                cand = gn + 1.0
            old = g[nb]
            if old == 0.0 or cand < old:
                if used == capacity:
                    return -1
                g[nb] = cand
                parent[nb] = node
                key = _radix_key(scratch, cand + _h(nb, goal, cols, octile))
                used = _push(keys, nodes, nxt, heads, used, last, key, nb)
                live += 1
    return expanded


def legacy_astar(occ: NDArray[np.bool_], start, goal, *, heuristic: str = "octile") -> int:
    """The expansions of the old A*, with the old per-query allocations (-1: no room)."""
    free = np.pad(~occ, 1, constant_values=False).ravel()
    cols = occ.shape[1] + 2
    n = free.size
    closed = np.zeros(n, dtype=np.bool_)
    g = np.zeros(n)
    parent = np.empty(n, dtype=np.int32)
    s = (start[0] + 1) * cols + start[1] + 1
    t = (goal[0] + 1) * cols + goal[1] + 1
    return int(_search(free, cols, s, t, heuristic == "octile", closed, g, parent, 2 * n + 64))


class KeptBuffers:
    """The old A*'s arrays allocated once, for :func:`legacy_astar_kept`."""

    def __init__(self, occ: NDArray[np.bool_]) -> None:
        n = (occ.shape[0] + 2) * (occ.shape[1] + 2)
        self.free = np.zeros(n, dtype=np.bool_)
        self.closed = np.zeros(n, dtype=np.bool_)
        self.g = np.zeros(n)
        self.parent = np.empty(n, dtype=np.int32)
        self.heap = _radix_new(2 * n + 64)


def legacy_astar_kept(occ, start, goal, buffers: KeptBuffers, *, heuristic: str = "octile") -> int:
    """The same old kernel on arrays allocated once: cleared with memset, nothing allocated.

    The difference to :func:`legacy_astar` is what the per-query allocations cost.
    """
    b = buffers
    cols = occ.shape[1] + 2
    b.free.reshape(-1, cols)[1:-1, 1:-1] = ~occ
    b.closed[:] = False
    b.g[:] = 0.0
    s = (start[0] + 1) * cols + start[1] + 1
    t = (goal[0] + 1) * cols + goal[1] + 1
    octile = heuristic == "octile"
    return int(_core(b.free, cols, s, t, octile, b.closed, b.g, b.parent, *b.heap))
