"""Kept for compatibility: the old name of :mod:`iapf.search.heap`, the same module object.

New code imports :mod:`iapf.search.heap`; this alias keeps old imports (and patches of
its names) working: see docs/architecture.md.
"""

import sys

from .search.heap import *  # noqa: F403  (the names, for type checkers)

sys.modules[__name__] = sys.modules["iapf.search.heap"]
