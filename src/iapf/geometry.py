"""Kept for compatibility: the old name of :mod:`iapf.world.geometry`, the same module object.

New code imports :mod:`iapf.world.geometry`; this alias keeps old imports (and patches of
its names) working: see docs/architecture.md.
"""

import sys

from .world.geometry import *  # noqa: F403  (the names, for type checkers)

sys.modules[__name__] = sys.modules["iapf.world.geometry"]
