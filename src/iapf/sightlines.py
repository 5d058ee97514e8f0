"""The old name of :mod:`iapf.field.sightlines`: the same module object, kept for old imports."""

import sys

from .field.sightlines import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.field.sightlines"]
