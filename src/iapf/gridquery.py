"""The old name of :mod:`iapf.search.prepared`: the same module object, kept for old imports."""

import sys

from .search.prepared import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.search.prepared"]
