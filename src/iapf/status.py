"""How a planning run ended."""

from __future__ import annotations

from enum import StrEnum

__all__ = ["Status"]


class Status(StrEnum):
    """Outcome of a run; truthy only when the goal was reached.

    The values are the words of the JSON output and the records, spelled as the online
    :class:`~iapf.online.DriveStatus` spells its own (``no_path`` in both). The spellings
    with a space that versions before 0.2 wrote (``"no path"``) are still read.

    Examples
    --------
    >>> bool(Status.REACHED), bool(Status.TRAPPED)
    (True, False)
    >>> Status("no_path"), Status("no path")
    (<Status.NO_PATH: 'no_path'>, <Status.NO_PATH: 'no_path'>)
    """

    REACHED = "reached"
    COLLIDED = "collided"
    TRAPPED = "trapped"
    ITERATION_LIMIT = "iteration_limit"
    NO_PATH = "no_path"
    INVALID_START = "invalid_start"
    INVALID_GOAL = "invalid_goal"

    def __bool__(self) -> bool:
        return self is Status.REACHED

    @classmethod
    def _missing_(cls, value: object) -> Status | None:
        # the spelling of versions before 0.2: "iteration limit", "no path", "invalid start"
        if isinstance(value, str) and " " in value:
            return cls.__members__.get(value.upper().replace(" ", "_"))
        return None
