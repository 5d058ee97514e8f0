"""The old name of :mod:`iapf.field.forces`: the same module object, kept for old imports."""

import sys

from .field.forces import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.field.forces"]
