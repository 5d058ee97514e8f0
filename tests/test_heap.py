"""The radix heap pops keys in order, whatever order they were pushed in."""

from __future__ import annotations

import numba
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.heap import radix_key, radix_new, radix_pop, radix_push


@numba.njit
def _drain(values: np.ndarray, interleave: int) -> np.ndarray:
    """Push ``values`` (non-decreasing above the last pop, as A* does) and pop them all."""
    keys, nodes, nxt, heads = radix_new(len(values) + 1)
    scratch = np.zeros(1)
    last = np.uint64(0)
    used = 0
    live = 0
    out = np.empty(len(values))
    n = 0
    floor = 0.0
    for i in range(len(values)):
        used = radix_push(keys, nodes, nxt, heads, used, last,
                          radix_key(scratch, floor + values[i]), i)
        live += 1
        if interleave > 0 and i % interleave == 0:
            node, last = radix_pop(keys, nodes, nxt, heads, last)
            live -= 1
            out[n] = floor + values[node]
            floor = out[n]  # later keys never go below a popped one
            n += 1
    while live > 0:
        node, last = radix_pop(keys, nodes, nxt, heads, last)
        live -= 1
        out[n] = values[node]
        n += 1
    return out[:n]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(0.0, 1e6), min_size=1, max_size=300))
def test_pops_in_sorted_order(values) -> None:
    v = np.array(values)
    assert np.array_equal(_drain(v, 0), np.sort(v))


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(0.0, 50.0), min_size=2, max_size=200), st.integers(1, 5))
def test_interleaved_pops_never_decrease(values, every) -> None:
    out = _drain(np.array(values), every)
    popped = out[: (len(values) - 1) // every + 1]
    assert np.all(np.diff(popped) >= 0.0)
    assert len(out) == len(values)
