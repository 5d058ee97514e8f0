"""Planning problems: the built-in cases, seeded random floors and grid floors.

:mod:`~iapf.scenarios.builtin` holds the five problem cases and the paper's indoor map
(:func:`iapf.builtin` gives one by name), :mod:`~iapf.scenarios.generate` random indoor floors
and :mod:`~iapf.scenarios.gridfloor` random occupancy grids. The problem type is
:class:`iapf.scenario.Scenario`; scenario files are read by :mod:`iapf.io.scenario_toml`.
"""

from ..scenario import Scenario
from .builtin import BUILTIN, builtin_names

__all__ = ["Scenario", "BUILTIN", "builtin_names"]
