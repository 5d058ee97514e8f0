"""The old name of :mod:`iapf.search.common`: the same module object, kept for old imports."""

import sys

from .search.common import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.search.common"]
