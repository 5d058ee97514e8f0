"""Planning problems: the Scenario type, the built-in cases and TOML scenario files."""

from .builtin import BUILTIN, builtin, builtin_names
from .scenario import Scenario

__all__ = ["Scenario", "BUILTIN", "builtin_names", "builtin"]
