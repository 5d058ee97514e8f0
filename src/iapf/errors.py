"""The package's own exceptions.

Expected planning outcomes (collision, trap, no path) are statuses, not exceptions.
Misuse and malformed input raise :class:`IapfError` or one of its subclasses, all of
which are :class:`ValueError` so that generic callers can catch them too.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = [
    "IapfError",
    "ParameterError",
    "ArgumentTypeError",
    "ScenarioError",
    "MapError",
    "PluginError",
    "IapfWarning",
    "did_you_mean",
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
