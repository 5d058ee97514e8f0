"""The truth side's only door to the core: packed worlds and their kernels, scenarios.

Everything :mod:`iapf.online` takes from the offline package on the side of the world
(the truth that decides sensing and collisions) is imported here and nowhere else in the
subpackage, so that a change of the core's layout touches this one file.
"""

from __future__ import annotations

from ..errors import ParameterError, ScenarioError
from ..gridworld import GridWorld
from ..io.maps import read_any_map
from ..io.scenario_toml import scenario_from_dict
from ..packed import (
    Packed,
    packed_clearance,
    packed_near,
    packed_segment_clearance,
    part_buffer,
    segment_clearance_in,
)
from ..scenarios import Scenario, builtin, builtin_names
from ..shapes import ShapeWorld
from ..world import World

__all__ = [
    "GridWorld",
    "Packed",
    "ParameterError",
    "Scenario",
    "ScenarioError",
    "ShapeWorld",
    "World",
    "builtin",
    "builtin_names",
    "packed_clearance",
    "packed_near",
    "packed_segment_clearance",
    "part_buffer",
    "read_any_map",
    "scenario_from_dict",
    "segment_clearance_in",
]
