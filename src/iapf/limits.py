"""Limits on what a map or scenario file may declare, checked before anything is built.

A header is a promise the reader cannot trust: ``height 1000000000`` in a MovingAI file or a PGM
declaring 100000 x 100000 pixels would have the reader allocate gigabytes before it finds the
data missing. Readers call :func:`check_cells` with the declared size first.
"""

from __future__ import annotations

from typing import Any

from ..errors import MapError

__all__ = ["MAX_CELLS", "MAX_SHAPE_INDEX", "MAX_INTEGER", "check_cells", "huge_integer_at"]

MAX_CELLS = 100_000_000
"""The largest map (rows x cols) a reader accepts; a 10,000 x 10,000 grid at 1 byte a cell."""


def check_cells(rows: int, cols: int, where: str) -> None:
    """Raise :class:`~iapf.errors.MapError` if a ``rows x cols`` map exceeds :data:`MAX_CELLS`.

    ``where`` (a file name, perhaps with a key or line) prefixes the message. The limit is
    read at call time, so tests and callers may change ``iapf.io.limits.MAX_CELLS``.

    Examples
    --------
    >>> check_cells(10, 20, "m.map")
    >>> check_cells(100_000, 100_000, "m.pgm")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    iapf.errors.MapError: m.pgm: map of 100000 x 100000 cells exceeds the limit of 100000000 ...
    """
    if rows * cols > MAX_CELLS:
        raise MapError(
            f"{where}: map of {rows} x {cols} cells exceeds the limit of {MAX_CELLS} cells "
            "(iapf.io.limits.MAX_CELLS)"
        )


MAX_SHAPE_INDEX = 10_000_000
"""The most entries a shape world's obstacle index may hold (a bucket of the floor, or a bucket
an obstacle covers); building it takes about 50 bytes an entry, so the limit is near 0.5 GB."""


MAX_INTEGER = 2**63 - 1
"""The largest magnitude of an integer in a YAML or TOML file; TOML 1.0 limits them to 64 bits."""


def huge_integer_at(doc: Any) -> str | None:
    """Where in a parsed YAML/TOML document an integer exceeds :data:`MAX_INTEGER`, or None.

    YAML and Python's ``tomllib`` read integers of any size; one past float range makes
    ``float()`` raise OverflowError, and one of thousands of digits cannot even be printed
    in an error message. Readers call this right after parsing and raise their own error
    naming the place. Shared (YAML alias) and self-containing collections are visited once.

    Examples
    --------
    >>> huge_integer_at({"origin": [0, 2**70, 0], "negate": 0})
    'origin[1]'
    >>> huge_integer_at({"a": {"b": 1.5}}) is None
    True
    """
    stack: list[tuple[str, Any]] = [("", doc)]
    seen: set[int] = set()
    while stack:
        where, value = stack.pop()
        if isinstance(value, int) and not isinstance(value, bool):
            if abs(value) > MAX_INTEGER:
                return where or "the document"
        elif isinstance(value, dict | list):
            if id(value) in seen:
                continue
            seen.add(id(value))
            if isinstance(value, list):
                stack.extend((f"{where}[{i}]", v) for i, v in reversed(list(enumerate(value))))
                continue
            for key, v in reversed(list(value.items())):
                if isinstance(key, int) and not isinstance(key, bool) and abs(key) > MAX_INTEGER:
                    return f"a key of {where}" if where else "a key"
                name = f"{where}.{key}" if where else str(key)
                stack.append((name, v))
    return None
