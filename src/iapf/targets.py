"""The old name of :mod:`iapf.field.targets`: the same module object, kept for old imports."""

import sys

from .field.targets import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.field.targets"]
