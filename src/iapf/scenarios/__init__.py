"""Planning problems: the Scenario type, the built-in cases and TOML scenario files."""

from ..scenario import Scenario
from .builtin import BUILTIN, builtin, builtin_names

__all__ = ["Scenario", "BUILTIN", "builtin_names", "builtin"]
