"""Where an online scenario comes from, and which robot drives it.

One rule for every entry point (:func:`iapf.drive`, ``iapf drive``, ``iapf bench run
--drive``): the robot is the explicit override if there is one, else the scenario's own
robot (a TOML file's ``[robot]`` table, an offline :class:`~iapf.scenario.Scenario`'s
``robot.radius``, an online scenario's model), else the default :class:`RobotModel`
(radius 0.3 m). The start and the goal are checked once, against the robot that drives.
"""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

from .core_world import ParameterError, Scenario, ScenarioError, builtin, builtin_names
from .robot import RobotModel, RobotOverride, robot_with
from .scenarios import OnlineScenario, online_builtin, online_names

__all__ = ["resolve_scenario"]


def _offline_robot(sc: Scenario) -> RobotModel:
    """An offline scenario's robot as an online model: its radius, the default limits."""
    return RobotModel(radius=float(sc.robot.radius))


def resolve_scenario(scenario: object, robot: RobotOverride = None) -> OnlineScenario:
    """An online scenario from itself, a built-in online name, an offline scenario or a
    built-in offline name, or a TOML file (``[[pedestrians]]``, ``[online]``,
    ``[laser]``), driven by ``robot`` (see the module docstring).

    Examples
    --------
    >>> resolve_scenario("u-trap").robot.radius, resolve_scenario("u-trap", {"radius": 0.2}).name
    (0.0, 'u-trap')
    >>> resolve_scenario(42)
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: scenario must be an OnlineScenario, a Scenario, a built-in name or a TOML file, got int 42
    """  # noqa: E501
    if isinstance(scenario, OnlineScenario):
        return (
            scenario
            if robot is None
            else replace(scenario, robot=robot_with(scenario.robot, robot))
        )
    if isinstance(scenario, Scenario):
        return OnlineScenario.from_scenario(
            scenario, robot=robot_with(_offline_robot(scenario), robot)
        )
    if not isinstance(scenario, str | os.PathLike) or isinstance(scenario, bytes):
        raise ParameterError(
            "scenario must be an OnlineScenario, a Scenario, a built-in name or a TOML file, "
            f"got {type(scenario).__name__} {scenario!r}"[:240]
        )
    name = os.fspath(scenario)
    if isinstance(name, str) and not name.strip():  # Path("") is ".", the current folder
        raise ScenarioError("scenario must be a built-in name or a TOML file, got an empty one")
    if name in online_names():
        sc = online_builtin(name)
        return sc if robot is None else replace(sc, robot=robot_with(sc.robot, robot))
    path = Path(name)
    if name in builtin_names() and not path.exists():
        offline = builtin(name)
        return OnlineScenario.from_scenario(
            offline, robot=robot_with(_offline_robot(offline), robot)
        )
    if not (path.exists() or path.is_symlink()) and path.suffix != ".toml":
        raise ScenarioError(
            f"{name}: no such scenario file, and not a built-in scenario (online: "
            f"{', '.join(online_names())}; offline: {', '.join(builtin_names())})"
        )
    from .scenario_toml import read_online_scenario

    return read_online_scenario(path, robot=robot)
