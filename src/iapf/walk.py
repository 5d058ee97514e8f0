"""Kept for compatibility: the old name of :mod:`iapf.field.walk`, the same module object.

New code imports :mod:`iapf.field.walk`; this alias keeps old imports (and patches of
its names) working: see docs/architecture.md.
"""

import sys

from .field.walk import *  # noqa: F403  (the names, for type checkers)

sys.modules[__name__] = sys.modules["iapf.field.walk"]
