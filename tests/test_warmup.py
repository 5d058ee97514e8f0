"""Compiling ahead (``iapf compile``) and the notice a first run prints while it compiles."""

from __future__ import annotations

import io
import json
import time

import numba

from iapf.cli import main
from iapf.warmup import compile_notice, kernel_signatures


def _fresh_kernel():
    # a new function object each call: numba compiles it on its first call
    @numba.njit(cache=False)
    def kernel(x):
        return x * 2.0 + 1.0

    return kernel


def test_the_notice_comes_once_when_compiling_passes_the_threshold():
    out = io.StringIO()
    with compile_notice(out, after=0.0):
        _fresh_kernel()(1.0)
        time.sleep(0.05)  # the notice is printed by a timer thread
        _fresh_kernel()(2.0)
        time.sleep(0.05)
    assert out.getvalue().count("compiling the planner's kernels (first run only") == 1


def test_no_notice_when_compiling_is_short_or_absent():
    out = io.StringIO()
    with compile_notice(out, after=30.0):
        _fresh_kernel()(1.0)
    with compile_notice(out, after=0.0):
        time.sleep(0.05)  # nothing compiles
    assert out.getvalue() == ""


def test_compile_command_reports_its_time(capsys):
    assert main(["compile", "--json"]) == 0
    seconds = json.loads(capsys.readouterr().out)["seconds"]
    assert seconds >= 0.0
    assert main(["compile"]) == 0
    assert "compiled every kernel in" in capsys.readouterr().out


def _added(before: dict[str, set[str]], after: dict[str, set[str]]) -> dict[str, list[str]]:
    new = {k: sorted(v - before.get(k, set())) for k, v in after.items()}
    return {k: v for k, v in new.items() if v}


def test_iapf_compile_fills_every_kernel_the_first_commands_run(capsys):
    # the parts of iapf compile for the default controller and robot kind: after them a
    # plan and drives (walls only; people; the Jackal's polygon) add no specialisation of
    # any kernel, so after iapf compile they compile nothing (not timed: the inventory)
    from iapf.cli.compiling import compile_part

    compile_part("offline")
    compile_part("drive:iapf:unicycle")
    before = kernel_signatures()
    assert len(before) > 50
    assert main(["plan", "--scenario", "indoor", "--json"]) == 0
    assert main(["drive", "--scenario", "indoor-box", "--set", "drive.time_limit=8"]) == 1
    argv = ["drive", "--scenario", "corridor-people", "--set", "drive.time_limit=3"]
    assert main(argv) == 1
    argv = ["drive", "--scenario", "indoor-box", "--robot", "jackal", "--set", "drive.time_limit=3"]
    assert main(argv) == 1  # a polygon footprint
    capsys.readouterr()
    assert _added(before, kernel_signatures()) == {}


def test_compile_parts_cover_every_controller_and_robot_kind():
    from iapf.cli.compiling import compile_parts
    from iapf.online.controllers import CONTROLLERS
    from iapf.online.robot import KINDS

    parts = compile_parts()
    assert parts[0] == "offline"
    assert sorted(parts[1:]) == sorted(f"drive:{c}:{k}" for c in CONTROLLERS for k in KINDS)


_ONE_PROCESS = """
import json, sys
from iapf.cli import main
from iapf.warmup import kernel_signatures
main(["plan", "--scenario", "indoor", "--json"])
main(["drive", "--scenario", "indoor-box", "--set", "drive.time_limit=4"])
sys.stdout.flush()
print("\\nSIGNATURES " + json.dumps({k: sorted(v) for k, v in kernel_signatures().items()}))
"""


def test_a_plan_and_a_drive_compile_each_kernel_once():
    # in a process of their own (other tests call kernels from Python with other arrays):
    # numba compiles a kernel again for each literal argument, each int32/int64 or
    # read-only/writable variant it meets; a plan and a drive meet one of each kernel
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-c", _ONE_PROCESS], capture_output=True, text=True, check=True
    )
    line = done.stdout.rsplit("\nSIGNATURES ", 1)[1]
    sigs = json.loads(line)
    assert len(sigs) > 50
    assert {k: v for k, v in sigs.items() if len(v) > 1} == {}
