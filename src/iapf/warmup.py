"""Compiling the kernels ahead of use, and saying so when a command has to wait for it.

Every loop of iapf is a numba kernel, compiled the first time it runs and cached on disk
(next to the package's sources), so only the first run of a fresh install pays for it.
:func:`compile_kernels` runs every kernel once on tiny problems, so that an install can do
that work up front (``iapf compile``; ``make venv`` runs it); :func:`compile_notice`
prints one line on stderr when a command has to compile for more than a second;
:func:`kernel_signatures` lists what this process has compiled or loaded.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TextIO

__all__ = ["compile_kernels", "compile_notice", "kernel_signatures", "NOTICE_AFTER"]

NOTICE_AFTER = 1.0
"""Seconds of compiling before :func:`compile_notice` says so."""


def compile_kernels() -> float:
    """Compile (or load from the cache) every kernel offline planning runs: every registered
    planner on a shape and a grid world, every registered search; returns the seconds taken.
    (``iapf compile`` adds the online controllers:
    :func:`iapf.online.drive.compile_controllers`.)

    Examples
    --------
    >>> compile_kernels() >= 0.0
    True
    """
    import numpy as np

    from .field.config import IAPFConfig
    from .field.simulate import motion
    from .field.walk import force_at
    from .planners import PLANNERS, plan
    from .scenario import Scenario
    from .scenarios.builtin import builtin
    from .search.components import free_regions
    from .search.registry import SEARCHES
    from .world.grid import OccupancyGrid
    from .world.gridworld import GridWorld

    t0 = time.perf_counter()
    occ = np.zeros((24, 24), dtype=bool)
    occ[4:20, 11:13] = True
    grid_world = GridWorld(OccupancyGrid(occ, 0.25))
    scenarios = [
        builtin("u-trap"),
        Scenario("grid", grid_world, (1.0, 3.0), (5.0, 3.0)),
    ]
    for sc in scenarios:
        for method in PLANNERS:
            plan(sc, method)
        for name in SEARCHES:  # every other search, as the iapf's global planner
            if name != IAPFConfig().global_planner:
                plan(sc, "iapf", global_planner=name, targets="on-trap")
    for search in SEARCHES.values():
        for heuristic in ("euclidean", "octile"):
            search(occ, (0, 0), (23, 23), heuristic=heuristic)
    free_regions(occ)  # a planner labels a grid's regions where a search found no path
    cfg = PLANNERS["iapf"].config_type()
    pts = np.array([[2.0, 2.0], [3.0, 3.0]])
    force_at(scenarios[0].world.arrays, motion(cfg, scenarios[0].robot), pts, 5.0, 5.0, 5.0, 5.0)
    return time.perf_counter() - t0


def kernel_signatures() -> dict[str, set[str]]:
    """Every iapf kernel this process has compiled or loaded from the cache, by module and
    name, with the argument types of each of its specialisations.

    A command whose run adds a specialisation after :func:`compile_kernels` and
    :func:`iapf.online.drive.compile_controllers` would compile on its first run even after
    ``iapf compile``.

    Examples
    --------
    >>> import numpy as np
    >>> from iapf.search.core import pad_free
    >>> pad_free(np.zeros((2, 2), dtype=bool), np.empty(16, dtype=bool))
    >>> sorted(kernel_signatures()["iapf.search.core.pad_free"])[0]
    "(Array(bool, 2, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True))"
    """
    import gc
    import weakref

    from numba.core.dispatcher import Dispatcher

    out: dict[str, set[str]] = {}
    for obj in gc.get_objects():
        if type(obj) in weakref.ProxyTypes:  # (a dead one cannot even be asked its type)
            continue
        if isinstance(obj, Dispatcher) and obj.py_func.__module__.startswith("iapf."):
            name = f"{obj.py_func.__module__}.{obj.py_func.__qualname__}"
            out.setdefault(name, set()).update(str(sig) for sig in obj.signatures)
    return out


@contextmanager
def compile_notice(stream: TextIO | None = None, after: float = NOTICE_AFTER) -> Iterator[None]:
    """Within this block, say once on ``stream`` (stderr) when numba has been compiling for
    ``after`` seconds: a first run would otherwise look like a hang.

    Examples
    --------
    >>> with compile_notice():
    ...     pass
    """
    from numba.core import event

    out = stream if stream is not None else sys.stderr
    said = threading.Event()
    state = {"depth": 0, "spent": 0.0, "since": 0.0}
    timer: list[threading.Timer] = []

    lock = threading.Lock()

    def say() -> None:
        with lock:
            if said.is_set():
                return
            said.set()
        print(
            "iapf: compiling the planner's kernels (first run only; "
            "'iapf compile' does it ahead) ...",
            file=out,
            flush=True,
        )

    class _Listener(event.Listener):
        # the seconds spent compiling add up over the command's compilations; the notice
        # comes once they pass `after`, while a compilation is still running
        def on_start(self, ev: event.Event) -> None:
            if state["depth"] == 0 and not said.is_set():
                state["since"] = time.perf_counter()
                timer[:] = [threading.Timer(max(after - state["spent"], 0.0), say)]
                timer[0].daemon = True
                timer[0].start()
            state["depth"] += 1

        def on_end(self, ev: event.Event) -> None:
            state["depth"] -= 1
            if state["depth"] == 0:
                state["spent"] += time.perf_counter() - state["since"]
                for t in timer:
                    t.cancel()

    listener = _Listener()
    event.register("numba:compile", listener)
    try:
        yield
    finally:
        event.unregister("numba:compile", listener)
        for t in timer:
            t.cancel()
