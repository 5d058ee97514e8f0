"""The old name of :mod:`iapf.world.shapes`: the same module object, kept for old imports."""

import sys

from .world.shapes import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.world.shapes"]
