"""The old name of :mod:`iapf.search.jumptable`: the same module object, kept for old imports."""

import sys

from .search.jumptable import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.search.jumptable"]
