"""The old name of :mod:`iapf.field.chain`: the same module object, kept for old imports."""

import sys

from .field.chain import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.field.chain"]
