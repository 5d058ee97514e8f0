"""The old name of :mod:`iapf.world.geometry`: the same module object, kept for old imports."""

import sys

from .world.geometry import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.world.geometry"]
