"""The controllers, one registry: each a factory ``(robot, dt, overrides) -> Controller``.

A new controller is one module and one line here; the contract test runs it with the rest.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..core_robot import ParameterError
from ..robot import RobotModel
from .apf import make_apf
from .base import Controller, Factory, GoalChecker, ProgressChecker
from .dwa import make_dwa
from .iapf import make_iapf
from .rpp import make_rpp

__all__ = ["CONTROLLERS", "make_controller", "Controller", "GoalChecker", "ProgressChecker"]

CONTROLLERS: dict[str, Factory] = {
    "iapf": make_iapf,
    "apf": make_apf,
    "dwa": make_dwa,
    "rpp": make_rpp,
}


def make_controller(
    name: str, robot: RobotModel, dt: float, overrides: Mapping[str, Any] | None = None
) -> Controller:
    """A configured controller by name.

    Examples
    --------
    >>> make_controller("iapf", RobotModel(), 0.05).name
    'iapf'
    >>> make_controller("teb", RobotModel(), 0.05)
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: controller must be one of ('iapf', 'apf', 'dwa', 'rpp'), got 'teb'
    """
    if name not in CONTROLLERS:
        raise ParameterError(f"controller must be one of {tuple(CONTROLLERS)}, got {name!r}")
    return CONTROLLERS[name](robot, dt, overrides or {})
