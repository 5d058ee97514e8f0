"""Ctrl-C and SIGTERM during a drive with people: ``iapf: interrupted``, exit 130 or 143,
no traceback (a signal inside a compiled kernel comes back as a SystemError)."""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

SRC = str(Path(__file__).resolve().parents[2] / "src")
DRIVE = [sys.executable, "-m", "iapf.cli", "drive", "--scenario", "lab-crowd"]
PEOPLE = ["--pedestrians", "60"]


def _ctrl_c_as_a_shell_delivers_it() -> None:
    """The child's SIGINT at its default, as a terminal's process starts: a test process
    that inherited SIGINT ignored or blocked would pass that on to the drive."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}


@pytest.fixture(scope="module")
def startup_cpu() -> float:
    """The CPU seconds of a whole short drive: a long one past them is driving."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([*DRIVE, "--set", "drive.time_limit=0.05"], env=_env(), capture_output=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)


@pytest.mark.parametrize(("sig", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_during_a_drive_with_people_stops_it_cleanly(startup_cpu, sig, status):
    proc = subprocess.Popen(
        [*DRIVE, *PEOPLE, "--set", "drive.time_limit=600"],
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_ctrl_c_as_a_shell_delivers_it,
    )
    ps = psutil.Process(proc.pid)
    while proc.poll() is None:  # wait until it is well into the drive (people moving)
        cpu = ps.cpu_times()
        if cpu.user + cpu.system > startup_cpu + 0.5:
            break
        time.sleep(0.05)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=120)
    assert (proc.returncode, err, out) == (status, "iapf: interrupted\n", "")


def test_main_leaves_the_callers_sigterm_handler_as_it_was(capsys):
    from iapf.cli import main

    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    assert main(["drive", "--scenario", "u-trap", "--set", "drive.time_limit=0.1"]) == 1
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL

    def mine(signum, frame):  # an embedding program's own handler is kept
        pass

    old = signal.signal(signal.SIGTERM, mine)
    try:
        assert main(["drive", "--scenario", "u-trap", "--set", "drive.time_limit=0.1"]) == 1
        assert signal.getsignal(signal.SIGTERM) is mine
    finally:
        signal.signal(signal.SIGTERM, old)
    capsys.readouterr()
