"""Limits that keep memory and time bounded, checked before anything is allocated.

A header is a promise the reader cannot trust: ``height 1000000000`` in a MovingAI file or a PGM
declaring 100000 x 100000 pixels would have the reader allocate gigabytes before it finds the
data missing. Readers call :func:`check_cells` with the declared size first; whatever derives a
grid from a size (rasterising a shape world, exporting a map) calls :func:`check_grid_size`;
every file is opened through :func:`iapf.io.reading.open_regular` with one of the byte limits.

Every limit is read at call time, so tests and callers may change it.
"""

from __future__ import annotations

import math
from typing import Any

from .errors import MapError

__all__ = [
    "MAX_CELLS",
    "MAX_SHAPE_INDEX",
    "MAX_INTEGER",
    "MAX_TEXT_BYTES",
    "MAX_IMAGE_BYTES",
    "MAX_RECORDS_BYTES",
    "MAX_WORLD_SIDE",
    "MAX_POLYGON_VERTICES",
    "MAX_RASTER_WORK",
    "MAX_INFLATION_WORK",
    "MAX_SUBSTEPS",
    "MAX_SIGHT_WORK",
    "check_cells",
    "check_grid_size",
    "map_text_bytes",
    "huge_integer_at",
]

MAX_CELLS = 16_000_000
"""The largest grid (rows x cols) iapf reads, rasterises or writes: 4,000 x 4,000 cells.

Planning on a grid takes about 60 bytes a cell (the inflated copies, the distance index, the
search's open list), so the largest map plans within 1.7 GB of address space, in seconds."""

MAX_TEXT_BYTES = 16 * 2**20
"""The largest TOML, YAML, ``.scen`` or ``pairs.csv`` file a reader opens (16 MiB): the pure-Python
parsers take seconds and hundreds of bytes of memory per value on more."""

MAX_IMAGE_BYTES = 256 * 2**20
"""The largest image file a reader opens (256 MiB: 4,000 x 4,000 pixels of 64-bit RGBA, raw)."""

MAX_RECORDS_BYTES = 2**30
"""The largest records file (CSV journal or Parquet part) a summary or a resumed run reads
(1 GiB: well over a million episodes)."""

MAX_WORLD_SIDE = 1e6
"""The longest side of a shape world, metres (its obstacle index is checked as well)."""

MAX_POLYGON_VERTICES = 10_000
"""The most vertices of one polygon of a shape world: a query near a polygon looks at every
edge, so a run beside one of 10,000 vertices takes seconds."""

MAX_SUBSTEPS = 100
"""The most sub-steps a step of the improved method is followed in (``step / substep``): each
is a force evaluation, and a run takes at most ``max_iterations`` steps."""

MAX_SIGHT_WORK = 2e8
"""Obstacle parts the exact thinning of a path by line of sight may look at (about 2 s) before
it gallops (:mod:`iapf.field.sightlines`); a 45,000-cell path through a maze took 12 s the
exact way, one through a 4,000 x 4,000-cell maze hours."""

MAX_INFLATION_WORK = 4e9
"""The most cell tests inflating a grid map may take (cells times the rows of the robot's
reach): about 4 s; a map of 4,000 x 4,000 cells inflates by 125 cells."""

MAX_RASTER_WORK = 2e9
"""The most cell tests rasterising a shape world may take (each box tests the cells of its
bounding box, each polygon those cells times ten per edge): about 4 s."""


def map_text_bytes() -> int:
    """The largest MovingAI ``.map`` file: :data:`MAX_CELLS` cells, a line ending a row, a header.

    Examples
    --------
    >>> map_text_bytes() > 3 * MAX_CELLS
    True
    """
    return 3 * MAX_CELLS + 2**16


def check_cells(rows: int, cols: int, where: str) -> None:
    """Raise :class:`~iapf.errors.MapError` if a ``rows x cols`` map exceeds :data:`MAX_CELLS`.

    ``where`` (a file name, perhaps with a key or line) prefixes the message. The limit is
    read at call time, so tests and callers may change ``iapf.limits.MAX_CELLS``.

    Examples
    --------
    >>> check_cells(10, 20, "m.map")
    >>> check_cells(100_000, 100_000, "m.pgm")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    iapf.errors.MapError: m.pgm: map of 100000 x 100000 cells exceeds the limit of 16000000 ...
    """
    if rows * cols > MAX_CELLS:
        raise MapError(
            f"{where}: map of {rows} x {cols} cells exceeds the limit of {MAX_CELLS} cells "
            "(iapf.limits.MAX_CELLS)"
        )


def check_grid_size(width: float, height: float, resolution: float, where: str) -> tuple[int, int]:
    """``(rows, cols)`` of a ``width x height`` m region in cells of ``resolution`` m, checked
    against :data:`MAX_CELLS` before anything is allocated (no huge integer is ever printed).

    Examples
    --------
    >>> check_grid_size(20.0, 10.0, 0.05, "indoor")
    (200, 400)
    >>> check_grid_size(20.0, 10.0, 1e-6, "indoor")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    iapf.errors.MapError: indoor: 20 x 10 m at a resolution of 1e-06 m is 1e+07 x 2e+07 cells, ...
    """
    cols_f = width / resolution
    rows_f = height / resolution
    finite = math.isfinite(rows_f) and math.isfinite(cols_f)
    if not (finite and rows_f * cols_f <= MAX_CELLS + 2 * (rows_f + cols_f) + 1):
        raise MapError(
            f"{where}: {width:g} x {height:g} m at a resolution of {resolution:g} m is "
            f"{rows_f:.3g} x {cols_f:.3g} cells, over the limit of {MAX_CELLS} cells "
            "(iapf.limits.MAX_CELLS)"
        )
    cols = int(math.ceil(cols_f - 1e-9))
    rows = int(math.ceil(rows_f - 1e-9))
    check_cells(rows, cols, where)
    return rows, cols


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
