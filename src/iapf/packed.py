"""The old name of :mod:`iapf.world.queries`: the same module object, kept for old imports."""

import sys

from .world.queries import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.world.queries"]
