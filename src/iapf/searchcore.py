"""The old name of :mod:`iapf.search.core`: the same module object, kept for old imports."""

import sys

from .search.core import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.search.core"]
