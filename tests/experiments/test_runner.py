"""Experiments run for real: the command line killed (kill -9, Ctrl-C), workers killed,
the same suite on a Dask LocalCluster; the records must come out complete, each once, and
the same as an uninterrupted run in one process."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from iapf.cli import main
from iapf.experiments import Design, InProcess, load_records, run_experiment
from iapf.experiments.records import CSV_NAME, KEY, VOLATILE

SUITES = ("builtin", "floors:seeds=0-39")
METHODS = "apf,iapf"


def stable(table):
    return table.sort_by("episode").drop_columns(list(VOLATILE))


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    folder = tmp_path_factory.mktemp("reference")
    d = Design(SUITES, methods=tuple(METHODS.split(",")))
    run_experiment(d, folder, InProcess(), progress=False)
    return stable(load_records(folder))


def command(out: Path, *extra: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "iapf.cli",
        "bench",
        "run",
        *SUITES,
        "--methods",
        METHODS,
        "--out",
        str(out),
        "--progress",
        "off",
        *extra,
    ]


def rows(out: Path) -> int:
    try:
        with open(out / CSV_NAME, "rb") as fh:
            return max(fh.read().count(b"\n") - 1, 0)
    except FileNotFoundError:
        return 0


def _ctrl_c_as_a_shell_delivers_it() -> None:
    """The child's SIGINT at its default and unblocked, as a terminal's process starts."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def start_and_wait(cmd: list[str], out: Path, at_least: int) -> subprocess.Popen[str]:
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_ctrl_c_as_a_shell_delivers_it,
    )
    deadline = time.monotonic() + 120
    while rows(out) < at_least:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the run recorded nothing in 120 s"
        time.sleep(0.005)
    return proc


def check_complete(out: Path, reference) -> None:
    table = load_records(out)
    keys = [tuple(r[k] for k in KEY) for r in table.to_pylist()]
    assert len(keys) == len(set(keys)) == reference.num_rows  # nothing lost, nothing twice
    assert stable(table).equals(reference)
    journal = load_records(out / CSV_NAME).cast(table.schema)
    assert stable(journal).equals(reference)


def test_a_run_killed_with_sigkill_resumes_with_nothing_lost_or_twice(tmp_path, reference):
    out = tmp_path / "run"
    for at_least in (5, 40):  # killed twice, at different places
        proc = start_and_wait(command(out, "--workers", "1", "--chunk", "1"), out, at_least)
        children = psutil.Process(proc.pid).children(recursive=True)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        assert proc.returncode == -signal.SIGKILL
        # the worker processes end with the run
        _, alive = psutil.wait_procs(children, timeout=30)
        assert not alive
        assert rows(out) < reference.num_rows
    done = subprocess.run(command(out, "--workers", "1"), capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "were recorded before" in done.stdout
    check_complete(out, reference)


def test_ctrl_c_stops_cleanly_and_the_same_command_resumes(tmp_path, reference):
    out = tmp_path / "run"
    proc = start_and_wait(command(out, "--workers", "2", "--chunk", "1"), out, 3)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert "Traceback" not in err
    assert f"episodes are recorded in {out}; run the same command to resume" in err
    # what was recorded is in both forms already
    partial = load_records(out)
    assert partial.num_rows == rows(out) < reference.num_rows
    done = subprocess.run(command(out, "--workers", "2", "--json"), capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["already_recorded"] == partial.num_rows and report["complete"]
    check_complete(out, reference)


def test_sigterm_stops_cleanly_with_exit_143(tmp_path):
    out = tmp_path / "run"
    proc = start_and_wait(command(out, "--workers", "1", "--chunk", "1"), out, 5)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143 and "Traceback" not in err, err
    assert f"episodes are recorded in {out}; run the same command to resume" in err


def test_a_killed_worker_is_reported_and_the_run_goes_on(tmp_path, reference):
    out = tmp_path / "run"
    proc = start_and_wait(command(out, "--workers", "2", "--chunk", "2"), out, 10)
    driver = psutil.Process(proc.pid)
    # the pool's workers are the fork server's children
    workers = [p for c in driver.children() for p in c.children()]
    assert len(workers) == 2
    workers[0].send_signal(signal.SIGKILL)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert f"a worker process died (process {workers[0].pid} (signal 9))" in err
    assert "the run goes on" in err
    check_complete(out, reference)  # the lost episodes ran again: no error records


def test_progress_bar_shows_the_rate_and_the_time_left(tmp_path):
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "iapf.cli",
            "bench",
            "run",
            "builtin",
            "--out",
            str(tmp_path),
            "--workers",
            "0",
            "--progress",
            "on",
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    assert "episodes: 100%" in res.stderr and "12/12" in res.stderr and "ep/s]" in res.stderr
    assert "<00:00" in res.stderr  # the ETA


def test_the_records_are_the_same_on_a_dask_cluster(tmp_path, reference, capsys, dask_scheduler):
    from distributed import Client

    out = tmp_path / "dask"
    args = [
        "bench",
        "run",
        *SUITES,
        "--methods",
        METHODS,
        "--out",
        str(out),
        "--scheduler",
        dask_scheduler,
        "--progress",
        "off",
        "--json",
    ]
    assert main(args) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["executor"] == "dask" and report["workers"] == 2 and report["complete"]
    check_complete(out, reference)
    hosts = set(load_records(out).column("worker").to_pylist())
    with Client(dask_scheduler) as client:
        pids = set(client.run(os.getpid).values())
    assert {int(w.rsplit(":", 1)[1]) for w in hosts} <= pids


def test_a_dask_worker_killed_mid_run_is_reported_and_the_run_goes_on(tmp_path, reference):
    import threading

    from distributed import Client, LocalCluster

    from iapf.experiments import DaskCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        with Client(cluster.scheduler_address) as client:
            pids = list(client.run(os.getpid).values())
        out = tmp_path / "dask"

        def kill_one() -> None:
            while rows(out) < 10:
                time.sleep(0.005)
            os.kill(pids[0], signal.SIGKILL)

        killer = threading.Thread(target=kill_one, daemon=True)
        killer.start()
        messages: list[str] = []
        ex = DaskCluster(cluster.scheduler_address, chunk=1)
        d = Design(SUITES, methods=tuple(METHODS.split(",")))
        report = run_experiment(d, out, ex, notify=messages.append, progress=False)
        ex.close()
        killer.join(timeout=5)
    assert report.complete
    check_complete(out, reference)
    assert any("left the cluster" in m for m in messages), messages


def test_bad_executor_options_are_one_clear_line(tmp_path, capsys, monkeypatch):
    # a refused port is retried until the connection's time-out: 1 s of it is enough here
    monkeypatch.setattr("iapf.experiments.executors.CONNECT_SECONDS", 1)
    base = ["bench", "run", "builtin", "--out", str(tmp_path / "x")]
    for extra, message in (
        (["--workers", "-1"], "--workers must be >= 0"),
        (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "exclude each other"),
        (["--chunk", "0"], "--chunk must be >= 1"),
        (["--scheduler", "tcp://127.0.0.1:9"], "cannot reach a Dask scheduler at tcp://127.0"),
    ):
        assert main(base + extra) == 2
        err = capsys.readouterr().err
        assert message in err and len(err.strip().splitlines()) == 1, err


def test_a_different_design_in_the_same_folder_is_refused(tmp_path, capsys):
    out = str(tmp_path / "x")
    assert main(["bench", "run", "builtin:wall", "--out", out, "--workers", "0"]) == 0
    assert (
        main(["bench", "run", "builtin:wall", "--out", out, "--workers", "0", "--grid", "eta=4"])
        == 2
    )
    err = capsys.readouterr().err
    assert "holds another experiment (its grid differ" in err


def test_a_server_that_is_not_dask_is_one_clear_error(tmp_path, capsys):
    import socket
    import threading

    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()
    port = server.getsockname()[1]

    def answer_garbage() -> None:
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            conn.sendall(b"\xff" * 64)

    threading.Thread(target=answer_garbage, daemon=True).start()
    try:
        args = [
            "bench",
            "run",
            "builtin",
            "--out",
            str(tmp_path / "x"),
            "--scheduler",
            f"tcp://127.0.0.1:{port}",
        ]
        assert main(args) == 2
    finally:
        server.close()
    err = capsys.readouterr().err
    assert "cannot reach a Dask scheduler at tcp://127.0.0.1" in err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "x").exists()


def test_suites_may_follow_the_grid(tmp_path, capsys):
    out = str(tmp_path / "x")
    assert (
        main(
            [
                "bench",
                "run",
                "--grid",
                "eta=4,8",
                "builtin:wall",
                "--out",
                out,
                "--workers",
                "0",
                "--json",
            ]
        )
        == 0
    )
    assert json.loads(capsys.readouterr().out)["episodes"] == 4  # 2 methods x 2 eta values


def test_an_episode_that_kills_every_dask_worker_is_recorded_and_the_run_goes_on(tmp_path):
    import cloudpickle
    from distributed import Client, LocalCluster

    from iapf.experiments import DaskCluster
    from iapf.experiments.executors import DIED

    from . import dask_deadly

    cloudpickle.register_pickle_by_value(dask_deadly)
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        with Client(cluster.scheduler_address) as client:
            client.register_plugin(dask_deadly.Deadly())
        messages: list[str] = []
        ex = DaskCluster(cluster.scheduler_address, chunk=3)
        d = Design(("builtin",), methods=("apf", "iapf"))
        report = run_experiment(d, tmp_path, ex, notify=messages.append, progress=False)
        ex.close()
    assert report.complete and report.statuses["error"] == 1
    rows = {(r["scenario"], r["method"]): r for r in load_records(tmp_path).to_pylist()}
    assert rows[("wall", "iapf")]["status"] == "error"
    assert rows[("wall", "iapf")]["error"].startswith(DIED)
    assert rows[("u-trap", "iapf")]["status"] == "reached"  # its chunk-mates ran again
    assert any("they run again one at a time" in m for m in messages)
    assert any("episode 5 (wall, iapf); recorded as an error" in m for m in messages)
