"""Where episodes run: in this process, in local worker processes, or on a Dask cluster.

Every executor takes the episodes in chunks of consecutive episodes (so that a worker
reuses the map or floor it built for the previous one) and yields lists of records as the
chunks complete, in whatever order they complete. The episodes arrive as an iterator and
are drawn from it only as workers free up, so a run of any length holds a few chunks at a
time. When a worker process dies, the
episodes it may have been running are run again, one at a time, so that an episode that
kills its worker every time is found and recorded with status ``error`` while the rest of
the run goes on.
"""

from __future__ import annotations

import itertools
import math
import multiprocessing as mp
import os
import signal
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol

from ..errors import IapfError, ParameterError
from .design import Episode
from .worker import error_record, init_worker, run_episodes

__all__ = ["Executor", "InProcess", "LocalProcesses", "DaskCluster", "chunked", "make_executor"]

Notify = Callable[[str], None]
Records = list[dict[str, Any]]
MAX_ALONE_DEATHS = 2
CONNECT_SECONDS = 5  # to reach a Dask scheduler
CLOSE_SECONDS = 3.0  # for the workers to end when a run stops
WORKER_CHECK_SECONDS = 1.0  # between looks at a Dask cluster's workers
MAX_BREAKS = 6  # pool breaks in a row with no chunk completed: the workers cannot run
DIED = "the worker process died while running this episode, every time it was tried"


def chunked(episodes: Iterable[Episode], size: int) -> Iterator[list[Episode]]:
    """``episodes`` cut into lists of ``size`` (the last may be shorter), in order, drawn
    from ``episodes`` one list at a time.

    Examples
    --------
    >>> list(chunked([0, 1, 2, 3, 4], 2))  # any iterable: episodes, here numbers
    [[0, 1], [2, 3], [4]]
    """
    it = iter(episodes)
    while chunk := list(itertools.islice(it, size)):
        yield chunk


def auto_chunk(n: int | None, workers: int) -> int:
    """About eight chunks per worker, 1 to 32 episodes each (32 when ``n`` is unknown)."""
    if n is None:
        return 32
    return max(1, min(32, math.ceil(n / (8 * max(workers, 1)))))


class Executor(Protocol):
    name: str
    workers: int

    def run(
        self, episodes: Iterable[Episode], notify: Notify, total: int | None = None
    ) -> Iterator[Records]:
        """Records of ``episodes`` (``total`` of them, when known: it sizes the chunks)."""
        ...

    def close(self) -> None: ...


class InProcess:
    """Episodes run one after the other in this process (``--workers 0``).

    Examples
    --------
    >>> InProcess().name
    'in-process'
    """

    name = "in-process"
    workers = 1

    def __init__(self, chunk: int | None = None) -> None:
        self.chunk = chunk

    def run(
        self, episodes: Iterable[Episode], notify: Notify, total: int | None = None
    ) -> Iterator[Records]:
        for c in chunked(episodes, self.chunk or 1):
            yield run_episodes(c)

    def close(self) -> None:
        pass


EXIT_CODE_WAIT = 2.0
"""Seconds to wait for the exit status of a worker that has ended (see :func:`_exit_code`)."""


def _exit_code(process: Any) -> int | None:
    """The exit status of a worker process, None while it runs.

    The broken pool's own thread reaps its workers at the same time: while it holds a dead
    worker's status and has not yet stored it, the process reads as running. So a process
    that has ended (its sentinel is ready) is asked again until its status is there."""
    from multiprocessing.connection import wait as ready

    code = process.exitcode
    if code is not None or not ready([process.sentinel], timeout=0):
        return code
    deadline = time.monotonic() + EXIT_CODE_WAIT
    while code is None and time.monotonic() < deadline:
        time.sleep(0.01)
        code = process.exitcode
    return code


class LocalProcesses:
    """A pool of ``workers`` local processes, started by a fork server (``start_method``:
    any of :func:`multiprocessing.get_all_start_methods`)."""

    name = "local processes"

    def __init__(
        self, workers: int, chunk: int | None = None, start_method: str = "forkserver"
    ) -> None:
        self.workers = workers
        self.chunk = chunk
        self.start_method = start_method
        self._pool: ProcessPoolExecutor | None = None
        self._seen: dict[int, Any] = {}

    def _new_pool(self) -> ProcessPoolExecutor:
        ctx = mp.get_context(self.start_method)
        if self.start_method == "forkserver":
            ctx.set_forkserver_preload(["iapf.experiments.worker", "iapf.planners"])
            _start_fork_server()
        return ProcessPoolExecutor(
            self.workers, mp_context=ctx, initializer=init_worker, initargs=(os.getpid(),)
        )

    def _note_processes(self) -> None:
        """Keep a handle on every worker process, so that a death can be told apart."""
        self._seen.update(getattr(self._pool, "_processes", None) or {})

    def _dead_workers(self) -> str:
        """Which worker died and how; the survivors that the broken pool then terminates
        (SIGTERM) are left out when another worker died otherwise."""
        self._note_processes()
        codes = {pid: _exit_code(p) for pid, p in sorted(self._seen.items())}
        dead = {pid: c for pid, c in codes.items() if c is not None and c != 0}
        first = {pid: c for pid, c in dead.items() if c != -signal.SIGTERM}
        text = [
            f"{pid} ({f'signal {-c}' if c < 0 else f'exit code {c}'})"
            for pid, c in (first or dead).items()
        ]
        return f" (process {', '.join(text)})" if text else ""

    def _pool_works(self) -> bool:
        """Whether a worker of the (new) pool can run a trivial task."""
        assert self._pool is not None
        try:
            self._pool.submit(os.getpid).result(timeout=120)
            return True
        except Exception:
            self._restart_pool()
            return False

    def _restart_pool(self) -> None:
        assert self._pool is not None
        self._pool.shutdown(wait=True, cancel_futures=True)
        self._seen.clear()
        self._pool = self._new_pool()

    def run(
        self, episodes: Iterable[Episode], notify: Notify, total: int | None = None
    ) -> Iterator[Records]:
        size = self.chunk or auto_chunk(total, self.workers)
        fresh = chunked(episodes, size)
        queue: deque[list[Episode]] = deque()  # chunks drawn from ``fresh`` not yet sent
        suspects: deque[Episode] = deque()
        alone_deaths: dict[int, int] = {}  # episode index -> deaths while it ran by itself
        inflight: dict[Future[Records], list[Episode]] = {}
        breaks = 0  # pool breaks since the last chunk that completed
        self._pool = self._new_pool()
        while True:
            if not queue and not suspects and len(inflight) < 2 * self.workers:
                queue.extend(itertools.islice(fresh, 2 * self.workers - len(inflight)))
            if not (queue or suspects or inflight):
                break
            alone = bool(suspects)
            lost: list[list[Episode]] = []
            try:
                if alone:  # after a death: one episode at a time, by itself, until all clear
                    ep = suspects.popleft()
                    inflight[self._pool.submit(run_episodes, [ep])] = [ep]
                else:
                    while queue and len(inflight) < 2 * self.workers:
                        c = queue.popleft()
                        inflight[self._pool.submit(run_episodes, c)] = c
            except BrokenProcessPool:  # it broke before this chunk was sent: not a suspect
                if alone:
                    suspects.appendleft(ep)
                else:
                    queue.appendleft(c)
                alone = False
                lost.append([])
            self._note_processes()
            if lost:  # take what finished before the pool broke
                done = {f for f in inflight if f.done()}
            else:
                done, _ = wait(inflight, return_when=FIRST_COMPLETED)
            for f in done:
                c = inflight.pop(f)
                try:
                    rows = f.result()
                    breaks = 0
                    yield rows
                except BrokenProcessPool:
                    lost.append(c)
                except Exception as exc:  # the chunk could not be sent or returned
                    yield [error_record(ep, f"{type(exc).__name__}: {exc}") for ep in c]
            if not lost:
                continue
            lost.extend(inflight.values())
            inflight.clear()
            who = self._dead_workers()
            breaks += 1
            if breaks >= MAX_BREAKS:
                raise IapfError(
                    f"worker processes died{who} {breaks} times in a row without finishing an "
                    "episode; stopping (the records so far are kept: run again to resume)"
                )
            self._restart_pool()
            eps = [ep for c in lost for ep in c]
            if not eps:
                notify(f"a worker process died{who}; the pool starts again")
            elif alone:
                ep = eps[0]
                alone_deaths[ep.index] = alone_deaths.get(ep.index, 0) + 1
                culprit = alone_deaths[ep.index] >= MAX_ALONE_DEATHS
                if culprit and not self._pool_works():
                    suspects.appendleft(ep)  # no worker runs at all: not this episode's doing
                    notify(f"a worker process died{who}, and a new one cannot run anything")
                elif culprit:
                    notify(
                        f"a worker process died{who} running episode {_name(ep)} by itself "
                        f"{MAX_ALONE_DEATHS} times; recorded as an error, the run goes on"
                    )
                    yield [error_record(ep, DIED)]
                else:
                    notify(f"a worker process died{who} running episode {_name(ep)}; it runs again")
                    suspects.appendleft(ep)
            else:
                notify(
                    f"a worker process died{who} while {len(eps)} episodes were running; "
                    "they run again one at a time and the run goes on"
                )
                suspects.extend(eps)
        self.close()

    def close(self) -> None:
        """Cancel what has not started; give the workers a moment to finish their chunk and
        exit (a worker still starting needs the pool's semaphores), then terminate them."""
        if self._pool is not None:
            procs = list((getattr(self._pool, "_processes", None) or {}).values())
            self._pool.shutdown(wait=False, cancel_futures=True)
            deadline = time.monotonic() + CLOSE_SECONDS
            for p in procs:
                p.join(max(deadline - time.monotonic(), 0.0))
                if p.is_alive():
                    p.terminate()
            self._pool = None


def _start_fork_server() -> None:
    """Start the fork server with Ctrl-C ignored, as its workers are: Ctrl-C is the
    driver's to handle (else the fork server prints a traceback of its own)."""
    from multiprocessing import forkserver

    try:
        old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # not the main thread: the fork server starts when needed
        return
    try:
        forkserver.ensure_running()
    finally:
        signal.signal(signal.SIGINT, old)


def _name(ep: Episode) -> str:
    return (
        f"{ep.index} ({ep.problem.name}, {ep.method}{', ' + ep.params_text if ep.params else ''})"
    )


class DaskCluster:
    """The chunks as tasks of a Dask distributed cluster at ``address`` (``tcp://HOST:PORT``).

    The workers need iapf installed and the suite's map files at the same paths.
    """

    name = "dask"

    def __init__(self, address: str, chunk: int | None = None) -> None:
        try:
            from distributed import Client
        except ImportError:
            raise ParameterError(
                "--scheduler needs Dask distributed: pip install 'iapf[dask]'"
            ) from None
        self.client = _connect(Client, address)
        self.address = address
        self.chunk = chunk
        self.workers = max(1, sum(w.get("nthreads", 1) for w in self._workers().values()))

    def _workers(self) -> dict[str, Any]:
        return dict(self.client.scheduler_info().get("workers", {}))

    def run(
        self, episodes: Iterable[Episode], notify: Notify, total: int | None = None
    ) -> Iterator[Records]:
        from distributed import as_completed
        from distributed.client import FutureCancelledError
        from distributed.scheduler import KilledWorker

        chunks = chunked(episodes, self.chunk or auto_chunk(total, self.workers))
        window = 4 * self.workers  # tasks sent ahead: the scheduler keeps every worker busy
        tasks = {
            self.client.submit(run_episodes, c, pure=False): c
            for c in itertools.islice(chunks, window)
        }
        known = set(self._workers())
        checked = time.monotonic()

        def report_departures() -> None:
            # each look is a round trip to the scheduler: at most one a second, not one a task
            nonlocal known, checked
            now = set(self._workers())
            for w in sorted(known - now):
                notify(f"Dask worker {w} left the cluster; the scheduler runs its tasks elsewhere")
            known, checked = now, time.monotonic()

        pending = as_completed(list(tasks))
        for f in pending:
            c = tasks.pop(f)
            for more in itertools.islice(chunks, max(0, window - len(tasks))):
                g = self.client.submit(run_episodes, more, pure=False)
                tasks[g] = more
                pending.add(g)
            if time.monotonic() - checked >= WORKER_CHECK_SECONDS:
                report_departures()
            try:
                yield f.result()
            except (KilledWorker, FutureCancelledError) as exc:
                if len(c) > 1:  # find the culprit: run the chunk's episodes one by one
                    notify(
                        f"Dask workers died running {len(c)} episodes ({exc}); "
                        "they run again one at a time and the run goes on"
                    )
                    for ep in c:
                        g = self.client.submit(run_episodes, [ep], pure=False)
                        tasks[g] = [ep]
                        pending.add(g)
                else:
                    notify(
                        f"Dask workers died running episode {_name(c[0])}; "
                        "recorded as an error, the run goes on"
                    )
                    yield [error_record(c[0], f"{DIED} ({exc})")]
            except Exception as exc:
                yield [error_record(ep, f"{type(exc).__name__}: {exc}") for ep in c]
        report_departures()

    def close(self) -> None:
        self.client.close()


def _connect(client_type: Any, address: str) -> Any:
    """A Dask client of the scheduler at ``address``, or one clear error within about
    ``CONNECT_SECONDS``, whatever (if anything) answers there."""
    import threading

    out: dict[str, Any] = {}

    def connect() -> None:
        try:
            out["client"] = client_type(address, timeout=f"{CONNECT_SECONDS}s")
        except BaseException as exc:  # anything: a refused port, garbage, a bad address
            out["error"] = exc

    t = threading.Thread(target=connect, daemon=True, name="iapf-dask-connect")
    t.start()
    t.join(CONNECT_SECONDS + 5)
    if "client" in out:
        return out["client"]
    why = out.get("error")
    reason = f"{type(why).__name__}: {why}" if why is not None else "no answer"
    raise ParameterError(
        f"--scheduler: cannot reach a Dask scheduler at {address} ({reason[:200]})"
    )


def make_executor(workers: int | None, scheduler: str | None, chunk: int | None) -> Executor:
    """The executor the command line asks for: Dask with ``scheduler``, else local.

    Examples
    --------
    >>> make_executor(0, None, None).name  # --workers 0: this process
    'in-process'
    >>> make_executor(2, "tcp://127.0.0.1:8786", None)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: --workers and --scheduler exclude each other: ...
    """
    if chunk is not None and chunk < 1:
        raise ParameterError(f"--chunk must be >= 1, got {chunk}")
    if scheduler:
        if workers is not None:
            raise ParameterError(
                "--workers and --scheduler exclude each other: the cluster has its own workers"
            )
        return DaskCluster(scheduler, chunk)
    if workers is None:
        workers = max(1, mp.cpu_count())
    if workers < 0:
        raise ParameterError(f"--workers must be >= 0, got {workers}")
    most = max(4, 4 * mp.cpu_count())  # each is a whole interpreter; the work is CPU-bound
    if workers > most:
        raise ParameterError(
            f"--workers is at most {most} on this machine (4 per core), got {workers}"
        )
    return InProcess(chunk) if workers == 0 else LocalProcesses(workers, chunk)
