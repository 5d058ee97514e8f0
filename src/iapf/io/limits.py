"""The limits of :mod:`iapf.limits`, under the name the readers and their messages use.

This module *is* :mod:`iapf.limits` (one module object, so one value of each limit).
"""

import sys

from .. import limits as _limits
from ..limits import *  # noqa: F403  (the names, for type checkers)
from ..limits import check_cells, huge_integer_at  # noqa: F401

sys.modules[__name__] = _limits
