"""Writing on stdout: a reader that went away (``iapf ... | head``) is a normal end."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ..errors import ParameterError
from ..io.reading import check_not_input

__all__ = ["check_outputs", "drop_stdout", "emit"]


def check_outputs(*named: tuple[str, str | None]) -> None:
    """Check the files a command will write, before it works: none is empty, one of its
    inputs or a folder, and no two are the same file."""
    seen: dict[str, str] = {}
    for option, path in named:
        if path is None:
            continue
        if not path.strip():
            raise ParameterError(f"{option} needs a file name, got an empty one")
        check_not_input(path, option)
        if Path(path).is_dir():
            raise ParameterError(f"{option} {path} is a folder, not a file to write")
        key = os.path.realpath(path)
        if key in seen:
            raise ParameterError(f"{option} and {seen[key]} name the same file {path}")
        seen[key] = option


def emit(text: str) -> None:
    """Print ``text`` on stdout. A reader that went away (``iapf ... | head``) is a normal
    end: the rest of the output is dropped quietly, as other Unix tools do."""
    try:
        print(text, flush=True)
    except BrokenPipeError:
        drop_stdout()


def drop_stdout() -> None:
    """Point stdout at the null device: what is still buffered, and whatever follows, goes
    nowhere (not a second error at exit, after the reader of a pipe went away). No example:
    it would silence the rest of the session."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # no file descriptor behind sys.stdout (a test's capture)
        pass
