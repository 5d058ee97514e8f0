"""The old name of :mod:`iapf.search.astar`: the same module object, kept for old imports."""

import sys

from .search.astar import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.search.astar"]
