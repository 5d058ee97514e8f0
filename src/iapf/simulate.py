"""The old name of :mod:`iapf.field.simulate`: the same module object, kept for old imports."""

import sys

from .field.simulate import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.field.simulate"]
