"""Writing files atomically, and writing paths (CSV, JSON)."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["atomic_write", "write_text", "write_path_csv", "write_json", "json_safe"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _umask()


def atomic_write(path: str | Path, write: Callable[[IO[str]], None]) -> Path:
    """Write through ``write(fh)`` to a temporary file beside ``path``, then rename it.

    A failure or a kill leaves either the old file or none, never a half-written one.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)  # as open() would make it, not mkstemp's 0600
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` atomically."""

    def body(fh: IO[str]) -> None:
        fh.write(text)

    return atomic_write(path, body)


def json_safe(data: Any) -> Any:
    """``data`` with non-finite floats as None, for strict JSON.

    Examples
    --------
    >>> json_safe({"a": [1.0, float("nan")], "b": float("inf")})
    {'a': [1.0, None], 'b': None}
    """
    if isinstance(data, float):
        return data if np.isfinite(data) else None
    if isinstance(data, dict):
        return {k: json_safe(v) for k, v in data.items()}
    if isinstance(data, list | tuple):
        return [json_safe(v) for v in data]
    return data


def write_path_csv(path: str | Path, xy: NDArray[np.float64]) -> Path:
    """Write a path as CSV with the header ``x,y`` (full float precision)."""

    def body(fh: IO[str]) -> None:
        fh.write("x,y\n")
        for x, y in np.asarray(xy, dtype=np.float64):
            fh.write(f"{float(x)!r},{float(y)!r}\n")

    return atomic_write(path, body)


def write_json(path: str | Path, data: Any) -> Path:
    """Write ``data`` as indented JSON."""
    return atomic_write(path, lambda fh: json.dump(data, fh, indent=2, allow_nan=True))
