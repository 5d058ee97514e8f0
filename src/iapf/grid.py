"""The old name of :mod:`iapf.world.grid`: the same module object, kept for old imports."""

import sys

from .world.grid import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.world.grid"]
