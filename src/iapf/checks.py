"""Checks of the arguments of public functions and classes: one wording, NumPy scalars welcome.

Every public function and class of iapf takes a Python ``float``, ``int`` or ``bool`` or the
matching NumPy scalar (``np.float32(0.2)``, ``np.int64(50)``, ``np.bool_(True)``: what array
arithmetic and indexing return), and gives back plain Python values. A value of the wrong
type raises :class:`~iapf.errors.ArgumentTypeError` (an :class:`~iapf.errors.IapfError`, a
``ValueError`` and a ``TypeError``) naming the argument, what it must be and what came:
``"radius must be a number, got 'a' (str)"``.
"""

from __future__ import annotations

import dataclasses
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ArgumentTypeError, IapfError, ParameterError

__all__ = [
    "shown",
    "is_real",
    "is_integer",
    "is_boolean",
    "as_real",
    "as_integer",
    "as_boolean",
    "as_path",
    "require",
    "plain_fields",
]


def shown(value: Any) -> str:
    """``repr(value)`` cut to one readable line, with the type when the repr hides it.

    Examples
    --------
    >>> shown("off"), shown(None), shown(2**400), shown(np.float32(0.5)), shown(b"x")
    ("'off'", 'None', 'an integer of 401 bits', '0.5', "b'x' (bytes)")
    """
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 192:
        return f"an integer of {value.bit_length()} bits"
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape} and dtype {value.dtype}"
    text = repr(value)
    text = text if len(text) <= 60 else text[:57] + "..."
    if value is None or isinstance(value, bool | int | float | str | tuple | list | dict):
        return text  # the repr says what it is
    return f"{text} ({type(value).__name__})"


def is_real(value: Any) -> bool:
    """A Python or NumPy real number that is not a bool.

    Examples
    --------
    >>> is_real(0.5), is_real(np.float32(0.5)), is_real(np.int8(3)), is_real(True), is_real("1")
    (True, True, True, False, False)
    """
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(
        value, bool | np.bool_
    )


def is_integer(value: Any) -> bool:
    """A Python or NumPy integer that is not a bool.

    Examples
    --------
    >>> is_integer(3), is_integer(np.int64(3)), is_integer(3.0), is_integer(np.True_)
    (True, True, False, False)
    """
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)


def is_boolean(value: Any) -> bool:
    """``True``, ``False`` or their NumPy spellings (not 0, 1 or a string)."""
    return isinstance(value, bool | np.bool_)


def as_real(name: str, value: Any, error: type[IapfError] = ParameterError) -> float:
    """``value`` as a finite Python float; else an error naming ``name``: an
    :class:`ArgumentTypeError` for a value that is no number, ``error`` for one not finite.

    Examples
    --------
    >>> as_real("eta", np.float32(4))
    4.0
    >>> as_real("eta", "4")
    Traceback (most recent call last):
    ...
    iapf.errors.ArgumentTypeError: eta must be a number, got '4'
    """
    if not is_real(value):
        raise ArgumentTypeError(f"{name} must be a number, got {shown(value)}")
    try:
        number = float(value)
    except OverflowError:  # an int past the float range
        raise error(f"{name} must be finite, got {shown(value)}") from None
    if not math.isfinite(number):
        raise error(f"{name} must be finite, got {number!r}")
    return number


def as_integer(name: str, value: Any) -> int:
    """``value`` as a Python int; else an :class:`ArgumentTypeError` naming ``name``.

    Examples
    --------
    >>> as_integer("max_iterations", np.int64(50))
    50
    """
    if not is_integer(value):
        raise ArgumentTypeError(f"{name} must be an integer, got {shown(value)}")
    return int(value)


def as_boolean(name: str, value: Any) -> bool:
    """``value`` as a Python bool; else an :class:`ArgumentTypeError` naming ``name`` (0, 1 and
    "off" are no bools).

    Examples
    --------
    >>> as_boolean("safe_steps", np.bool_(False))
    False
    """
    if not is_boolean(value):
        raise ArgumentTypeError(f"{name} must be true or false, got {shown(value)}")
    return bool(value)


def as_path(name: str, value: Any) -> Path:
    """``value`` (a ``str`` or an ``os.PathLike``) as a :class:`~pathlib.Path`.

    Examples
    --------
    >>> as_path("path", "maps/floor.yaml").name
    'floor.yaml'
    >>> as_path("path", 3)
    Traceback (most recent call last):
    ...
    iapf.errors.ArgumentTypeError: path must be a file path (str or os.PathLike), got 3
    """
    if not isinstance(value, str | os.PathLike):
        raise ArgumentTypeError(
            f"{name} must be a file path (str or os.PathLike), got {shown(value)}"
        )
    if isinstance(value, str) and not value:  # Path("") is ".", the current folder
        raise ArgumentTypeError(f"{name} must be a file path, got ''")
    path = Path(value)
    if "\x00" in str(path):
        raise ArgumentTypeError(
            f"{name} must be a file path, got one holding a NUL byte: {shown(value)}"
        )
    return path


def require(
    name: str,
    value: Any,
    types: type | tuple[type, ...],
    expected: str,
    error: type[IapfError] = ArgumentTypeError,
) -> None:
    """Raise ``error`` (an :class:`ArgumentTypeError` unless told) naming ``name`` unless
    ``value`` is one of ``types``.

    Examples
    --------
    >>> require("scenario", None, dict, "a Scenario")
    Traceback (most recent call last):
    ...
    iapf.errors.ArgumentTypeError: scenario must be a Scenario, got None
    """
    if not isinstance(value, types):
        raise error(f"{name} must be {expected}, got {shown(value)}")


def plain_fields(obj: Any) -> None:
    """Replace the NumPy scalars among a frozen dataclass's fields by Python ones, in place
    (``__post_init__`` calls it): ``np.float32(0.2)`` becomes ``0.2`` as float32 holds it."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if isinstance(value, np.generic):
            object.__setattr__(obj, f.name, value.item())
