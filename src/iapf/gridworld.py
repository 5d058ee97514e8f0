"""The old name of :mod:`iapf.world.gridworld`: the same module object, kept for old imports."""

import sys

from .world.gridworld import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.world.gridworld"]
