"""Records: one flat row per episode, appended to a CSV journal and to Parquet parts.

The CSV file is the journal: each row is written whole and flushed as soon as its
episode completes, so a killed run loses nothing that was recorded. Parquet cannot be
appended to, so the rows also go, in batches, to numbered part files of a Parquet
dataset folder, each written to a temporary name and renamed. Opening a store recovers
from any interruption: a last CSV line cut short is dropped (its episode runs again),
temporary part files are removed, and rows the CSV holds but the parts do not are written
as a new part. The two therefore always hold the same rows, each once. When a store
closes, its parts are compacted into one (rebuilt from the journal, folders swapped by
renames that a later open completes or undoes).
"""

from __future__ import annotations

import csv
import io
import math
import os
import shutil
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq

from ..errors import IapfError
from ..status import Status

__all__ = [
    "RecordStore",
    "schema_for",
    "load_records",
    "KEY",
    "VOLATILE",
    "DRIVE_VOLATILE",
    "MEASURES",
    "DRIVE_MEASURES",
    "CSV_NAME",
    "PARQUET_NAME",
]

CSV_NAME = "records.csv"
PARQUET_NAME = "records.parquet"
PART_ROWS = 2000  # rows per Parquet part at most ...
PART_SECONDS = 10.0  # ... or written at least this often while rows arrive

KEY = ("suite", "scenario", "method", "params", "seed")
MEASURES: tuple[tuple[str, pa.DataType], ...] = (
    ("steps", pa.int64()),
    ("path_length", pa.float64()),
    ("shortest_length", pa.float64()),
    ("length_ratio", pa.float64()),
    ("smoothness_sum", pa.float64()),
    ("smoothness_max", pa.float64()),
    ("jitter", pa.int64()),
    ("min_clearance", pa.float64()),
    ("trap_count", pa.int64()),
    ("targets_used", pa.int64()),
)
_HEAD: tuple[tuple[str, pa.DataType], ...] = (
    ("episode", pa.int64()),
    ("suite", pa.string()),
    ("scenario", pa.string()),
    ("method", pa.string()),
    ("params", pa.string()),
    ("seed", pa.int64()),
)
_TAIL: tuple[tuple[str, pa.DataType], ...] = (
    ("status", pa.string()),
    ("error", pa.string()),
    *MEASURES,
    ("start_x", pa.float64()),
    ("start_y", pa.float64()),
    ("goal_x", pa.float64()),
    ("goal_y", pa.float64()),
    ("robot_radius", pa.float64()),
    ("planning_time", pa.float64()),
    ("episode_time", pa.float64()),
    ("version", pa.string()),
    ("git_revision", pa.string()),
    ("host", pa.string()),
    ("worker", pa.string()),
)
VOLATILE = ("planning_time", "episode_time", "host", "worker")
"""Columns that depend on where and when an episode ran; every other column is the same
whatever the executor and the worker count."""

DRIVE_MEASURES: tuple[tuple[str, pa.DataType], ...] = (
    ("collided_with", pa.string()),  # static, moving or empty
    ("time_s", pa.float64()),  # simulated seconds to the goal (or to the end); BARN's clock
    ("drive_time_s", pa.float64()),  # the whole drive's simulated seconds
    ("score", pa.float64()),  # BARN's score; nan outside BARN
    ("t_opt", pa.float64()),  # BARN's optimal time, seconds
    ("length_m", pa.float64()),
    ("final_distance_m", pa.float64()),  # from the last pose to the goal
    ("min_clearance_static", pa.float64()),
    ("min_clearance_moving", pa.float64()),
    ("replans", pa.int64()),
    ("steps", pa.int64()),  # control steps
    ("mean_abs_accel", pa.float64()),
    ("mean_abs_alpha", pa.float64()),
    ("people", pa.int64()),
    ("known", pa.string()),  # what the robot knew at the start: map or none
    ("protocol", pa.string()),  # barn, floor or scenario
)
_DRIVE_TAIL: tuple[tuple[str, pa.DataType], ...] = (
    ("status", pa.string()),
    ("error", pa.string()),
    *DRIVE_MEASURES,
    ("start_x", pa.float64()),
    ("start_y", pa.float64()),
    ("start_yaw", pa.float64()),
    ("goal_x", pa.float64()),
    ("goal_y", pa.float64()),
    ("robot_radius", pa.float64()),  # a footprint polygon's inscribed radius
    ("robot_circumscribed", pa.float64()),
    ("footprint", pa.string()),  # the polygon [[x, y], ...] in the robot's frame, or empty
    ("footprint_padding", pa.float64()),
    ("v_max", pa.float64()),
    ("step_ms_mean", pa.float64()),  # the robot's compute time per control step, wall clock
    ("step_ms_p99", pa.float64()),
    ("step_cpu_ms_mean", pa.float64()),  # the same in CPU time
    ("step_cpu_ms_p99", pa.float64()),
    ("replan_ms", pa.float64()),  # all global planning of the episode
    ("episode_time", pa.float64()),
    ("version", pa.string()),
    ("git_revision", pa.string()),
    ("host", pa.string()),
    ("worker", pa.string()),
)
DRIVE_VOLATILE = (
    "step_ms_mean",
    "step_ms_p99",
    "step_cpu_ms_mean",
    "step_cpu_ms_p99",
    "replan_ms",
    "episode_time",
    "host",
    "worker",
)
"""The volatile columns of online records (compute times, where it ran)."""


def _value_type(key: str, values: Sequence[Any]) -> pa.DataType:
    if all(isinstance(v, bool) for v in values):
        return pa.bool_()
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return pa.int64()
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
        return pa.float64()
    if all(isinstance(v, str) for v in values):
        return pa.string()
    raise IapfError(f"--grid: the values of {key} mix types: {list(values)}")


def schema_for(grid: dict[str, list[Any]], *, drive: bool = False) -> pa.Schema:
    """The record schema of an experiment with this parameter grid: one ``param.KEY``
    column per grid parameter, between the key columns and the outcome (the online
    measures with ``drive``).

    Examples
    --------
    >>> schema = schema_for({"eta": [4.0, 8.0]})
    >>> "param.eta" in schema.names, str(schema.field("param.eta").type), "status" in schema.names
    (True, 'double', True)
    """
    params = [(f"param.{k}", _value_type(k, v)) for k, v in grid.items()]
    return pa.schema([*_HEAD, *params, *(_DRIVE_TAIL if drive else _TAIL)])


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)  # nan, inf, -inf
    return str(value).replace("\r", " ").replace("\n", " ")


def _read_csv(path: Path, schema: pa.Schema) -> pa.Table:
    """The journal of this experiment, typed exactly as ``schema`` says."""
    try:
        table = _read_records_csv(path, dict(zip(schema.names, schema.types, strict=True)))
    except (pa.ArrowInvalid, OSError) as exc:
        raise IapfError(f"{path}: not a records file of this experiment: {exc}") from None
    if table.schema.names != schema.names:
        raise IapfError(
            f"{path}: its columns are not those of this experiment "
            f"(expected {len(schema.names)} columns starting {schema.names[:6]})"
        )
    return table.cast(schema)


def _write_synced(table: pa.Table, path: Path) -> None:
    """Write ``table`` as Parquet to ``path`` and make it durable before any rename."""
    pq.write_table(table, path)
    with open(path, "rb") as fh:
        os.fsync(fh.fileno())


def _keys(table: pa.Table) -> list[tuple[Any, ...]]:
    cols = [table.column(k).to_pylist() for k in KEY]
    return list(zip(*cols, strict=True))


class RecordStore:
    """The records of one experiment in ``folder``: ``records.csv`` and ``records.parquet/``.

    Use as a context manager; :attr:`done` holds the keys already recorded when it opened.
    """

    def __init__(
        self, folder: str | Path, schema: pa.Schema, *, retry_errors: bool = False
    ) -> None:
        self.folder = Path(folder)
        self.schema = schema
        self.retry_errors = retry_errors
        self.dropped = 0  # error records taken out to run again
        self.csv_path = self.folder / CSV_NAME
        self.parts = self.folder / PARQUET_NAME
        self.done: set[tuple[Any, ...]] = set()
        self._pending: list[dict[str, Any]] = []
        self._last_part = time.monotonic()
        self._fh: io.TextIOWrapper | None = None
        self._writer: Any = None

    # -- opening and recovery -------------------------------------------------------------

    def __enter__(self) -> RecordStore:
        self.folder.mkdir(parents=True, exist_ok=True)
        if self.csv_path.exists() or self.csv_path.is_symlink():
            _regular(self.csv_path)
        self._finish_compaction()
        self.parts.mkdir(exist_ok=True)
        for tmp in self.parts.glob("*.tmp"):
            tmp.unlink()
        fresh = not self.csv_path.exists() or self.csv_path.stat().st_size == 0
        if fresh:
            with open(self.csv_path, "w", newline="", encoding="utf-8") as fh:
                csv.writer(fh).writerow(self.schema.names)
        else:
            self._drop_cut_line()
        table = _read_csv(self.csv_path, self.schema)
        if self.retry_errors:
            table = self._drop_errors(table)
        self.done = set(_keys(table))
        if len(self.done) != table.num_rows:
            raise IapfError(f"{self.csv_path}: an episode is recorded twice")
        self._complete_parts(table)
        self._fh = open(self.csv_path, "a", newline="", encoding="utf-8")  # noqa: SIM115
        self._writer = csv.writer(self._fh)
        return self

    def _drop_errors(self, table: pa.Table) -> pa.Table:
        """Take the ``error`` records out of the journal (rewritten whole, then renamed) and
        out of the Parquet parts (rebuilt from it), so that those episodes run again."""
        keep = pc.invert(pc.equal(pc.fill_null(table.column("status"), ""), "error"))
        kept = table.filter(keep)
        self.dropped = table.num_rows - kept.num_rows
        if not self.dropped:
            return table
        tmp = self.csv_path.with_name(f".{CSV_NAME}.tmp")
        with (
            open(self.csv_path, newline="", encoding="utf-8") as src,
            open(tmp, "w", newline="", encoding="utf-8") as dst,
        ):
            reader, writer = csv.reader(src), csv.writer(dst)
            writer.writerow(next(reader))
            status = self.schema.names.index("status")
            writer.writerows(row for row in reader if row[status] != "error")
            dst.flush()
            os.fsync(dst.fileno())
        for f in self._part_files():  # the parts follow the journal: rebuilt from it below
            f.unlink()
        os.replace(tmp, self.csv_path)
        return kept

    def _drop_cut_line(self) -> None:
        """Truncate a last line that a kill cut short (no newline at its end)."""
        with open(self.csv_path, "rb+") as fh:
            data = fh.read()
            if data.endswith(b"\n"):
                return
            fh.truncate(data.rfind(b"\n") + 1)

    def _part_files(self) -> list[Path]:
        return sorted(self.parts.glob("part-*.parquet"))

    def _complete_parts(self, table: pa.Table) -> None:
        """Write the rows of the journal that no Parquet part holds yet."""
        files = self._part_files()
        in_parts: set[tuple[Any, ...]] = set()
        try:
            for f in files:
                in_parts.update(_keys(pq.read_table(f, columns=list(KEY))))
        except (pa.ArrowInvalid, OSError):  # a damaged part: the journal has every row
            for f in files:
                f.unlink()
            in_parts = set()
        extra = in_parts - self.done
        if extra:
            raise IapfError(
                f"{self.parts}: holds {len(extra)} records that {self.csv_path.name} does not; "
                "the folder was edited by hand"
            )
        missing = [i for i, k in enumerate(_keys(table)) if k not in in_parts]
        if missing:
            self._write_part(table.take(pa.array(missing, pa.int64())))

    def _write_part(self, table: pa.Table) -> None:
        files = self._part_files()
        n = int(files[-1].stem.split("-")[1]) + 1 if files else 0
        final = self.parts / f"part-{n:06d}.parquet"
        tmp = final.with_suffix(".tmp")
        _write_synced(table, tmp)
        os.replace(tmp, final)

    # -- appending --------------------------------------------------------------------------

    def append(self, rows: Iterable[dict[str, Any]]) -> None:
        """Write ``rows`` to the journal at once, and to a Parquet part when one is due."""
        assert self._writer is not None and self._fh is not None, "use RecordStore in a with"
        names = self.schema.names
        for row in rows:
            key = tuple(row[k] for k in KEY)
            if key in self.done:
                raise IapfError(f"episode {key} is recorded twice")
            self.done.add(key)
            self._writer.writerow([_cell(row.get(n)) for n in names])
            self._pending.append(row)
        self._fh.flush()
        due = time.monotonic() - self._last_part >= PART_SECONDS
        if len(self._pending) >= PART_ROWS or (self._pending and due):
            self.flush_parts()

    def flush_parts(self) -> None:
        if self._pending:
            self._write_part(pa.Table.from_pylist(self._pending, schema=self.schema))
            self._pending = []
        self._last_part = time.monotonic()

    def __exit__(self, *exc: object) -> None:
        if self._fh is not None:
            self._fh.flush()
            os.fsync(self._fh.fileno())
            self._fh.close()
            self._fh = None
        if len(self._part_files()) + bool(self._pending) > 1:
            self._pending = []  # in the journal: the compacted part is built from it
            self._compact()
        else:
            self.flush_parts()

    # -- compaction: the parts of one run become one file ------------------------------------

    def _compact(self) -> None:
        """Rebuild the Parquet dataset as one part from the journal, then swap folders.

        Each step leaves a state that :meth:`_finish_compaction` completes or undoes."""
        new, old = self._sibling(".new"), self._sibling(".old")
        shutil.rmtree(new, ignore_errors=True)
        new.mkdir()
        _write_synced(_read_csv(self.csv_path, self.schema), new / "part-000000.parquet")
        os.replace(self.parts, old)
        os.replace(new, self.parts)
        shutil.rmtree(old, ignore_errors=True)

    def _sibling(self, suffix: str) -> Path:
        return self.parts.with_name(self.parts.name + suffix)

    def _finish_compaction(self) -> None:
        new, old = self._sibling(".new"), self._sibling(".old")
        if new.exists():
            if self.parts.exists():  # stopped before the swap: the old parts are whole
                shutil.rmtree(new)
            else:  # stopped between the two renames: the new part is whole
                os.replace(new, self.parts)
        shutil.rmtree(old, ignore_errors=True)


def _regular(path: Path) -> None:
    """A records file must be a regular file (not a FIFO a read would wait on for ever, nor
    ``/dev/zero``) of at most :data:`iapf.limits.MAX_RECORDS_BYTES`."""
    from .. import limits
    from ..io.reading import not_a_regular_file

    problem = not_a_regular_file(path)
    if problem is not None:
        raise IapfError(f"{path}: records file {problem}")
    size = path.stat().st_size
    if size > limits.MAX_RECORDS_BYTES:
        raise IapfError(
            f"{path}: records file of {size:,} bytes exceeds the limit of "
            f"{limits.MAX_RECORDS_BYTES:,} bytes (iapf.limits.MAX_RECORDS_BYTES)"
        )


def _whole_lines(path: Path) -> int:
    """Bytes of ``path`` up to the end of its last whole line: a last line without its newline
    was cut short by a kill (a journal's rows are written whole, newline included). The
    whole file when it holds no newline at all (a header alone)."""
    size = path.stat().st_size
    with open(path, "rb") as fh:
        if size == 0 or (fh.seek(size - 1), fh.read(1))[1] == b"\n":
            return size
        end, chunk = size, 1 << 16
        while end > 0:
            start = max(0, end - chunk)
            fh.seek(start)
            at = fh.read(end - start).rfind(b"\n")
            if at >= 0:
                return start + at + 1
            end = start
    return size


def _read_records_csv(
    path: Path, types: dict[str, pa.DataType] | None = None, notes: list[str] | None = None
) -> pa.Table:
    """A records CSV with the columns typed by ``types``; by default the standard columns
    as the schema says and the ``param.*`` columns as pyarrow infers them. A last line cut
    short (a killed run's) is dropped, as a resumed run drops it, and said in ``notes``."""
    _regular(path)
    whole = _whole_lines(path)
    source: Any = path
    if whole < path.stat().st_size:
        source = pa.BufferReader(pa.memory_map(str(path)).read_buffer().slice(0, whole))
        if notes is not None:
            notes.append(f"{path}: dropped its last line, cut short (a killed run's)")
    if types is None:
        known = dict(_HEAD + _TAIL + _DRIVE_TAIL)
        try:
            with open(path, newline="", encoding="utf-8") as fh:
                header = next(csv.reader(fh), [])
        except (UnicodeDecodeError, csv.Error) as exc:
            raise IapfError(f"{path}: not a records CSV: {exc}") from None
        types = {n: known[n] for n in header if n in known}
    opts = pa_csv.ConvertOptions(column_types=types, null_values=[""], strings_can_be_null=True)
    table = pa_csv.read_csv(source, convert_options=opts)
    if "params" in table.column_names:
        # "" is null in the CSV text: the parameter text of the defaults is "", not null
        i = table.schema.get_field_index("params")
        table = table.set_column(i, "params", pc.fill_null(table.column("params"), ""))
    return table


def load_records(path: str | Path, *, notes: list[str] | None = None) -> pa.Table:
    """All records of a results folder or of one ``.csv`` / ``.parquet`` file (or Parquet
    dataset folder), as a pyarrow Table.

    A results folder is read from its CSV journal, which holds every record the moment it
    is written (the Parquet parts follow in batches): a running or killed run's folder
    gives everything recorded so far; a last line that a kill cut short is dropped (as a
    resumed run drops it), and a line saying so is appended to ``notes`` when given."""
    p = Path(path)
    if p.is_dir() and ((p / CSV_NAME).exists() or (p / CSV_NAME).is_symlink()):
        p = p / CSV_NAME
    elif p.is_dir() and (p / PARQUET_NAME).is_dir():
        p = p / PARQUET_NAME
    if not (p.exists() or p.is_symlink()):
        raise IapfError(f"{path}: no such results folder or file")
    try:
        if p.suffix == ".csv":  # a records CSV (a folder of that name is refused as such)
            return _spelled_now(_read_records_csv(p, notes=notes))
        if p.is_dir():
            files = sorted(p.glob("part-*.parquet"))
            if not files:
                raise IapfError(f"{p}: holds no Parquet parts")
            for f in files:
                _regular(f)
            return _spelled_now(pa.concat_tables([pq.read_table(f) for f in files]))
        if p.suffix == ".parquet":
            _regular(p)
            return _spelled_now(pq.read_table(p))
    except (pa.ArrowInvalid, OSError, UnicodeDecodeError) as exc:
        raise IapfError(f"{p}: cannot read records: {exc}") from None
    raise IapfError(f"{path}: expected a results folder, a .csv or a .parquet file")


OLD_SPELLINGS = {s.value.replace("_", " "): s.value for s in Status if "_" in s.value}
"""The statuses as records before 0.2 spelled them ("no path"), and as they are now."""


def _spelled_now(table: pa.Table) -> pa.Table:
    """``table`` with the old spellings of its statuses replaced by today's, so that the
    records of an older run are summarised (and resumed) as those of a new one."""
    if "status" not in table.column_names:
        return table
    i = table.column_names.index("status")
    column = table.column(i)
    if not pa.types.is_string(column.type):
        return table
    old = pc.is_in(column, value_set=pa.array(list(OLD_SPELLINGS)))
    if not pc.any(old).as_py():
        return table
    values = [OLD_SPELLINGS.get(v, v) if v is not None else None for v in column.to_pylist()]
    return table.set_column(i, table.field(i), pa.array(values, type=column.type))
