"""Kept for compatibility: the old name of :mod:`iapf.field.forces`, the same module object.

New code imports :mod:`iapf.field.forces`; this alias keeps old imports (and patches of
its names) working: see docs/architecture.md.
"""

import sys

from .field.forces import *  # noqa: F403  (the names, for type checkers)

sys.modules[__name__] = sys.modules["iapf.field.forces"]
