"""The old name of :mod:`iapf.plots.report`: the same module object, kept for old imports."""

import sys

from ..plots.report import *  # noqa: F403

sys.modules[__name__] = sys.modules["iapf.plots.report"]
