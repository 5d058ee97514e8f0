"""A Dask worker plugin for the tests: episode (wall, iapf) kills the worker process that
runs it, every time (shipped to the workers by value, see test_runner.py)."""

from __future__ import annotations

import os

from distributed.diagnostics.plugin import WorkerPlugin


class Deadly(WorkerPlugin):
    def setup(self, worker: object) -> None:
        from iapf.experiments import worker as work

        real = work.run_episode

        def deadly(ep):
            if ep.problem.name == "wall" and ep.method == "iapf":
                os._exit(3)
            return real(ep)

        work.run_episode = deadly
