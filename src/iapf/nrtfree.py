"""How the inner functions of the grid searches are compiled: without reference counting.

Numba counts the references of every array passed to a compiled function with an atomic
increment and decrement. A search calls its helpers (heap, node records, jump look-ups)
hundreds of thousands of times a query with arrays in their arguments, and those atomic
operations were a third of its time (measured with ``perf``). The helpers and the search
loops allocate nothing, so they need no reference counts: they are compiled with numba's
``_nrt=False``, which leaves them out. Functions that allocate (the trace of a path, the
distance fields) are compiled as usual.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import numba

__all__ = ["refcount_free", "inlined"]

F = TypeVar("F", bound=Callable[..., Any])


def refcount_free(fn: F) -> F:
    """``numba.njit(cache=True, nogil=True)`` without reference counting (see the module)."""
    return numba.njit(cache=True, nogil=True, _nrt=False)(fn)  # type: ignore[call-overload]


def inlined(fn: F) -> F:
    """A small helper of the kernels, compiled into each kernel that calls it.

    numba compiles every function apart, at a fixed cost of about 0.1 to 0.3 s each
    before any of its own work; a kernel that calls ten one-line helpers pays that ten
    times on the first run of a fresh install. Inlined, a helper is compiled as part of
    its callers (as LLVM would inline it anyway), with their reference counting or
    without it. Measured: ten one-line helpers and their caller compile in 0.47 s
    instead of 1.7 s.
    """
    return numba.njit(cache=True, nogil=True, inline="always")(fn)  # type: ignore[return-value]
