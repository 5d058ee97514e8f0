"""``iapf compile``: every kernel the commands run, compiled into numba's cache ahead.

The work is a list of parts that each run real code on a tiny problem (the offline
planners and searches, then one short drive per controller and robot kind, with people and
without), shared out to up to two processes: numba compiles on one core, and a kernel that
one process has cached already is loaded by the other instead of compiled again.
"""

from __future__ import annotations

import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor

__all__ = ["compile_parts", "compile_part", "compile_everything", "JOBS"]

JOBS = 2
"""Processes that compile at once (fewer on a machine with fewer cores)."""


def compile_parts() -> list[str]:
    """The parts of ``iapf compile``, the longest first: ``offline``, then one
    ``drive:CONTROLLER:KIND`` per registered controller and robot kind.

    >>> compile_parts()[:2]
    ['offline', 'drive:iapf:unicycle']
    """
    from ..online.controllers import CONTROLLERS
    from ..online.robot import KINDS

    return ["offline", *(f"drive:{c}:{k}" for k in KINDS for c in CONTROLLERS)]


def compile_part(part: str) -> float:
    """Compile (or load from the cache) the kernels of one part of :func:`compile_parts`;
    returns the seconds taken.

    >>> compile_part("drive:iapf:unicycle") >= 0.0
    True
    """
    from ..online.drive import compile_controllers
    from ..warmup import compile_kernels

    t0 = time.perf_counter()
    if part == "offline":
        compile_kernels()
    else:
        _, controller, kind = part.split(":")
        compile_controllers([controller], [kind])
    return time.perf_counter() - t0


def compile_everything(jobs: int | None = None) -> float:
    """Every part of :func:`compile_parts` in ``jobs`` processes (default :data:`JOBS`,
    at most the machine's cores; 1 runs them here); returns the seconds taken."""
    cores = os.cpu_count() or 1
    n = max(1, min(JOBS if jobs is None else jobs, cores))
    parts = compile_parts()
    t0 = time.perf_counter()
    if n == 1:
        for part in parts:
            compile_part(part)
    else:
        # new processes (not forks of this one, with its numba state); each takes the next
        # part when it is done with one
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=n, mp_context=ctx) as pool:
            for _ in pool.map(compile_part, parts, chunksize=1):
                pass
    return time.perf_counter() - t0
