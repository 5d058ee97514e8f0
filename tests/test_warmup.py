"""Compiling ahead (``iapf compile``) and the notice a first run prints while it compiles."""

from __future__ import annotations

import io
import json
import time

import numba

from iapf.cli import main
from iapf.warmup import compile_notice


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
