"""The controller registry: each controller a :class:`ControllerPlugin`, its factory
``(robot, dt, overrides) -> Controller`` with its label, colour and description.

A new controller is one module and one :func:`register_controller` call (or an entry point
of the group ``iapf.controllers`` in another package: :mod:`iapf.plugins`); then
:func:`iapf.drive`, ``iapf drive --controller``, ``iapf bench run --drive --methods``, the
summaries and the figures take it, and the contract test runs it with the rest.

Examples
--------
>>> list(CONTROLLERS)
['iapf', 'apf', 'dwa', 'rpp', 'orca']
>>> CONTROLLERS["dwa"].label
'DWA'
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..core_robot import ParameterError, Registry
from ..robot import RobotModel
from .apf import make_apf
from .base import CONTRACT, Controller, Factory, GoalChecker, ProgressChecker
from .dwa import make_dwa
from .iapf import make_iapf
from .orca import make_orca
from .rpp import make_rpp

__all__ = [
    "CONTROLLERS",
    "Controller",
    "ControllerPlugin",
    "GoalChecker",
    "ProgressChecker",
    "default_controllers",
    "make_controller",
    "register_controller",
    "unregister_controller",
]


@dataclass(frozen=True)
class ControllerPlugin:
    """A registered controller.

    Attributes
    ----------
    name : str
        Its name (``--controller``, ``--methods``, the records' ``method``): an identifier.
    factory : callable
        ``factory(robot, dt, overrides) -> Controller``: configured for a control period
        ``dt`` seconds, ``overrides`` its parameters by name (an unknown one is an error).
    label : str
        Its name in tables and figures (the name when empty).
    description : str
        One line for the documentation and ``--help``.
    color : str, optional
        Its colour in figures (None: one derived from the name, the same in every figure).
    by_default : bool
        One of the controllers ``iapf bench run --drive`` takes without ``--methods``.
    """

    name: str
    factory: Factory
    label: str = ""
    description: str = ""
    color: str | None = None
    by_default: bool = True

    def __post_init__(self) -> None:
        if not callable(self.factory):
            raise ParameterError(
                f"controller {self.name!r}: factory must be callable, got "
                f"{type(self.factory).__name__}"
            )
        if not self.label:
            object.__setattr__(self, "label", self.name)


_CONTROLLERS: Registry[ControllerPlugin] = Registry("iapf.controllers", "controller")
CONTROLLERS: Mapping[str, ControllerPlugin] = _CONTROLLERS
"""The registered controllers by name, in the order of registration (read-only: add one
with :func:`register_controller`, or from another package with an ``iapf.controllers``
entry point)."""


def register_controller(plugin: ControllerPlugin) -> ControllerPlugin:
    """Make ``plugin`` a controller of :func:`iapf.drive`, the command line and the
    experiments; returns it.

    Examples
    --------
    >>> register_controller(CONTROLLERS["rpp"]) is CONTROLLERS["rpp"]
    True
    >>> register_controller(ControllerPlugin("rpp", make_dwa))
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: controller 'rpp' is already registered
    """
    if not isinstance(plugin, ControllerPlugin):
        raise ParameterError(
            f"register_controller takes a ControllerPlugin, got {type(plugin).__name__}"
        )
    _CONTROLLERS.add(plugin.name, plugin)
    return plugin


def unregister_controller(name: str) -> None:
    """Remove the controller ``name`` (for tests that register one of their own)."""
    _CONTROLLERS.remove(name)


def default_controllers() -> tuple[str, ...]:
    """The controllers ``iapf bench run --drive`` takes without ``--methods``.

    Examples
    --------
    >>> default_controllers()
    ('iapf', 'apf', 'dwa', 'rpp')
    """
    return tuple(name for name, c in CONTROLLERS.items() if c.by_default)


_CONTROLLERS.accepts = lambda obj: isinstance(obj, ControllerPlugin)
_CONTROLLERS.register = register_controller

register_controller(
    ControllerPlugin(
        "iapf",
        make_iapf,
        "IAPF",
        "improved potential field towards targets along the plan",
        "#1f5fb4",
    )
)
register_controller(
    ControllerPlugin(
        "apf", make_apf, "APF", "classic potential field (Khatib), the same targets", "#d62728"
    )
)
register_controller(
    ControllerPlugin("dwa", make_dwa, "DWA", "dynamic window approach (Fox et al.)", "#ff7f00")
)
register_controller(
    ControllerPlugin("rpp", make_rpp, "RPP", "regulated pure pursuit (Macenski et al.)", "#33a02c")
)
register_controller(
    ControllerPlugin(
        "orca",
        make_orca,
        "ORCA",
        "the robot as an ORCA agent among the tracked people (van den Berg et al.; CrowdNav)",
        "#6a3d9a",
        by_default=False,
    )
)


def make_controller(
    name: str, robot: RobotModel, dt: float, overrides: Mapping[str, Any] | None = None
) -> Controller:
    """A configured controller by name.

    Examples
    --------
    >>> make_controller("iapf", RobotModel(), 0.05).name
    'iapf'
    >>> make_controller("teb", RobotModel(), 0.05)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: controller must be one of ('iapf', 'apf', ..., 'orca'), got 'teb'
    """
    if not isinstance(name, str) or name not in CONTROLLERS:
        raise ParameterError(f"controller must be one of {tuple(CONTROLLERS)}, got {name!r}")
    controller = CONTROLLERS[name].factory(robot, dt, overrides or {})
    if not isinstance(controller, Controller):
        missing = ", ".join(a for a in CONTRACT if not hasattr(controller, a))
        raise ParameterError(
            f"controller {name!r}: its factory made a {type(controller).__name__}, which "
            f"lacks {missing} of the Controller protocol"
        )
    return controller
