"""The old name of :mod:`iapf.scenario`: the same module object, kept for old imports."""

import sys

from ..scenario import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.scenario"]
