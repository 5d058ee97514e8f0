"""Kept for compatibility: the old name of :mod:`iapf.field.simulate`, the same module object.

New code imports :mod:`iapf.field.simulate`; this alias keeps old imports (and patches of
its names) working: see docs/architecture.md.
"""

import sys

from .field.simulate import *  # noqa: F403  (the names, for type checkers)

sys.modules[__name__] = sys.modules["iapf.field.simulate"]
