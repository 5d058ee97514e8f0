"""Running an experiment into a results folder, resuming whatever an earlier run left.

The folder holds ``manifest.json`` (the design and a digest of its episode list),
``records.csv`` and ``records.parquet/``. Running the same design into the same folder
again runs only the episodes that have no record yet; a different design is refused.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import socket
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import IapfError, exit_status, sigterm_interrupts
from ..io.files import file_in_the_way, write_json
from .design import Design
from .executors import Executor
from .records import RecordStore, schema_for
from .suites import Problem
from .worker import git_revision

__all__ = ["run_experiment", "RunReport", "Interrupted", "MANIFEST"]

MANIFEST = "manifest.json"
LOCK = ".lock"


class Interrupted(Exception):
    """The run was stopped (Ctrl-C or SIGTERM) after recording ``report.recorded``;
    ``status`` is the exit status it calls for (130, or 143 after SIGTERM).

    Examples
    --------
    >>> stop = Interrupted(RunReport("results", total=10, already=2, recorded=3))
    >>> stop.report.recorded, str(stop), stop.status
    (3, 'interrupted', 130)
    """

    def __init__(self, report: RunReport, status: int = 130) -> None:
        super().__init__("interrupted")
        self.report = report
        self.status = status


@dataclass
class RunReport:
    """What one invocation did.

    Examples
    --------
    >>> RunReport("results", total=10, already=4, recorded=6, seconds=2.0).episodes_per_second
    3.0
    """

    folder: str
    total: int
    already: int
    recorded: int = 0
    seconds: float = 0.0
    executor: str = ""
    workers: int = 1
    statuses: Counter[str] = field(default_factory=Counter)

    @property
    def episodes_per_second(self) -> float:
        return self.recorded / self.seconds if self.seconds > 0 else float("nan")

    @property
    def complete(self) -> bool:
        return self.already + self.recorded == self.total

    def as_dict(self) -> dict[str, Any]:
        return {
            "folder": self.folder,
            "episodes": self.total,
            "already_recorded": self.already,
            "recorded": self.recorded,
            "complete": self.complete,
            "seconds": self.seconds,
            "episodes_per_second": self.episodes_per_second,
            "executor": self.executor,
            "workers": self.workers,
            "statuses": dict(sorted(self.statuses.items())),
        }


def _digest(keys: Iterable[str]) -> str:
    """The SHA-256 of the episodes' keys (``repr(ep.key)``), one after the other."""
    h = hashlib.sha256()
    it = iter(keys)
    for batch in iter(lambda: list(itertools.islice(it, 4096)), []):
        h.update("".join(batch).encode())
    return h.hexdigest()


def _check_manifest(
    folder: Path,
    design: Design,
    problems: Sequence[Problem],
    total: int,
    notify: Callable[[str], None],
) -> None:
    from .. import __version__

    path = folder / MANIFEST
    revision = git_revision()
    digest = _digest(design.key_texts(problems))
    wanted = {"design": design.as_dict(), "episodes": total, "digest": digest}
    if not path.exists():
        if (folder / "records.csv").exists():
            raise IapfError(f"{folder}: holds records but no {MANIFEST}; use another folder")
        write_json(
            path,
            {
                **wanted,
                "iapf": __version__,
                "git_revision": revision,
                "created": time.strftime("%FT%T%z"),
            },
        )
        return
    from .. import limits
    from ..io.reading import read_text

    try:
        have = json.loads(read_text(path, limits.MAX_TEXT_BYTES, "manifest"))
    except (json.JSONDecodeError, RecursionError) as exc:
        raise IapfError(f"{path}: cannot read: {exc}") from None
    if not isinstance(have, dict) or not isinstance(have.get("design"), dict):
        raise IapfError(f"{path}: not a manifest of iapf bench run (no design table)")
    theirs = have["design"]
    ours = json.loads(json.dumps(wanted["design"]))
    if theirs != ours:
        diff = [k for k in ours if theirs.get(k) != ours[k]]
        raise IapfError(
            f"{folder} holds another experiment (its {', '.join(diff) or 'design'} differ "
            f"from this one's); give another --out, or the same options to resume it"
        )
    if have.get("digest") != wanted["digest"]:
        raise IapfError(
            f"{folder}: the suites changed since the run started ({have.get('episodes')} "
            f"episodes then, {total} now); give another --out"
        )
    if have.get("git_revision", revision) != revision:
        notify(
            f"note: {folder} was started by iapf at revision {have['git_revision']}; this run "
            f"is {revision} (each record names its own revision)"
        )


@contextmanager
def _locked(folder: Path) -> Iterator[None]:
    """Hold ``folder``'s lock for the run: a second run into it is refused at once."""
    import fcntl

    from ..io.reading import not_a_regular_file

    path = folder / LOCK
    for name in (LOCK, MANIFEST):  # a FIFO there would block the open for ever
        problem = not_a_regular_file(folder / name)
        if problem not in (None, "does not exist"):
            raise IapfError(f"{folder / name}: {problem}; use another --out")
    fh = open(path, "a+", encoding="utf-8")  # noqa: SIM115
    try:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.seek(0)
            who = fh.read().strip() or "another process"
            raise IapfError(
                f"{folder} is in use by another iapf bench run ({who}); wait for it to end, "
                "or give another --out"
            ) from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()} on {socket.gethostname()}\n")
        fh.flush()
        yield
    finally:
        fh.close()


def _bar(total: int, initial: int, show: bool | None) -> Any:
    if show is None:
        show = sys.stderr.isatty()
    if not show:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="ep", desc="episodes", dynamic_ncols=True)


def run_experiment(
    design: Design,
    folder: str | Path,
    executor: Executor,
    *,
    notify: Callable[[str], None] | None = None,
    progress: bool | None = None,
    retry_errors: bool = False,
) -> RunReport:
    """Run the episodes of ``design`` that ``folder`` has no record of, appending records.

    ``notify`` receives messages (a worker died); ``progress`` shows a bar with an ETA on
    stderr (``None``: when stderr is a terminal). Raises :class:`Interrupted` on Ctrl-C or
    SIGTERM, after the records so far are safely written. With ``retry_errors`` the
    episodes recorded with status ``error`` run again (their records are replaced).
    """
    folder = Path(folder)
    problems = design.problems()
    total = design.count(problems)
    schema = schema_for(design.grid, drive=design.drive)
    if (file := file_in_the_way(folder)) is not None:
        what = "exists and is not a folder" if file == folder else f"{file} is not a folder"
        raise IapfError(f"--out {folder}: {what}")
    folder.mkdir(parents=True, exist_ok=True)
    bar = None

    def say(msg: str) -> None:
        if bar is not None:
            bar.write(msg, file=sys.stderr)
        elif notify is not None:
            notify(msg)
        else:
            print(msg, file=sys.stderr)

    with _locked(folder):
        _check_manifest(folder, design, problems, total, say)
        with RecordStore(folder, schema, retry_errors=retry_errors) as store:
            if store.dropped:
                say(f"{store.dropped} episodes recorded as errors run again")
            if len(store.done) != store.done.below(total):
                raise IapfError(f"{folder}: holds records of episodes this design does not have")
            already = len(store.done)
            done = store.done
            pending = (ep for ep in design.iter_episodes(problems) if ep.index not in done)
            report = RunReport(
                str(folder), total, already, executor=executor.name, workers=executor.workers
            )
            bar = _bar(total, report.already, progress)
            t0 = time.perf_counter()
            try:
                with sigterm_interrupts():
                    left = total - already
                    for rows in executor.run(pending, say, total=left) if left else ():
                        store.append(rows)
                        report.recorded += len(rows)
                        report.statuses.update(r["status"] for r in rows)
                        if bar is not None:
                            bar.update(len(rows))
            except KeyboardInterrupt as stop:
                report.seconds = time.perf_counter() - t0
                executor.close()
                raise Interrupted(report, exit_status(stop)) from None
            finally:
                if bar is not None:
                    bar.close()
            report.seconds = time.perf_counter() - t0
    return report
