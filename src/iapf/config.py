"""The old name of :mod:`iapf.field.config`: the same module object, kept for old imports."""

import sys

from .field.config import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.field.config"]
