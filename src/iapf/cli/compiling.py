"""``iapf compile``: every kernel the commands run, compiled into numba's cache ahead.

The work is a list of parts that each run real code on a tiny problem: the offline
planners and searches, then one short drive per controller and robot kind, with people and
without. Two processes share them out (numba compiles on one core): this one takes the
offline part while a second one takes the first drive, which compiles what every drive
needs (the laser, the simulator, the people, the tracker); only then are the other drives,
which load that common part from the cache and add their controller's kernels, shared out
to both (two first drives at once would compile the common part twice).
"""

from __future__ import annotations

import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor

__all__ = ["compile_parts", "compile_part", "compile_everything", "JOBS"]

JOBS = 2
"""Processes that compile at once (one on a machine with one core)."""


def compile_parts() -> list[str]:
    """The parts of ``iapf compile``: ``offline``, then one ``drive:CONTROLLER:KIND`` per
    registered controller and robot kind.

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


def _compile_all(parts: list[str]) -> None:
    for part in parts:
        compile_part(part)


def compile_everything(jobs: int | None = None) -> float:
    """Every part of :func:`compile_parts`, shared out to ``jobs`` processes (default
    :data:`JOBS`; one, or a machine with one core: all of them here); returns the seconds
    taken."""
    n = max(1, min(JOBS if jobs is None else jobs, os.cpu_count() or 1))
    offline, first, *rest = compile_parts()
    t0 = time.perf_counter()
    if n == 1:
        _compile_all([offline, first, *rest])
    else:
        # a new process (not a fork of this one, with its numba state), which runs its
        # parts in the order given
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=1, mp_context=ctx) as pool:
            common = pool.submit(_compile_all, [first])
            theirs = pool.submit(_compile_all, rest[1::2])
            compile_part(offline)
            common.result()
            _compile_all(rest[::2])
            theirs.result()
    return time.perf_counter() - t0
