"""What runs on a worker: episodes in, flat records out. No state but per-process caches."""

from __future__ import annotations

import functools
import os
import select
import signal
import threading
import time
import warnings
from collections.abc import Sequence
from typing import Any

from ..errors import IapfWarning, interruption
from .design import Episode
from .rows import base_record, error_record, git_revision

__all__ = ["run_episodes", "run_episode", "error_record", "git_revision", "init_worker"]


def run_episode(ep: Episode) -> dict[str, Any]:
    """Plan (or, for an online episode, drive) one episode; an exception becomes an
    ``error`` record naming it."""
    from ..errors import IapfError, interruption
    from ..planners import plan

    if ep.drive:
        from .driving import run_drive_episode

        return run_drive_episode(ep)

    t0 = time.perf_counter()
    try:
        sc = ep.scenario()
        res = plan(sc, ep.method, **ep.planner_params())
    except IapfError as exc:
        return error_record(ep, str(exc), time.perf_counter() - t0)
    except Exception as exc:  # a bug: record it and go on with the run
        stop = interruption(exc)  # Ctrl-C inside compiled code comes back as a SystemError
        if stop is not None:
            raise stop from None
        return error_record(ep, f"{type(exc).__name__}: {exc}", time.perf_counter() - t0)
    row = base_record(ep)
    m = res.metrics.as_dict()
    row.update({k: v for k, v in m.items() if k != "planning_time"})
    row.update(
        status=res.status.value,
        error=None,
        start_x=sc.start[0],
        start_y=sc.start[1],
        goal_x=sc.goal[0],
        goal_y=sc.goal[1],
        robot_radius=sc.robot.radius,
        planning_time=m["planning_time"],
        episode_time=time.perf_counter() - t0,
    )
    return row


@functools.cache
def warm_up() -> None:
    """Load every compiled kernel once per process, so that no episode's planning time
    includes compilation or cache loading (online episodes warm their controller apart)."""
    from ..warmup import compile_kernels

    compile_kernels()


def run_episodes(episodes: Sequence[Episode]) -> list[dict[str, Any]]:
    """Records of ``episodes``, in order: the unit of work sent to a worker."""
    if any(not ep.drive for ep in episodes):
        warm_up()
    if any(ep.drive for ep in episodes):
        from . import driving

        for method in dict.fromkeys(ep.method for ep in episodes if ep.drive):
            try:
                driving.warm_up(method)
            except Exception as exc:  # a controller that fails: its episodes record why
                stop = interruption(exc)
                if stop is not None:
                    raise stop from None
    return [run_episode(ep) for ep in episodes]


def _end_with(driver: int) -> None:
    """Exit as soon as process ``driver`` has ended (a thread of this worker)."""
    try:
        fd = os.pidfd_open(driver)
    except (AttributeError, OSError):  # no pidfd: poll
        while True:
            try:
                os.kill(driver, 0)
            except ProcessLookupError:
                os._exit(1)
            except PermissionError:
                pass
            time.sleep(1.0)
    select.select([fd], [], [])
    os._exit(1)


def init_worker(driver: int) -> None:
    """Set up a local worker process: Ctrl-C is the driver's to handle, and the worker
    ends with the driver ``driver`` (a pid) even when the driver is killed with SIGKILL.

    A worker of a fork server is the fork server's child, and it holds the pipes that would
    tell the fork server or itself that the driver is gone; so it watches the driver."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # a forked worker inherits the driver's SIGTERM handler; the pool ends its workers with
    # SIGTERM, which should end them, not raise in them
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    # the driver read every problem before the run and showed its warnings (keys of a map
    # file that are ignored, say): a worker would repeat them, once a worker
    warnings.simplefilter("ignore", IapfWarning)
    threading.Thread(target=_end_with, args=(driver,), daemon=True, name="iapf-driver").start()
