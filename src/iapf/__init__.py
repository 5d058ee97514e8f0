"""iapf: Improved Artificial Potential Field path planning for indoor mobile robots.

>>> import iapf
>>> res = iapf.plan(iapf.load_scenario("single-obstacle"), method="iapf")
>>> bool(res), res.status.value
(True, 'reached')
"""

from __future__ import annotations

from pathlib import Path

from .checks import as_path
from .errors import ArgumentTypeError, IapfError, MapError, ParameterError, ScenarioError
from .field.config import APFConfig, IAPFConfig, Robot
from .metrics import Metrics
from .planners import PLANNERS, plan
from .result import PlanResult
from .scenario import Scenario
from .scenarios.builtin import builtin, builtin_names
from .search.astar import astar
from .search.common import GridPath, path_cost, turning_points
from .search.jps import jps
from .search.prepared import GridSearch
from .status import Status
from .world.grid import OccupancyGrid, rc_to_xy, xy_to_rc
from .world.gridworld import GridWorld
from .world.shapes import ShapeWorld

__version__ = "0.2.0"

__all__ = [
    "APFConfig",
    "GridPath",
    "GridSearch",
    "GridWorld",
    "IAPFConfig",
    "ArgumentTypeError",
    "IapfError",
    "MapError",
    "Metrics",
    "OccupancyGrid",
    "PLANNERS",
    "ParameterError",
    "PlanResult",
    "Robot",
    "Scenario",
    "ScenarioError",
    "ShapeWorld",
    "Status",
    "__version__",
    "astar",
    "builtin",
    "drive",
    "builtin_names",
    "jps",
    "load_scenario",
    "path_cost",
    "plan",
    "rc_to_xy",
    "turning_points",
    "xy_to_rc",
]


def load_scenario(source: str | Path) -> Scenario:
    """A scenario from a TOML file, or a built-in one by name (see :func:`builtin_names`).

    A file's online tables (``[online]``, ``[laser]``, ``[[pedestrians]]``, the online
    ``[robot]`` keys) are read and checked as :func:`drive` reads them; the problem is the
    file's true world.

    Examples
    --------
    >>> load_scenario("gnron").name
    'gnron'
    """
    from .online.scenario_toml import read_scenario_file

    if isinstance(source, str) and not source.strip():
        raise ScenarioError(
            "source must be a file path or a built-in scenario's name, got an empty one"
        )
    path = as_path("source", source)  # a file or a built-in scenario's name
    if path.suffix == ".toml" or path.exists() or path.is_symlink():
        return read_scenario_file(path)
    if str(source) in builtin_names():
        return builtin(str(source))
    raise ScenarioError(
        f"{source}: no such scenario file, and not a built-in scenario "
        f"({', '.join(builtin_names())})"
    )


def drive(scenario: object, controller: str = "iapf", **options: object) -> object:
    """Drive a simulated robot online through ``scenario``: :func:`iapf.online.drive.drive`.

    Returns a :class:`~iapf.online.DriveResult` (truthy only when the goal was reached).

    Examples
    --------
    >>> drive("corridor-people", "iapf", time_limit=1.0).status.value
    'timeout'
    """
    from .online.drive import drive as _drive

    return _drive(scenario, controller, **options)  # type: ignore[arg-type]
