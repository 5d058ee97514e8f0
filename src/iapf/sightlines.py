"""Kept for compatibility: the old name of :mod:`iapf.field.sightlines`, the same module object.

New code imports :mod:`iapf.field.sightlines`; this alias keeps old imports (and patches of
its names) working: see docs/architecture.md.
"""

import sys

from .field.sightlines import *  # noqa: F403  (the names, for type checkers)

sys.modules[__name__] = sys.modules["iapf.field.sightlines"]
