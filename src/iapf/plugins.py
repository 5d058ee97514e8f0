"""Registries that other packages fill: planners, searches and controllers by name.

Each registry is a read-only mapping (:class:`Registry`) that its own module fills with the
built-in entries and a registration function (``register_planner``, ``register_search``,
``register_controller``). Another package adds its own through an entry-point group, as
pytest's ``pytest11`` and Nav2's pluginlib do::

    [project.entry-points."iapf.controllers"]
    mppi = "iapf_mppi:register"

An entry point names either a function of no arguments that registers (it calls
``register_controller``, say), or an entry itself (a :class:`~iapf.planners.Planner`, a
:class:`~iapf.online.controllers.ControllerPlugin`), which is registered as it is. A group
is loaded once, the first time its registry is read (so ``import iapf`` stays light); a
plugin that fails to load or to register raises :class:`~iapf.errors.PluginError` naming
it, every time the registry is read, until it is fixed or uninstalled.

Examples
--------
>>> r = Registry("iapf.examples", "example")
>>> r.add("one", 1)
>>> dict(r), "one" in r, r["one"]
({'one': 1}, True, 1)
>>> r["two"]
Traceback (most recent call last):
...
KeyError: 'two'
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from importlib import metadata
from typing import Any, Generic, TypeVar

from .errors import ParameterError, PluginError

__all__ = ["GROUPS", "Registry", "entry_points"]

T = TypeVar("T")

GROUPS = ("iapf.planners", "iapf.searches", "iapf.controllers")
"""The entry-point groups that iapf reads."""


def entry_points(group: str) -> tuple[metadata.EntryPoint, ...]:
    """The installed entry points of ``group``, sorted by name (one order on every machine).

    Examples
    --------
    >>> entry_points("iapf.no-such-group")
    ()
    """
    found = {(ep.name, ep.value): ep for ep in metadata.entry_points(group=group)}
    return tuple(found[k] for k in sorted(found))


class Registry(Mapping[str, T], Generic[T]):
    """Entries by name, in the order they were registered; read-only to everyone but its
    module (:meth:`add`, :meth:`remove`). The first read loads the entry-point ``group``.

    ``accepts`` tells an entry that an entry point may name directly, and ``register`` is
    the registration function that takes one (both are set by the registry's module).
    """

    def __init__(self, group: str, kind: str) -> None:
        self.group, self.kind = group, kind
        self._items: dict[str, T] = {}
        self._loaded = False
        self._error: PluginError | None = None
        self.accepts: Callable[[object], bool] = lambda obj: False
        self.register: Callable[[Any], object] = lambda obj: None

    # --- the module's side -------------------------------------------------------------

    def add(self, name: str, entry: T) -> None:
        """Register ``entry`` as ``name`` (an identifier, not taken by another entry)."""
        if not isinstance(name, str) or not name.isidentifier():
            raise ParameterError(f"{self.kind} name must be an identifier, got {name!r}")
        known = self._items.get(name)
        if known is not None and known is not entry and known != entry:
            raise ParameterError(f"{self.kind} {name!r} is already registered")
        self._items[name] = entry

    def remove(self, name: str) -> None:
        """Forget ``name`` (for tests that register one of their own)."""
        self._items.pop(name, None)

    def peek(self, name: str) -> T | None:
        """The entry ``name`` without loading the plugins (None when there is none)."""
        return self._items.get(name)

    # --- everyone's side ---------------------------------------------------------------

    def load(self) -> None:
        """Load the entry-point group now, once (reading the registry does it)."""
        if self._error is not None:
            raise self._error
        if self._loaded:
            return
        self._loaded = True  # a plugin that reads the registry while it registers
        for ep in entry_points(self.group):
            try:
                obj = ep.load()
                if self.accepts(obj):
                    self.register(obj)
                elif callable(obj):
                    obj()
                else:
                    raise TypeError(
                        f"it names a {type(obj).__name__}, not a function that registers "
                        f"nor a {self.kind}"
                    )
            except Exception as exc:
                self._error = PluginError(
                    f"the {self.kind} plugin {ep.name!r} ({ep.value}, entry-point group "
                    f"{self.group}) failed to load: {type(exc).__name__}: {exc}"
                )
                raise self._error from None

    def __getitem__(self, name: str) -> T:
        self.load()
        return self._items[name]

    def __iter__(self) -> Iterator[str]:
        self.load()
        return iter(tuple(self._items))

    def __len__(self) -> int:
        self.load()
        return len(self._items)

    def __contains__(self, name: object) -> bool:
        self.load()
        return name in self._items

    def __repr__(self) -> str:
        return f"Registry({self.group!r}, {list(self._items)})"
