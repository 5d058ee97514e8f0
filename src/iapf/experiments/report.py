"""Kept for compatibility: the old name of :mod:`iapf.plots.report`, the same module object.

New code imports :mod:`iapf.plots.report`; this alias keeps old imports (and patches of
its names) working: see docs/architecture.md.
"""

import sys

from ..plots.report import *  # noqa: F403  (the names, for type checkers)

sys.modules[__name__] = sys.modules["iapf.plots.report"]
