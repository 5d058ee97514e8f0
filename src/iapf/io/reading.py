"""Reading input files: only regular files, every read capped by size, errors naming the file.

A path can name anything: a FIFO (a read waits for a writer for ever), ``/dev/zero`` (it never
ends), a directory, a symlink to any of these, or a regular file of gigabytes. Every reader of
iapf opens its file through :func:`open_regular`, which refuses anything but a regular file of at
most ``limit`` bytes before a byte is parsed. :func:`load_toml` and :func:`load_yaml` are the
one TOML and the one YAML reader: size capped, parse errors on one line, integers past 64 bits
refused.
"""

from __future__ import annotations

import os
import re
import stat
import tomllib
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

import yaml

from .. import limits
from ..errors import IapfError

__all__ = [
    "open_regular",
    "read_bytes",
    "read_text",
    "load_toml",
    "load_yaml",
    "compose_yaml",
    "file_kind",
    "not_a_regular_file",
    "recording_inputs",
    "unrecorded",
    "check_not_input",
]

_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def file_kind(mode: int) -> str:
    """What a ``st_mode`` is, in words: ``"a FIFO"``, ``"a directory"``, ...

    Examples
    --------
    >>> file_kind(stat.S_IFIFO), file_kind(stat.S_IFREG)
    ('a FIFO', 'a regular file')
    """
    for test, name in _KINDS:
        if test(mode):
            return name
    return "a regular file" if stat.S_ISREG(mode) else "not a file"


def not_a_regular_file(path: str | Path) -> str | None:
    """Why ``path`` is no regular file to read, in words, or None when it is one.

    Examples
    --------
    >>> not_a_regular_file("/dev/zero"), not_a_regular_file("/no/such/file")
    ('is a character device, not a regular file', 'does not exist')
    """
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return "does not exist"
    except OSError as exc:  # a symlink loop, a name too long, no permission
        return f"cannot be opened: {exc.strerror or exc}"
    except ValueError as exc:  # a NUL byte in the name
        return f"cannot be opened: {exc}"
    if not stat.S_ISREG(st.st_mode):
        return f"is {file_kind(st.st_mode)}, not a regular file"
    return None


_RECORDS: list[dict[tuple[int, int], str]] = []


@contextmanager
def recording_inputs() -> Iterator[dict[tuple[int, int], str]]:
    """Within the block, every file opened by :func:`open_regular` is recorded by its device
    and inode (so links and other spellings of a path are the same file), and
    :func:`check_not_input` refuses to write over any of them: a command never overwrites
    its own input.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "s.toml")
    >>> _ = open(f, "w").write("x = 1\\n")
    >>> with recording_inputs():
    ...     _ = read_bytes(f, 100, "scenario TOML")
    ...     check_not_input(f, "--out")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    iapf.errors.IapfError: --out .../s.toml is an input of this command (...); refusing ...
    """
    files: dict[tuple[int, int], str] = {}
    _RECORDS.append(files)
    try:
        yield files
    finally:
        _RECORDS.remove(files)


@contextmanager
def unrecorded() -> Iterator[None]:
    r"""Within the block, files read are not inputs (a look at a file the command may replace).

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "old.csv"
    >>> _ = path.write_text("x,y\n")
    >>> with recording_inputs():
    ...     with unrecorded():
    ...         _ = read_text(path, 100, "records")
    ...     check_not_input(path, "--out")  # a look, not an input: may be replaced
    """
    saved = _RECORDS[:]
    _RECORDS.clear()
    try:
        yield
    finally:
        _RECORDS[:] = saved


def check_not_input(path: str | Path, what: str = "output") -> None:
    """Raise :class:`IapfError` if ``path`` is a file read within :func:`recording_inputs`.

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "map.yaml"
    >>> _ = path.write_text("image: map.pgm")
    >>> with recording_inputs():
    ...     _ = read_text(path, 100, "map")
    ...     check_not_input(path, "--out")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    iapf.errors.IapfError: --out ...map.yaml is an input of this command (...); refusing ...
    >>> check_not_input(path, "--out")  # outside the block: nothing recorded
    """
    if not _RECORDS:
        return
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return  # nothing there (or no name a file can have): nothing to overwrite
    for files in _RECORDS:
        name = files.get((st.st_dev, st.st_ino))
        if name is not None:
            raise IapfError(
                f"{what} {path} is an input of this command ({name}); refusing to overwrite it"
            )


def _size(n: int) -> str:
    return f"{n:,} bytes"


def open_regular(
    path: str | Path, limit: int, what: str, error: type[IapfError] = IapfError
) -> IO[bytes]:
    """Open ``path`` for reading in binary, if it is a regular file of at most ``limit`` bytes.

    Symlinks are followed (the target must be a regular file); a FIFO is opened without
    waiting for a writer, then refused. Raises ``error`` naming the file and ``what`` it was
    meant to be.

    Examples
    --------
    >>> open_regular("/dev/zero", 100, "a map")
    Traceback (most recent call last):
    ...
    iapf.errors.IapfError: /dev/zero: cannot read a map: a character device, not a regular file
    """
    where = f"{path}: cannot read {what}"
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as exc:
        raise error(f"{where}: {exc.strerror or exc}") from None
    except ValueError as exc:  # a NUL byte in the name
        raise error(f"{where}: {exc}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise error(f"{where}: {file_kind(st.st_mode)}, not a regular file")
        if st.st_size > limit:
            raise error(
                f"{path}: {what} of {_size(st.st_size)} exceeds the limit of {_size(limit)}"
            )
        for files in _RECORDS:
            files.setdefault((st.st_dev, st.st_ino), str(path))
        os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_bytes(
    path: str | Path, limit: int, what: str, error: type[IapfError] = IapfError
) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes (see :func:`open_regular`).

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "m.bin"
    >>> _ = path.write_bytes(b"12345")
    >>> read_bytes(path, 10, "map image")
    b'12345'
    >>> read_bytes(path, 4, "map image")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    iapf.errors.IapfError: ...m.bin: map image of 5 bytes exceeds the limit of 4 bytes
    """
    with open_regular(path, limit, what, error) as fh:
        try:
            data = fh.read(limit + 1)
        except OSError as exc:
            raise error(f"{path}: cannot read {what}: {exc.strerror or exc}") from None
    if len(data) > limit:  # it grew since it was opened
        raise error(f"{path}: {what} exceeds the limit of {_size(limit)}")
    return data


def read_text(
    path: str | Path,
    limit: int,
    what: str,
    error: type[IapfError] = IapfError,
    encoding: str = "utf-8",
) -> str:
    """The text of a regular file of at most ``limit`` bytes, decoded strictly.

    A UTF-8 byte-order mark at the start (spreadsheets write one into a CSV file) is no part
    of the text: it is dropped, as YAML readers and Python's ``utf-8-sig`` codec drop it.

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> read_text(folder, 100, "scenario")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    iapf.errors.IapfError: ...: cannot read scenario: a directory, not a regular file
    >>> f = folder / "pairs.csv"
    >>> _ = f.write_bytes(b"\\xef\\xbb\\xbfname,map\\n")
    >>> read_text(f, 100, "pairs CSV")
    'name,map\\n'
    """
    data = read_bytes(path, limit, what, error)
    if encoding.lower().replace("-", "").replace("_", "") == "utf8":
        data = data.removeprefix(b"\xef\xbb\xbf")
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise error(
            f"{path}: cannot read {what}: not {encoding.upper()} text "
            f"(byte 0x{data[exc.start]:02x} on line {line}, offset {exc.start})"
        ) from None


def _check_integers(path: str | Path, doc: Any, error: type[IapfError]) -> None:
    huge = limits.huge_integer_at(doc)
    if huge is not None:  # TOML 1.0: integers are 64-bit; YAML readers do the same
        raise error(
            f"{path}: key {huge!r}: integer beyond the 64-bit range (|n| <= {limits.MAX_INTEGER})"
        )


def load_toml(path: str | Path, what: str, error: type[IapfError]) -> dict[str, Any]:
    """Parse a TOML file (at most :data:`~iapf.limits.MAX_TEXT_BYTES`); errors name it.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "c.toml")
    >>> _ = open(f, "w").write("[planner]\\neta = 4\\n")
    >>> load_toml(f, "config TOML", IapfError)
    {'planner': {'eta': 4}}
    """
    text = read_text(path, limits.MAX_TEXT_BYTES, what, error)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML: {exc}") from None
    except RecursionError:  # tomllib parses nested arrays and tables recursively
        raise error(f"{path}: not valid TOML: arrays or tables nested too deeply") from None
    except ValueError as exc:  # an integer of more than 4300 digits
        raise error(f"{path}: not valid TOML: {exc}") from None
    _check_integers(path, data, error)
    return data


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, with floats as YAML 1.2 (and map_server's yaml-cpp) read them.

    YAML 1.1 takes ``5e-2`` and ``1e5`` for strings (its floats need a point and a signed
    exponent); ROS map files are read by yaml-cpp, a YAML 1.2 parser, for which they are
    numbers.

    A key given twice in one mapping is refused: PyYAML would keep the last, yaml-cpp the
    first, so the file cannot mean one thing to every reader.
    """

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: dict[Any, int] = {}
        for key_node, _value in node.value:
            key = self.construct_object(key_node, deep=True)
            line = key_node.start_mark.line + 1
            try:
                first = seen.get(key)
            except TypeError:  # an unhashable key: the base class refuses it
                continue
            if first is not None:
                raise yaml.constructor.ConstructorError(
                    None, None, f"key {key!r} given twice (lines {first} and {line})", None
                )
            seen[key] = line
        return super().construct_mapping(node, deep=deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def load_yaml(
    path: str | Path, what: str, error: type[IapfError], *, invalid: str = "not valid YAML"
) -> Any:
    """Parse a YAML file (at most :data:`~iapf.limits.MAX_TEXT_BYTES`); errors on one line.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "m.yaml")
    >>> _ = open(f, "w").write("resolution: 5e-2\\norigin: [-1, 2.5, 0]\\n")
    >>> load_yaml(f, "map YAML", IapfError)
    {'resolution': 0.05, 'origin': [-1, 2.5, 0]}
    """
    text = read_text(path, limits.MAX_TEXT_BYTES, what, error)
    with _yaml_errors(path, error, invalid):
        doc = yaml.load(text, Loader=_Loader)  # noqa: S506 (a SafeLoader)
    _check_integers(path, doc, error)
    return doc


def compose_yaml(
    path: str | Path, what: str, error: type[IapfError], *, invalid: str = "not valid YAML"
) -> yaml.Node | None:
    """The node tree of a YAML file's first document (None for an empty file), unconstructed.

    Every scalar stays the text it was written as, with its style (plain or quoted), for a
    reader that converts values as another YAML library does (yaml-cpp, for ROS maps).
    Later documents are not read, as yaml-cpp's ``YAML::LoadFile`` does not read them.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "m.yaml")
    >>> _ = open(f, "w").write('resolution: "0.05"\\n')
    >>> node = compose_yaml(f, "map YAML", IapfError)
    >>> [(k.value, v.value, v.style) for k, v in node.value]
    [('resolution', '0.05', '"')]
    """
    text = read_text(path, limits.MAX_TEXT_BYTES, what, error)
    with _yaml_errors(path, error, invalid):
        return next(yaml.compose_all(text, Loader=_Loader), None)  # noqa: S506 (a SafeLoader)


@contextmanager
def _yaml_errors(path: str | Path, error: type[IapfError], invalid: str) -> Iterator[None]:
    """PyYAML's errors as one line naming the file (and the line and column)."""
    try:
        yield
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        at = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
        problem = " ".join(str(exc.problem or exc.context or "").split())
        raise error(f"{path}: {invalid}: {problem}{at}") from None
    except yaml.YAMLError as exc:
        raise error(f"{path}: {invalid}: {' '.join(str(exc).split())}") from None
    except RecursionError:  # PyYAML composes nested collections recursively
        raise error(f"{path}: {invalid}: collections nested too deeply") from None
    except ValueError as exc:  # an integer of more than 4300 digits
        raise error(f"{path}: {invalid}: {exc}") from None
