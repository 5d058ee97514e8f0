"""The global searches by name: where the planners and the command line find them.

A search is a function ``(occupied, start, goal, *, heuristic) -> GridPath`` over a boolean
``(rows, cols)`` grid and two ``(row, col)`` cells, with ``heuristic`` one of
``"euclidean"`` and ``"octile"``. Adding one is one function and one call of
:func:`register_search` (or an entry point of the group ``iapf.searches`` in another
package: :mod:`iapf.plugins`); ``global_planner = "<name>"`` (config files, ``--set``),
``iapf scen --search <name>`` and the online planner (``planning.planner``) then run it,
and the contract test runs it against A*.

Examples
--------
>>> sorted(SEARCHES)
['astar', 'jps']
>>> get_search("jps").__name__
'jps'
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from ..errors import ParameterError
from ..plugins import Registry
from .astar import astar
from .common import GridPath
from .jps import jps

__all__ = ["SEARCHES", "Search", "get_search", "register_search", "unregister_search"]

Search = Callable[..., GridPath]
"""``(occupied, start, goal, *, heuristic="euclidean") -> GridPath``."""

_SEARCHES: Registry[Search] = Registry("iapf.searches", "search")
SEARCHES: Mapping[str, Search] = _SEARCHES
"""The registered searches by name (read-only: add one with :func:`register_search`, or
from another package with an ``iapf.searches`` entry point naming a function that calls
it)."""


def register_search(name: str, search: Search) -> Search:
    """Make ``search`` available as ``global_planner = name``; returns ``search``.

    Examples
    --------
    >>> register_search("astar", astar) is astar
    True
    >>> register_search("astar", jps)
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: search 'astar' is already registered
    """
    if not callable(search):
        raise ParameterError(f"register_search takes a function, got {type(search).__name__}")
    _SEARCHES.add(name, search)
    return search


def unregister_search(name: str) -> None:
    """Remove the search ``name`` (for tests that register one of their own)."""
    _SEARCHES.remove(name)


def get_search(name: Any) -> Search:
    """The search registered as ``name``.

    Examples
    --------
    >>> get_search("bfs")
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: global_planner must be one of ('astar', 'jps'), got 'bfs'
    """
    try:
        return _SEARCHES[name]
    except (KeyError, TypeError):
        raise ParameterError(
            f"global_planner must be one of {tuple(_SEARCHES)}, got {name!r}"
        ) from None


register_search("astar", astar)
register_search("jps", jps)
