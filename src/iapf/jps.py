"""Kept for compatibility: the old name of :mod:`iapf.search.jps`, the same module object.

New code imports :mod:`iapf.search.jps`; this alias keeps old imports (and patches of
its names) working: see docs/architecture.md.
"""

import sys

from .search.jps import *  # noqa: F403  (the names, for type checkers)

sys.modules[__name__] = sys.modules["iapf.search.jps"]
