"""The package's own exceptions.

Expected planning outcomes (collision, trap, no path) are statuses, not exceptions.
Misuse and malformed input raise :class:`IapfError` or one of its subclasses, all of
which are :class:`ValueError` so that generic callers can catch them too.

A stop from outside (Ctrl-C, SIGTERM) is a :class:`KeyboardInterrupt`; one raised inside
compiled code comes back wrapped (numba's dispatcher turns it into a ``SystemError``
"returned a result with an exception set"), so :func:`interruption` looks for it along
the chain of causes, and every command exits with :func:`exit_status` (130 for Ctrl-C,
143 for SIGTERM).
"""

from __future__ import annotations

import difflib
import signal
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from typing import Any

__all__ = [
    "IapfError",
    "ParameterError",
    "ArgumentTypeError",
    "ScenarioError",
    "MapError",
    "PluginError",
    "IapfWarning",
    "did_you_mean",
    "Terminated",
    "interruption",
    "exit_status",
    "sigterm_interrupts",
]


class IapfError(ValueError):
    """Base class of every error raised by iapf for bad input.

    Examples
    --------
    >>> issubclass(IapfError, ValueError), issubclass(MapError, IapfError)
    (True, True)
    """


class ParameterError(IapfError):
    """A planner or robot parameter is out of range or of the wrong type.

    Examples
    --------
    >>> from iapf.field.config import Robot
    >>> Robot(step=-1.0)
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: step must be > 0, got -1.0
    """


class ArgumentTypeError(ParameterError, TypeError):
    """An argument of a public function or class is of the wrong type (``None`` for a
    scenario, an array for a grid, a string for a number); also a ``TypeError``."""


class ScenarioError(IapfError):
    """A scenario (file or object) is malformed: missing keys, bad shapes, bad points.

    Examples
    --------
    >>> from iapf.io.scenario_toml import scenario_from_dict
    >>> scenario_from_dict({"world": {"size": [10.0, 10.0]}})
    Traceback (most recent call last):
    ...
    iapf.errors.ScenarioError: <scenario>: missing the [task] table
    """


class MapError(IapfError):
    """A map file or occupancy grid is malformed.

    Examples
    --------
    >>> import numpy as np
    >>> from iapf.world.grid import OccupancyGrid
    >>> OccupancyGrid(np.zeros((2, 2), bool), resolution=0.0)
    Traceback (most recent call last):
    ...
    iapf.errors.MapError: resolution must be > 0, got 0.0
    """


class PluginError(IapfError):
    """A plugin (an entry point of another package) failed to load or to register."""


def did_you_mean(key: str, allowed: Iterable[str]) -> str:
    """A hint naming the closest allowed key, or an empty string.

    Examples
    --------
    >>> did_you_mean("etta", ["eta", "xi"])
    " (did you mean 'eta'?)"
    """
    hint = difflib.get_close_matches(key, list(allowed), n=1)
    return f" (did you mean {hint[0]!r}?)" if hint else ""


class IapfWarning(UserWarning):
    """Something iapf read and went on with, but that its user should know: keys of a file it
    ignores, say. The command line prints each one once as ``iapf: warning: ...``."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program is so that it unwinds as from Ctrl-C (every
    ``finally`` runs, no temporary file is left)."""

    signum = int(signal.SIGTERM)


def interruption(exc: BaseException) -> KeyboardInterrupt | None:
    """The Ctrl-C or SIGTERM along ``exc``'s chain of causes and contexts, if any.

    Examples
    --------
    >>> try:
    ...     try:
    ...         raise Terminated
    ...     except KeyboardInterrupt:
    ...         raise SystemError("returned a result with an exception set")
    ... except SystemError as exc:
    ...     stop = interruption(exc)
    >>> type(stop).__name__, exit_status(stop), interruption(ValueError("x"))
    ('Terminated', 143, None)
    """
    seen: set[int] = set()
    e: BaseException | None = exc
    while e is not None and id(e) not in seen:
        if isinstance(e, KeyboardInterrupt):
            return e
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return None


def exit_status(stop: KeyboardInterrupt) -> int:
    """The exit status after ``stop``: 128 + the signal, as a shell reports it (130 for
    Ctrl-C, 143 for SIGTERM)."""
    return 128 + int(getattr(stop, "signum", signal.SIGINT))


@contextmanager
def sigterm_interrupts() -> Iterator[None]:
    """Within this block SIGTERM raises :class:`Terminated` (outside the main thread,
    where no handler can be set, nothing changes).

    Examples
    --------
    >>> with sigterm_interrupts():
    ...     signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL
    True
    """

    def handler(signum: int, frame: Any) -> None:
        raise Terminated

    try:
        old = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)
