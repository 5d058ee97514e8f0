"""The old name of :mod:`iapf.search.heap`: the same module object, kept for old imports."""

import sys

from .search.heap import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.search.heap"]
