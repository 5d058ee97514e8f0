"""MovingAI grid benchmark files: ``.map`` grids and ``.scen`` problem lists.

Format: https://movingai.com/benchmarks/formats.html (N. R. Sturtevant, "Benchmarks for
Grid-Based Pathfinding", IEEE TCIAIG 4(2), 2012). Passable terrain is ``.``, ``G`` and
``S``; ``@``, ``O``, ``T`` and ``W`` are blocked for a ground robot, which is what the
files' optimal lengths assume. Row ``y`` of the file is grid row ``y`` (row 0 on top),
column ``x`` is grid column ``x``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import limits
from ..checks import as_path, is_real, shown
from ..errors import MapError
from ..world.grid import OccupancyGrid, grid_from_file
from .reading import read_text

__all__ = ["read_map", "read_scen", "ScenEntry", "PASSABLE"]

PASSABLE = frozenset(".GS")
BLOCKED = frozenset("@OTW")
# plain decimal integers: int() alone would also take "1_000", "+3" and non-ASCII digits
_INTEGER = re.compile(r"-?[0-9]{1,18}")


def _int(text: str) -> int:
    if not _INTEGER.fullmatch(text):
        raise ValueError(text)
    return int(text)


@dataclass(frozen=True)
class ScenEntry:
    r"""One line of a ``.scen`` file; cells as ``(row, col)``.

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "tiny.map.scen"
    >>> _ = path.write_text("version 1\n0\ttiny.map\t4\t3\t0\t0\t3\t2\t3.82842712\n")
    >>> e = read_scen(path)[0]
    >>> e.start, e.goal, e.optimal, (e.width, e.height)
    ((0, 0), (2, 3), 3.82842712, (4, 3))
    """

    line: int
    bucket: int
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal: float
    decimals: int  # digits after the point in the file's optimal length

    def tolerance(self) -> float:
        """Agreement to ask of a computed length (the data README's two rules)."""
        if self.decimals >= 8:
            return 1e-4
        return 1e-5 * max(1.0, self.optimal)


def read_map(path: str | Path, *, resolution: float = 1.0) -> OccupancyGrid:
    """Read a MovingAI ``.map`` file into an occupancy grid (origin at 0, 0).

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "t.map")
    >>> _ = open(f, "w").write("type octile\\nheight 2\\nwidth 3\\nmap\\n.@.\\n...\\n")
    >>> read_map(f).occupied.astype(int).tolist()
    [[0, 1, 0], [0, 0, 0]]
    """
    path = as_path("path", path)
    if not is_real(resolution) or not math.isfinite(resolution) or resolution <= 0:
        raise MapError(f"{path}: resolution must be a finite number > 0, got {shown(resolution)}")
    text = read_text(path, limits.map_text_bytes(), "MovingAI map", MapError, encoding="ascii")
    lines = [ln.rstrip("\r") for ln in text.split("\n")]
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        parts = lines[i].split()
        if len(parts) == 2:
            header[parts[0]] = parts[1]
        elif parts:
            raise MapError(f"{path}:{i + 1}: expected 'key value' header line, got {lines[i]!r}")
        i += 1
    if i == len(lines):
        raise MapError(f"{path}: missing the 'map' line that ends the header")
    for key in ("height", "width"):
        if key not in header:
            raise MapError(f"{path}: header lacks '{key}'")
    try:
        h, w = _int(header["height"]), _int(header["width"])
    except ValueError:
        raise MapError(f"{path}: height and width must be integers, got {header}") from None
    if h <= 0 or w <= 0:
        raise MapError(f"{path}: height and width must be > 0, got {h} x {w}")
    limits.check_cells(h, w, str(path))
    rows = lines[i + 1 : i + 1 + h]
    if len(rows) < h:
        raise MapError(f"{path}: expected {h} map rows, found {len(rows)}")
    extra = [n for n, ln in enumerate(lines[i + 1 + h :], start=i + 2 + h) if ln.strip()]
    if extra:  # a header that undercounts its rows: the map below it would be cut short
        raise MapError(
            f"{path}:{extra[0]}: the header says height {h}, but the map goes on below its "
            f"row {h} ({len(extra)} more non-empty lines)"
        )
    occ = np.zeros((h, w), dtype=bool)
    for r, row in enumerate(rows):
        if len(row) != w:
            raise MapError(f"{path}:{i + 2 + r}: expected {w} characters, got {len(row)}")
        bad = set(row) - PASSABLE - BLOCKED
        if bad:
            raise MapError(f"{path}:{i + 2 + r}: unknown terrain characters {sorted(bad)}")
        occ[r] = [ch in BLOCKED for ch in row]
    return grid_from_file(path, occ, resolution, (0.0, 0.0))


def read_scen(path: str | Path) -> list[ScenEntry]:
    r"""Read a MovingAI ``.scen`` file (``version 1``, nine tab-separated fields a line).

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "bad.scen"
    >>> _ = path.write_text("version 2\n")
    >>> read_scen(path)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    iapf.errors.MapError: ...bad.scen:1: expected 'version 1', got 'version 2'
    """
    path = as_path("path", path)
    text = read_text(path, limits.MAX_TEXT_BYTES, "MovingAI scenario", MapError)
    lines = [ln.rstrip("\r") for ln in text.split("\n")]
    # the format has one version (1, also written 1.0); another would mean other fields
    if " ".join(lines[0].split()).lower() not in ("version 1", "version 1.0"):
        raise MapError(f"{path}:1: expected 'version 1', got {lines[0][:40]!r}")
    out: list[ScenEntry] = []
    for n, ln in enumerate(lines[1:], start=2):
        if not ln.strip():
            continue
        f = ln.split("\t")
        if len(f) < 9:
            raise MapError(f"{path}:{n}: expected 9 tab-separated fields, got {len(f)}")
        try:
            bucket, width, height = _int(f[0]), _int(f[2]), _int(f[3])
            sx, sy, gx, gy = _int(f[4]), _int(f[5]), _int(f[6]), _int(f[7])
            opt = float(f[8])
        except ValueError:
            raise MapError(f"{path}:{n}: fields 1, 3-8 must be integers and 9 a number") from None
        if not np.isfinite(opt) or opt < 0:
            raise MapError(f"{path}:{n}: optimal length must be a finite number >= 0, got {f[8]}")
        decimals = len(f[8].split(".")[1]) if "." in f[8] else 0
        out.append(ScenEntry(n, bucket, width, height, (sy, sx), (gy, gx), opt, decimals))
    return out
