"""The old name of :mod:`iapf.field.walk`: the same module object, kept for old imports."""

import sys

from .field.walk import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.field.walk"]
