"""Kept for compatibility: the old name of :mod:`iapf.search.landmarks`, the same module object.

New code imports :mod:`iapf.search.landmarks`; this alias keeps old imports (and patches of
its names) working: see docs/architecture.md.
"""

import sys

from .search.landmarks import *  # noqa: F403  (the names, for type checkers)

sys.modules[__name__] = sys.modules["iapf.search.landmarks"]
