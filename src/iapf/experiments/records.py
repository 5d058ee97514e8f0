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

A store knows its episodes by their index in the design (the ``episode`` column; the
manifest's digest pins the design, so an index names one episode): opening one reads that
column alone, keeps one bit per episode, and every pass over the journal (recovery,
compaction) streams it in batches, so a folder of a million records opens in seconds and
in a few megabytes.
"""

from __future__ import annotations

import csv
import io
import math
import os
import shutil
import time
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq
from numpy.typing import NDArray

from ..errors import IapfError
from ..status import Status

__all__ = [
    "RecordStore",
    "EpisodeSet",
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
    ("min_clearance_moving", pa.float64()),  # the minimum separation from people, m
    ("discomfort_steps", pa.int64()),  # steps with a person within 0.2 m, edge to edge
    ("discomfort", pa.float64()),  # discomfort_steps / steps: the discomfort frequency
    ("replans", pa.int64()),
    ("steps", pa.int64()),  # control steps
    ("mean_abs_accel", pa.float64()),
    ("mean_abs_alpha", pa.float64()),
    ("people", pa.int64()),
    ("known", pa.string()),  # what the robot knew at the start: map or none
    ("protocol", pa.string()),  # barn, floor, crowdnav or scenario
    ("perception", pa.string()),  # how the controller learnt of the people: laser, oracle
    ("track_position_error", pa.float64()),  # metres, tracks matched to true people
    ("track_velocity_error", pa.float64()),  # m/s
    ("track_recall", pa.float64()),  # the share of people in view who were tracked
    ("track_false", pa.float64()),  # tracks matched to no one, per control step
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


def _write_synced(rows: pa.Table | Iterable[pa.Table], path: Path, schema: pa.Schema) -> None:
    """Write ``rows`` (a table, or tables streamed one at a time) as Parquet to ``path``
    and make it durable before any rename."""
    with pq.ParquetWriter(path, schema) as writer:
        for table in [rows] if isinstance(rows, pa.Table) else rows:
            writer.write_table(table)
    with open(path, "rb") as fh:
        os.fsync(fh.fileno())


BATCH_BYTES = 1 << 22  # the journal is streamed in blocks of this many bytes (4 MB: 16 MB
# blocks took the compaction of a million records to 606 MB, 4 MB blocks to 365 MB)


class EpisodeSet:
    """A set of episode indices, a byte each (a million episodes: 1 MB).

    Examples
    --------
    >>> done = EpisodeSet()
    >>> done.add(3); done.add(10)
    >>> 3 in done, 4 in done, len(done), list(done)
    (True, False, 2, [3, 10])
    """

    def __init__(self) -> None:
        self._bits = np.zeros(1024, dtype=np.bool_)
        self._count = 0

    @classmethod
    def of(cls, indices: NDArray[np.int64]) -> EpisodeSet:
        """The set of ``indices`` (each at most once, all >= 0)."""
        out = cls()
        if len(indices):
            out._grow(int(indices.max()))
            out._bits[indices] = True
        out._count = int(out._bits.sum())  # fewer than len(indices) when one is twice
        return out

    def _grow(self, index: int) -> None:
        if index >= len(self._bits):
            bigger = np.zeros(max(2 * len(self._bits), index + 1), dtype=np.bool_)
            bigger[: len(self._bits)] = self._bits
            self._bits = bigger

    def add(self, index: int) -> None:
        self._grow(index)
        if not self._bits[index]:
            self._bits[index] = True
            self._count += 1

    def __contains__(self, index: object) -> bool:
        if not isinstance(index, int | np.integer):
            return False
        return bool(0 <= index < len(self._bits) and self._bits[index])

    def __len__(self) -> int:
        return self._count

    def __iter__(self) -> Iterator[int]:
        return iter(np.flatnonzero(self._bits).tolist())

    def below(self, n: int) -> int:
        """How many of the indices are below ``n``."""
        return int(self._bits[:n].sum())

    def overlap(self, other: EpisodeSet) -> int:
        """How many indices the two sets share."""
        n = min(len(self._bits), len(other._bits))
        return int((self._bits[:n] & other._bits[:n]).sum())

    def minus(self, other: EpisodeSet) -> NDArray[np.int64]:
        """The indices of this set that ``other`` lacks, in order."""
        mine = self._bits.copy()
        n = min(len(mine), len(other._bits))
        mine[:n] &= ~other._bits[:n]
        return np.flatnonzero(mine).astype(np.int64)


class RecordStore:
    """The records of one experiment in ``folder``: ``records.csv`` and ``records.parquet/``.

    Use as a context manager; :attr:`done` holds the episode indices already recorded when
    it opened (and those appended since).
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
        self.done = EpisodeSet()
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
        self._check_header()
        ids, status = self._journal_ids()
        if self.retry_errors:
            ids = self._drop_errors(ids, status)
        self.done = EpisodeSet.of(ids)
        if len(self.done) != len(ids):
            raise IapfError(f"{self.csv_path}: an episode is recorded twice")
        self._complete_parts(ids)
        self._fh = open(self.csv_path, "a", newline="", encoding="utf-8")  # noqa: SIM115
        self._writer = csv.writer(self._fh)
        return self

    def _foreign(self, exc: Exception) -> IapfError:
        return IapfError(f"{self.csv_path}: not a records file of this experiment: {exc}")

    def _check_header(self) -> None:
        try:
            with open(self.csv_path, newline="", encoding="utf-8") as fh:
                header = next(csv.reader(fh), [])
        except (UnicodeDecodeError, csv.Error) as exc:
            raise IapfError(
                f"{self.csv_path}: not a records file of this experiment: {exc}"
            ) from None
        if header != self.schema.names:
            raise IapfError(
                f"{self.csv_path}: its columns are not those of this experiment "
                f"(expected {len(self.schema.names)} columns starting {self.schema.names[:6]})"
            )

    def _journal_ids(self) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
        """The journal's episode indices, and which of them are ``error`` records: read by
        those two columns alone, from the Parquet parts when they hold as many rows as the
        journal has lines (a row reaches the journal before its part, so the parts then hold
        the journal's rows: a finished run's folder), else from the journal itself."""
        fast = self._ids_from_parts()
        if fast is not None:
            return fast
        ids: list[NDArray[np.int64]] = []
        errors: list[NDArray[np.bool_]] = []
        for block in self.batches(["episode", "status"]):
            episode = block.column("episode")
            if episode.null_count:
                raise IapfError(f"{self.csv_path}: a record has no episode index")
            ids.append(episode.to_numpy().astype(np.int64, copy=False))
            error = pc.equal(pc.fill_null(block.column("status"), ""), "error")
            errors.append(error.to_numpy(zero_copy_only=False).astype(np.bool_, copy=False))
        if not ids:
            return np.empty(0, np.int64), np.empty(0, np.bool_)
        out = np.concatenate(ids)
        if out.min() < 0:
            raise IapfError(f"{self.csv_path}: a record has a negative episode index")
        return out, np.concatenate(errors)

    def _ids_from_parts(self) -> tuple[NDArray[np.int64], NDArray[np.bool_]] | None:
        table = _parts_if_whole(self.folder, ["episode", "status"])
        if table is None:  # parts behind or damaged: the journal is read, the parts rebuilt
            return None
        episode = table.column("episode")
        if episode.null_count or episode.type != pa.int64():
            return None
        ids = episode.to_numpy().astype(np.int64, copy=False)
        if len(ids) and ids.min() < 0:
            return None
        error = pc.equal(pc.fill_null(table.column("status"), ""), "error")
        return ids, error.to_numpy(zero_copy_only=False).astype(np.bool_, copy=False)

    def batches(self, columns: Sequence[str] | None = None) -> Iterator[pa.Table]:
        """The journal's records in blocks (tables of a batch each), typed exactly as the
        schema says: every column, or ``columns`` alone."""
        schema = (
            self.schema if columns is None else pa.schema([self.schema.field(c) for c in columns])
        )
        opts = pa_csv.ConvertOptions(
            column_types=dict(zip(schema.names, schema.types, strict=True)),
            include_columns=None if columns is None else list(columns),
            null_values=[""],
            strings_can_be_null=True,
        )
        params = schema.get_field_index("params")
        with open(self.csv_path, "rb") as fh:  # a block must hold the header line whole
            block = max(BATCH_BYTES, 4 * len(fh.readline()))
        try:
            reader = pa_csv.open_csv(
                self.csv_path,
                read_options=pa_csv.ReadOptions(block_size=block),
                convert_options=opts,
            )
            for batch in reader:
                if batch.num_rows == 0:
                    continue
                table = pa.Table.from_batches([batch])
                if params >= 0:  # "" is null in the CSV text: the defaults' text is ""
                    table = table.set_column(
                        params, "params", pc.fill_null(table.column(params), "")
                    )
                yield table.cast(schema)
        except (pa.ArrowInvalid, OSError) as exc:
            raise IapfError(
                f"{self.csv_path}: not a records file of this experiment: {exc}"
            ) from None

    def _drop_errors(self, ids: NDArray[np.int64], error: NDArray[np.bool_]) -> NDArray[np.int64]:
        """Take the ``error`` records out of the journal (rewritten whole, then renamed) and
        out of the Parquet parts (rebuilt from it), so that those episodes run again."""
        self.dropped = int(error.sum())
        if not self.dropped:
            return ids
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
        return ids[~error]

    def _drop_cut_line(self) -> None:
        """Truncate a last line that a kill cut short (no newline at its end)."""
        whole = _whole_lines(self.csv_path)
        if whole < self.csv_path.stat().st_size:
            with open(self.csv_path, "rb+") as fh:
                fh.truncate(whole)

    def _part_files(self) -> list[Path]:
        return sorted(self.parts.glob("part-*.parquet"))

    def _complete_parts(self, ids: NDArray[np.int64]) -> None:
        """Write the rows of the journal that no Parquet part holds yet (the parts are read
        by their ``episode`` column alone, the journal streamed)."""
        files = self._part_files()
        try:
            held = [
                pq.read_table(f, columns=["episode"]).column("episode").to_numpy() for f in files
            ]
        except (pa.ArrowInvalid, OSError, KeyError):  # a damaged part: the journal has every row
            for f in files:
                f.unlink()
            held = []
        in_parts = np.concatenate(held).astype(np.int64) if held else np.empty(0, np.int64)
        journal = EpisodeSet.of(ids)
        parts = EpisodeSet.of(in_parts[in_parts >= 0])
        extra = len(parts) - parts.overlap(journal) + int((in_parts < 0).sum())
        if extra:
            raise IapfError(
                f"{self.parts}: holds {extra} records that {self.csv_path.name} does not; "
                "the folder was edited by hand"
            )
        missing = journal.minus(parts)
        if not len(missing):
            return
        wanted = pa.array(missing, pa.int64())
        rows = (b.filter(pc.is_in(b.column("episode"), value_set=wanted)) for b in self.batches())
        self._write_part(rows)

    def _write_part(self, rows: pa.Table | Iterable[pa.Table]) -> None:
        files = self._part_files()
        n = int(files[-1].stem.split("-")[1]) + 1 if files else 0
        final = self.parts / f"part-{n:06d}.parquet"
        tmp = final.with_suffix(".tmp")
        _write_synced(rows, tmp, self.schema)
        os.replace(tmp, final)

    # -- appending --------------------------------------------------------------------------

    def append(self, rows: Iterable[dict[str, Any]]) -> None:
        """Write ``rows`` to the journal at once, and to a Parquet part when one is due."""
        assert self._writer is not None and self._fh is not None, "use RecordStore in a with"
        names = self.schema.names
        for row in rows:
            index = row["episode"]
            if index in self.done:
                key = tuple(row[k] for k in KEY)
                raise IapfError(f"episode {index} {key} is recorded twice")
            self.done.add(index)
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
        _write_synced(self.batches(), new / "part-000000.parquet", self.schema)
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


def _lines(path: Path) -> int:
    """The newlines in ``path`` (its lines, when the last is whole), counted in blocks."""
    n = 0
    with open(path, "rb") as fh:
        while block := fh.read(BATCH_BYTES):
            n += block.count(b"\n")
    return n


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
    resumed run drops it), and a line saying so is appended to ``notes`` when given. When
    the parts hold as many rows as the journal has lines (a finished run's folder), the
    parts are read instead: the same rows, typed, read by columns and far faster."""
    p = Path(path)
    if p.is_dir() and ((p / CSV_NAME).exists() or (p / CSV_NAME).is_symlink()):
        whole = _parts_if_whole(p)
        if whole is not None:
            return _spelled_now(whole)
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


def _parts_if_whole(folder: Path, columns: Sequence[str] | None = None) -> pa.Table | None:
    """The records of ``folder``'s Parquet parts (every column, or ``columns``) when they
    hold every line of its journal; None when they do not or cannot be read."""
    journal, parts = folder / CSV_NAME, folder / PARQUET_NAME
    try:
        _regular(journal)
        files = sorted(parts.glob("part-*.parquet")) if parts.is_dir() else []
        if not files or _whole_lines(journal) < journal.stat().st_size:
            return None
        for f in files:
            _regular(f)
        if sum(pq.ParquetFile(f).metadata.num_rows for f in files) != _lines(journal) - 1:
            return None
        return pa.concat_tables([pq.read_table(f, columns=columns) for f in files])
    except (IapfError, pa.ArrowInvalid, OSError, KeyError):
        return None  # the journal is read, and says what is wrong with it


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
