"""``apf``: the classic potential field (Khatib), the paper's baseline, with the same
targets, tracking and trap reports as ``iapf`` (:mod:`iapf.online.controllers.iapf`)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..robot import RobotModel
from .base import configure
from .iapf import FieldController, FieldParams

__all__ = ["make_apf"]


def make_apf(robot: RobotModel, dt: float, overrides: Mapping[str, Any]) -> FieldController:
    """The ``apf`` controller: attraction plus Khatib's repulsion of the sensed obstacles.

    Examples
    --------
    >>> make_apf(RobotModel(), 0.05, {}).improved
    False
    """
    return FieldController(
        robot, dt, configure(FieldParams(anticipation_horizon=0.0), overrides, "apf"), False
    )
