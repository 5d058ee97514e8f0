"""Writing on stdout: a reader that went away (``iapf ... | head``) is a normal end."""

from __future__ import annotations

import os
import sys

__all__ = ["emit"]


def emit(text: str) -> None:
    """Print ``text`` on stdout. A reader that went away (``iapf ... | head``) is a normal
    end: the rest of the output is dropped quietly, as other Unix tools do."""
    try:
        print(text, flush=True)
    except BrokenPipeError:
        _drop_stdout()


def _drop_stdout() -> None:
    # what is still buffered, and whatever follows, goes nowhere (not a second error at exit)
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # no file descriptor behind sys.stdout (a test's capture)
        pass
