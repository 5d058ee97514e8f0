"""The columns every episode's record starts with, and the record of an episode that did
not run to an outcome: shared by offline episodes (:mod:`.worker`) and online ones
(:mod:`.driving`)."""

from __future__ import annotations

import functools
import os
import socket
import subprocess
from pathlib import Path
from typing import Any

from ..errors import interruption

__all__ = ["base_record", "error_record", "git_revision", "interrupted"]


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


def base_record(ep: Any) -> dict[str, Any]:
    """The columns every record of ``ep`` starts with: what ran, where, from which source.
    (``ep`` is an :class:`~iapf.experiments.design.Episode`, typed loosely: design imports
    the online episodes, which import this.)"""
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


def error_record(ep: Any, message: str, seconds: float = float("nan")) -> dict[str, Any]:
    """The record of an episode that did not run to an outcome (status ``error``).

    Examples
    --------
    >>> from iapf.experiments import Design
    >>> ep = Design(("builtin:wall",), methods=("iapf",)).episodes()[0]
    >>> row = error_record(ep, "boom", 0.5)
    >>> row["status"], row["error"], row["scenario"], row["method"]
    ('error', 'boom', 'wall', 'iapf')
    """
    row = base_record(ep)
    row.update(status="error", error=message, episode_time=seconds)
    return row


def interrupted(exc: BaseException) -> bool:
    """Whether ``exc`` was caused by Ctrl-C or SIGTERM (its cause or context chain).

    Examples
    --------
    >>> try:
    ...     try:
    ...         raise KeyboardInterrupt
    ...     except KeyboardInterrupt:
    ...         raise RuntimeError("worker lost")
    ... except RuntimeError as exc:
    ...     interrupted(exc), interrupted(ValueError("bad"))
    (True, False)
    """
    return interruption(exc) is not None
