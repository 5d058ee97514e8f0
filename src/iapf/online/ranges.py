"""The ranges of the online parameters: one table per parameter dataclass.

Every number a user can set for a drive (robot, laser, planning, the controllers, the
drive's own ``rate``, ``time_limit``, ``goal_tolerance``, ``seed`` and ``pedestrians``)
has a closed or half-open range that keeps the arithmetic finite and each control step's
work bounded (docs/reference/parameters.md, "Online: driving"). A value outside gives one
:class:`ParameterError` naming the key, its range and the value.

Examples
--------
>>> check_value("v_max", 1e308, Range(0.0, 10.0, low_open=True, unit="m/s"), "robot.")
Traceback (most recent call last):
...
iapf.errors.ParameterError: robot.v_max must lie in (0, 10] m/s, got 1e+308
>>> check_value("beams", 1081, Range(2, 10_000, integer=True))
1081
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import fields
from typing import NamedTuple

import numpy as np

from .core_robot import ParameterError

__all__ = [
    "Range",
    "check_value",
    "check_fields",
    "DRIVE_RANGES",
    "MAX_SEED",
    "MAX_STEPS",
    "MAX_RECORD_BYTES",
    "MAX_PEDESTRIANS",
]

MAX_SEED = 2**63  # seeds lie in [0, 2^63): numpy's generators take them as they are
MAX_STEPS = 100_000  # control steps of one drive: time_limit * rate
# bytes a recorded drive keeps (scans and the robot's maps, iapf.online.drive.record_bytes), so
# that with the planner's memory on the largest map (iapf.limits.MAX_CELLS) a run stays in 2 GB
MAX_RECORD_BYTES = 256 * 2**20
MAX_PEDESTRIANS = 200  # random people of one drive (each is checked against the others)


class Range(NamedTuple):
    """``[low, high]`` (an end excluded when ``low_open`` / ``high_open``).

    Examples
    --------
    >>> Range(0.0, 10.0, low_open=True, unit="m/s").text()
    '(0, 10] m/s'
    >>> Range(0, 200, integer=True).text()
    '[0, 200]'
    """

    low: float
    high: float
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    unit: str = ""

    def text(self) -> str:
        """The range as written in messages and in the docs: ``(0, 10] m/s``."""
        lo, hi = f"{self.low:g}", f"{self.high:g}"
        if self.high == 2 * math.pi:
            hi = "2 pi"
        elif self.high == MAX_SEED:
            hi = "2^63"
        body = f"{'(' if self.low_open else '['}{lo}, {hi}{')' if self.high_open else ']'}"
        return body + (f" {self.unit}" if self.unit else "")


def check_value(name: str, value: object, r: Range, prefix: str = "") -> float | int:
    """``value`` as a float (an int for an integer range) when it lies in ``r``; numpy's
    scalars are numbers too (``np.int64(100)`` beams), booleans are not.

    Examples
    --------
    >>> import numpy as np
    >>> check_value("beams", np.int64(100), Range(2, 10_000, integer=True))
    100
    """
    key = f"{prefix}{name}"
    if isinstance(value, bool | np.bool_):
        pass
    elif r.integer and isinstance(value, numbers.Integral):
        value = int(value)
    elif not r.integer and isinstance(value, numbers.Real):
        value = int(value) if isinstance(value, numbers.Integral) else float(value)
    if r.integer:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(f"{key} must be an integer in {r.text()}, got {value!r}")
    elif isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(f"{key} must be a number in {r.text()}, got {value!r}")
    ok = (
        (value > r.low if r.low_open else value >= r.low)
        and (value < r.high if r.high_open else value <= r.high)
        if isinstance(value, int) or math.isfinite(value)
        else False
    )
    if not ok:
        raise ParameterError(f"{key} must lie in {r.text()}, got {value!r}")
    return int(value) if r.integer else float(value)


def check_fields(obj: object, ranges: Mapping[str, Range], prefix: str = "") -> None:
    """Check every field of the frozen dataclass ``obj`` that ``ranges`` names (floats
    stored as floats); a number field without a range is a programming error.

    Examples
    --------
    >>> from iapf.online.laser import Laser
    >>> check_fields(Laser(), Laser.RANGES, "laser.")  # the defaults lie in range
    >>> Laser(beams=1)
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: laser.beams must lie in [2, 10000], got 1
    """
    for f in fields(obj):  # type: ignore[arg-type]
        v = getattr(obj, f.name)
        if f.name not in ranges:
            assert not isinstance(v, int | float) or isinstance(v, bool), f.name
            continue
        object.__setattr__(obj, f.name, check_value(f.name, v, ranges[f.name], prefix))


DRIVE_RANGES: dict[str, Range] = {
    "rate": Range(1.0, 1000.0, unit="Hz"),
    "time_limit": Range(0.0, 3600.0, low_open=True, unit="s"),
    "goal_tolerance": Range(0.0, 10.0, low_open=True, unit="m"),
    "seed": Range(0, MAX_SEED, high_open=True, integer=True),
    "pedestrians": Range(0, MAX_PEDESTRIANS, integer=True),
    "map_every": Range(1, MAX_STEPS, integer=True),
}
"""The arguments of :func:`iapf.online.drive.drive` (``--set drive.*``, ``--seed``,
``--pedestrians``; a scenario's ``time_limit`` and ``pedestrians`` too)."""
