"""How a planning run ended."""

from __future__ import annotations

from enum import StrEnum

__all__ = ["Status"]


class Status(StrEnum):
    """Outcome of a run; truthy only when the goal was reached.

    Examples
    --------
    >>> bool(Status.REACHED), bool(Status.TRAPPED)
    (True, False)
    >>> Status("no path")
    <Status.NO_PATH: 'no path'>
    """

    REACHED = "reached"
    COLLIDED = "collided"
    TRAPPED = "trapped"
    ITERATION_LIMIT = "iteration limit"
    NO_PATH = "no path"
    INVALID_START = "invalid start"
    INVALID_GOAL = "invalid goal"

    def __bool__(self) -> bool:
        return self is Status.REACHED
