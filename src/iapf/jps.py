"""The old name of :mod:`iapf.search.jps`: the same module object, kept for old imports."""

import sys

from .search.jps import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.search.jps"]
