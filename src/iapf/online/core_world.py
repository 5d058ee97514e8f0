"""The truth side's only door to the core: packed worlds and their kernels, scenarios.

Everything :mod:`iapf.online` takes from the offline package on the side of the world
(the truth that decides sensing and collisions) is imported here and nowhere else in the
subpackage, so that a change of the core's layout touches this one file.
"""

from __future__ import annotations

from ..errors import ParameterError, ScenarioError, did_you_mean
from ..io.maps import read_any_map
from ..io.reading import load_toml
from ..io.scenario_toml import scenario_from_dict
from ..scenario import Scenario
from ..scenarios.builtin import builtin, builtin_names
from ..world import World
from ..world.grid import OccupancyGrid
from ..world.gridworld import GridWorld
from ..world.packed import Packed
from ..world.queries import (
    packed_clearance,
    packed_near,
    packed_segment_clearance,
    part_buffer,
    segment_clearance_in,
)
from ..world.shapes import ShapeWorld

__all__ = [
    "GridWorld",
    "OccupancyGrid",
    "Packed",
    "ParameterError",
    "Scenario",
    "ScenarioError",
    "ShapeWorld",
    "World",
    "builtin",
    "builtin_names",
    "did_you_mean",
    "load_toml",
    "packed_clearance",
    "packed_near",
    "packed_segment_clearance",
    "part_buffer",
    "read_any_map",
    "scenario_from_dict",
    "segment_clearance_in",
]
