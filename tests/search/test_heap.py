"""The radix heap pops keys in order, whatever order they were pushed in, and reuses slots."""

from __future__ import annotations

import numba
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.search.heap import radix_key, radix_new, radix_pop, radix_push, radix_start


@numba.njit
def _drain(values: np.ndarray, interleave: int) -> tuple[np.ndarray, int]:
    """Push ``values`` (non-decreasing above the last pop, as A* does) and pop them all.

    Returns the popped values and the number of slots ever used.
    """
    ent, nodes, heads = radix_new(len(values) + 1)
    state = radix_start(heads)
    live = 0
    out = np.empty(len(values))
    n = 0
    floor = 0.0
    for i in range(len(values)):
        state = radix_push(ent, nodes, heads, state, radix_key(floor + values[i]), i)
        live += 1
        if interleave > 0 and i % interleave == 0:
            node, state = radix_pop(ent, nodes, heads, state)
            live -= 1
            out[n] = floor + values[node]
            floor = out[n]  # later keys never go below a popped one
            n += 1
    while live > 0:
        node, state = radix_pop(ent, nodes, heads, state)
        live -= 1
        out[n] = values[node]
        n += 1
    return out[:n], state[0]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(0.0, 1e6), min_size=1, max_size=300))
def test_pops_in_sorted_order(values) -> None:
    v = np.array(values)
    out, used = _drain(v, 0)
    assert np.array_equal(out, np.sort(v))
    assert used == len(v)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(0.0, 50.0), min_size=2, max_size=200), st.integers(1, 5))
def test_interleaved_pops_never_decrease(values, every) -> None:
    out, _ = _drain(np.array(values), every)
    popped = out[: (len(values) - 1) // every + 1]
    assert np.all(np.diff(popped) >= 0.0)
    assert len(out) == len(values)


def test_popped_slots_are_reused() -> None:
    # one pop after every push: never more than one entry alive, so one slot serves all
    out, used = _drain(np.arange(50.0), 1)
    assert used == 1
    assert out.tolist() == [sum(range(i + 1)) for i in range(50)]


def test_equal_keys_pop_last_in_first_out() -> None:
    # the bucket of keys equal to the last popped one is a stack: the tie-breaking rule
    # that lets an octile search run straight along a plateau of equal f
    @numba.njit
    def order() -> np.ndarray:
        ent, nodes, heads = radix_new(8)
        state = radix_start(heads)
        for node in range(4):
            state = radix_push(ent, nodes, heads, state, radix_key(0.0), node)
        out = np.empty(4, dtype=np.int64)
        for i in range(4):
            out[i], state = radix_pop(ent, nodes, heads, state)
        return out

    assert order().tolist() == [3, 2, 1, 0]
