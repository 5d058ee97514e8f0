"""Writing files atomically, and writing paths (CSV, JSON).

One writer for every file iapf writes: :func:`atomic_path` gives a temporary name beside the
target, with the permissions ``open()`` would give (not ``mkstemp``'s 0600), and renames it over
the target when the block succeeds; a failure or a kill leaves the old file or none, never a
half-written one, and an error names the user's path, not the temporary one. Within
:func:`outputs_together` the renames wait for the end of the block: the outputs of one
command are all written or none.
"""

from __future__ import annotations

import errno
import json
import math
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path
from typing import IO, Any

import numpy as np
from numpy.typing import NDArray

from ..errors import IapfError
from .reading import check_not_input

__all__ = [
    "atomic_path",
    "outputs_together",
    "naming",
    "atomic_write",
    "write_text",
    "write_bytes",
    "write_path_csv",
    "write_json",
    "json_safe",
    "json_text",
]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _umask()


def _named(exc: OSError, path: Path) -> OSError:
    """``exc`` with the user's path as its file name (not a temporary one)."""
    out = OSError(exc.errno, exc.strerror or str(exc), str(path))
    return out


_PENDING: ContextVar[list[tuple[Path, Path]] | None] = ContextVar("iapf_pending", default=None)


@contextmanager
def outputs_together() -> Iterator[None]:
    """Every file :func:`atomic_path` writes within the block is renamed into place when the
    block ends, all of them, or (after any exception) none: their temporary files go.

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp())
    >>> try:
    ...     with outputs_together():
    ...         _ = write_text(d / "a.json", "{}")
    ...         raise OSError(27, "File too large", str(d / "b.png"))
    ... except OSError:
    ...     pass
    >>> sorted(p.name for p in d.iterdir())
    []
    >>> with outputs_together():
    ...     _ = write_text(d / "a.json", "{}")
    ...     (d / "a.json").exists()
    False
    >>> sorted(p.name for p in d.iterdir())
    ['a.json']
    """
    pending: list[tuple[Path, Path]] = []
    token = _PENDING.set(pending)
    try:
        yield
    except BaseException:
        for tmp, _ in pending:
            tmp.unlink(missing_ok=True)
        raise
    finally:
        _PENDING.reset(token)
    for i, (tmp, path) in enumerate(pending):
        try:
            os.replace(tmp, path)
        except OSError as exc:
            for later, _ in pending[i:]:
                later.unlink(missing_ok=True)
            raise _named(exc, path) from None


@contextmanager
def naming(path: str | Path) -> Iterator[None]:
    """An :class:`OSError` raised in the block without a file name (a full disk under a
    writer that does not say where) names ``path``.

    Examples
    --------
    >>> with naming("run.gif"):
    ...     raise OSError(28, "No space left on device")
    Traceback (most recent call last):
    ...
    OSError: [Errno 28] No space left on device: 'run.gif'
    """
    try:
        yield
    except OSError as exc:
        if exc.filename:
            raise
        raise _named(exc, Path(path)) from None


def file_in_the_way(path: str | Path) -> Path | None:
    """The first folder of ``path`` (``path`` itself last) that exists and is no folder.

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp())
    >>> _ = (d / "notes").write_text("")
    >>> file_in_the_way(d / "notes" / "out" / "a.csv") == d / "notes", file_in_the_way(d / "a")
    (True, None)
    """
    path = Path(path)
    for p in (*reversed(path.parents), path):
        if p.exists() and not p.is_dir():
            return p
    return None


@contextmanager
def atomic_path(path: str | Path, *, suffix: str = ".tmp") -> Iterator[Path]:
    """A temporary file beside ``path`` to write; renamed over ``path`` when the block ends.

    The temporary name ends in ``suffix`` (a movie writer picks its format from it). Any
    exception removes the temporary file; an :class:`OSError` is raised again naming ``path``.

    Examples
    --------
    >>> import tempfile, os
    >>> target = Path(tempfile.mkdtemp()) / "a.txt"
    >>> with atomic_path(target) as tmp:
    ...     _ = tmp.write_text("done")
    >>> target.read_text(), oct(target.stat().st_mode & 0o777) == oct(0o666 & ~_UMASK)
    ('done', True)
    """
    path = Path(path)
    check_not_input(path)  # within a command: never over a file it read
    try:
        if path.is_dir():
            raise IsADirectoryError(21, "Is a directory", str(path))
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix)
    except (FileExistsError, NotADirectoryError) as exc:  # a file where a folder must be
        file = file_in_the_way(path.parent)
        if file is None:
            raise _named(exc, path) from None
        raise OSError(errno.ENOTDIR, f"{file} is not a folder", str(path)) from None
    except OSError as exc:
        raise _named(exc, path) from None
    except ValueError as exc:  # a NUL byte in the name
        raise IapfError(f"{path}: cannot write: {exc}") from None
    tmp = Path(name)
    try:
        try:
            os.fchmod(fd, 0o666 & ~_UMASK)  # as open() would make it, not mkstemp's 0600
        finally:
            os.close(fd)
        yield tmp
        pending = _PENDING.get()
        if pending is None:
            os.replace(tmp, path)
        else:
            pending.append((tmp, path))  # renamed with the command's other outputs
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise _named(exc, path) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write(
    path: str | Path, write: Callable[[IO[Any]], None], *, binary: bool = False
) -> Path:
    r"""Write through ``write(fh)`` to a temporary file beside ``path``, then rename it.

    ``fh`` is a text file (UTF-8, no newline translation), or a binary one when ``binary``.
    A failure or a kill leaves either the old file or none, never a half-written one.

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> atomic_write(folder / "a.txt", lambda fh: fh.write("one\ntwo\n")).read_text()
    'one\ntwo\n'
    >>> sorted(p.name for p in folder.iterdir())  # no temporary file left beside it
    ['a.txt']
    """
    path = Path(path)
    with atomic_path(path) as tmp:
        if binary:
            with open(tmp, "wb") as fh:
                write(fh)
                fh.flush()
                os.fsync(fh.fileno())
        else:
            with open(tmp, "w", encoding="utf-8", newline="") as fh:
                write(fh)
                fh.flush()
                os.fsync(fh.fileno())
    return path


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` atomically.

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> write_text(folder / "note.txt", "héllo").read_text(encoding="utf-8")
    'héllo'
    """

    def body(fh: IO[str]) -> None:
        fh.write(text)

    return atomic_write(path, body)


def write_bytes(path: str | Path, data: bytes) -> Path:
    r"""Write ``data`` atomically.

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> write_bytes(folder / "b.bin", b"\x00\xff").read_bytes()
    b'\x00\xff'
    """

    def body(fh: IO[bytes]) -> None:
        fh.write(data)

    return atomic_write(path, body, binary=True)


def json_safe(data: Any) -> Any:
    """``data`` with non-finite floats as None and numpy values as Python ones, for strict JSON.

    Examples
    --------
    >>> json_safe({"a": [1.0, float("nan")], "b": float("inf"), "c": np.int64(3)})
    {'a': [1.0, None], 'b': None, 'c': 3}
    """
    if isinstance(data, bool | np.bool_):
        return bool(data)
    if isinstance(data, float | np.floating):
        return float(data) if math.isfinite(data) else None
    if isinstance(data, np.integer):
        return int(data)
    if isinstance(data, np.ndarray):
        return json_safe(data.tolist())
    if isinstance(data, dict):
        return {k: json_safe(v) for k, v in data.items()}
    if isinstance(data, list | tuple):
        return [json_safe(v) for v in data]
    return data


def json_text(data: Any, *, indent: int | None = None) -> str:
    """``data`` as strict JSON (RFC 8259): NaN and infinities become null, never ``NaN``.

    Examples
    --------
    >>> json_text({"length_ratio": float("nan"), "shortest_length": float("inf")})
    '{"length_ratio": null, "shortest_length": null}'
    """
    return json.dumps(json_safe(data), indent=indent, allow_nan=False)


def write_path_csv(path: str | Path, xy: NDArray[np.float64]) -> Path:
    """Write a path as CSV with the header ``x,y`` (full float precision).

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> print(write_path_csv(folder / "p.csv", np.array([[0.0, 0.5], [1.0, 1 / 3]])).read_text())
    x,y
    0.0,0.5
    1.0,0.3333333333333333
    <BLANKLINE>
    """

    def body(fh: IO[str]) -> None:
        fh.write("x,y\n")
        for x, y in np.asarray(xy, dtype=np.float64):
            fh.write(f"{float(x)!r},{float(y)!r}\n")

    return atomic_write(path, body)


def write_json(path: str | Path, data: Any) -> Path:
    """Write ``data`` as indented strict JSON (see :func:`json_text`).

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> print(write_json(folder / "m.json", {"ratio": float("nan"), "n": 2}).read_text())
    {
      "ratio": null,
      "n": 2
    }
    """
    return write_text(path, json_text(data, indent=2))
