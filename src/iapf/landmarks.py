"""The old name of :mod:`iapf.search.landmarks`: the same module object, kept for old imports."""

import sys

from .search.landmarks import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.search.landmarks"]
