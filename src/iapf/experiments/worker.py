"""What runs on a worker: episodes in, flat records out. No state but per-process caches."""

from __future__ import annotations

import functools
import os
import select
import signal
import socket
import subprocess
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .design import Episode

__all__ = ["run_episodes", "run_episode", "error_record", "git_revision", "init_worker"]


@functools.cache
def git_revision() -> str:
    """The git commit of the iapf source this process runs, ``+dirty`` when the package's
    files have uncommitted changes; ``unknown`` when it is not a git checkout."""
    package = Path(__file__).resolve().parents[1]  # .../iapf
    try:
        rev = subprocess.run(
            ["git", "-C", str(package), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            [
                "git",
                "-C",
                str(package),
                "status",
                "--porcelain",
                "--untracked-files=no",
                "--",
                str(package),
            ],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return rev + ("+dirty" if dirty else "") if rev else "unknown"


@functools.cache
def _where() -> tuple[str, str, str]:
    from .. import __version__

    host = socket.gethostname()
    return __version__, host, f"{host}:{os.getpid()}"


def _base(ep: Episode) -> dict[str, Any]:
    version, host, worker = _where()
    row: dict[str, Any] = {
        "episode": ep.index,
        "suite": ep.problem.suite,
        "scenario": ep.problem.name,
        "method": ep.method,
        "params": ep.params_text,
        "seed": ep.seed,
        "version": version,
        "git_revision": git_revision(),
        "host": host,
        "worker": worker,
    }
    row.update({f"param.{k}": v for k, v in ep.params})
    return row


def error_record(ep: Episode, message: str, seconds: float = float("nan")) -> dict[str, Any]:
    """The record of an episode that did not run to an outcome (status ``error``)."""
    row = _base(ep)
    row.update(status="error", error=message, episode_time=seconds)
    return row


def _interrupted(exc: BaseException) -> bool:
    """Whether ``exc`` was caused by a KeyboardInterrupt (its cause or context chain)."""
    seen: set[int] = set()
    e: BaseException | None = exc
    while e is not None and id(e) not in seen:
        if isinstance(e, KeyboardInterrupt):
            return True
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return False


def run_episode(ep: Episode) -> dict[str, Any]:
    """Plan (or, for an online episode, drive) one episode; an exception becomes an
    ``error`` record naming it."""
    from ..errors import IapfError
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
        if _interrupted(exc):  # Ctrl-C inside compiled code comes back as a SystemError
            raise KeyboardInterrupt from None
        return error_record(ep, f"{type(exc).__name__}: {exc}", time.perf_counter() - t0)
    row = _base(ep)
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

    compile_kernels(online=False)


def run_episodes(episodes: Sequence[Episode]) -> list[dict[str, Any]]:
    """Records of ``episodes``, in order: the unit of work sent to a worker."""
    if any(not ep.drive for ep in episodes):
        warm_up()
    if any(ep.drive for ep in episodes):
        from . import driving

        for method in dict.fromkeys(ep.method for ep in episodes if ep.drive):
            driving.warm_up(method)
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
    threading.Thread(target=_end_with, args=(driver,), daemon=True, name="iapf-driver").start()
