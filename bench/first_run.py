"""The first command of a fresh install: how long a new user waits, with and without
compiling ahead.

Every loop of iapf is a numba kernel, compiled on its first run and cached on disk. This
script installs the project into a new virtual environment (``pip install ROOT``, as a
user would), then times commands in new processes, each with a numba cache of its own:

- **cold**: an empty cache, as after ``pip install`` (the command compiles what it needs,
  and says so on stderr);
- **warm**: the same command again with the cache it wrote;
- **after iapf compile**: the cache that ``iapf compile`` fills (``make venv`` runs it),
  with the number of cache files the command still added (0: ``iapf compile`` had compiled
  every kernel it runs).

Commands: ``iapf plan --scenario indoor`` (a shape world, the offline planner) and
``iapf drive --scenario indoor-box`` (the online layer: laser, belief, replanning,
controller, simulator), and ``iapf compile`` itself, cold and warm. For each run: the wall
clock, the CPU seconds of the process (user + system: what the run costs on a shared
machine, whatever else runs beside it) and the load average just before it. One run each
(the first run is the thing measured); the table and ``bench/results/first_run.json``.

Usage::

    python bench/first_run.py                  # a new venv; about five minutes, most compiling
    python bench/first_run.py --venv .venv     # reuse an environment instead of a new one
    python bench/first_run.py --python .venv/bin/python   # iapf as that Python imports it
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from grid_search import machine

from iapf.io.files import write_json

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
NOTICE = "compiling the planner's kernels"
COMMANDS = {
    "plan indoor": ["plan", "--scenario", "indoor"],
    "drive indoor-box": ["drive", "--scenario", "indoor-box"],
}


def _cache_files(cache: Path) -> int:
    return sum(len(files) for _, _, files in os.walk(cache)) if cache.exists() else 0


def timed(iapf: list[str], args: list[str], cache: Path) -> dict[str, Any]:
    """One run of ``iapf args`` in a new process with the numba cache ``cache``."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "MPLBACKEND": "Agg"}
    load = os.getloadavg()[0]
    files = _cache_files(cache)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    proc = subprocess.run([*iapf, *args], env=env, capture_output=True, text=True)
    seconds = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {
        "seconds": seconds,
        "cpu_seconds": cpu,
        "load": load,
        "exit": proc.returncode,
        "notice": NOTICE in proc.stderr,
        "new_cache_files": _cache_files(cache) - files,
    }


def measure(iapf: list[str], tmp: Path) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, args in COMMANDS.items():
        cache = tmp / f"cold-{name.replace(' ', '-')}"
        out[name] = {"cold": timed(iapf, args, cache), "warm": timed(iapf, args, cache)}
    ahead = tmp / "ahead"
    out["iapf compile"] = {
        "cold": timed(iapf, ["compile"], ahead),
        "warm": timed(iapf, ["compile"], ahead),
    }
    for name, args in COMMANDS.items():
        out[name]["after_compile"] = timed(iapf, args, ahead)
    return out


def install(tmp: Path) -> tuple[Path, float]:
    venv = tmp / "venv"
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    subprocess.run([str(venv / "bin" / "pip"), "install", "--quiet", str(ROOT)], check=True)
    return venv, time.perf_counter() - t


def _row(name: str, r: dict[str, Any]) -> str:
    def both(x: dict[str, Any]) -> str:
        return f"{x['seconds']:6.1f} {x['cpu_seconds']:6.1f}"

    after = r.get("after_compile")
    tail = f"  {both(after)} {after['new_cache_files']:5d}" if after else ""
    notice = "yes" if r["cold"]["notice"] else "no"
    return f"{name:17} {both(r['cold'])} {notice:>6}  {both(r['warm'])}{tail}"


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    where = ap.add_mutually_exclusive_group()
    where.add_argument("--venv", type=Path, help="an environment with iapf installed already")
    where.add_argument(
        "--python", type=Path, help="a Python that imports iapf (runs python -m iapf.cli)"
    )
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        install_s: float | None = None
        if args.python:
            iapf = [str(args.python), "-m", "iapf.cli"]
        else:
            if args.venv:
                venv = args.venv
            else:
                venv, install_s = install(tmp)
            iapf = [str(venv / "bin" / "iapf")]
        start_load = os.getloadavg()
        results = measure(iapf, tmp)
    record = {
        "machine": machine(),
        "command": " ".join(["python", *sys.argv]),
        "install_seconds": install_s,
        "results": results,
        "load_start": start_load,
        "load": os.getloadavg(),
    }
    RESULTS.mkdir(parents=True, exist_ok=True)
    write_json(RESULTS / "first_run.json", record)
    installed = "reused" if install_s is None else f"{install_s:.1f} s"
    print(
        f"pip install into a new venv: {installed}; load average at the start "
        f"{start_load[0]:.2f}, at the end {os.getloadavg()[0]:.2f} ({os.cpu_count()} cores)\n"
    )
    print(f"{'':17} {'cold':>13} {'':>6}  {'warm':>13}  {'after iapf compile':>19}")
    print(
        f"{'command':17} {'wall s':>6} {'cpu s':>6} {'notice':>6}  {'wall s':>6} {'cpu s':>6}  "
        f"{'wall s':>6} {'cpu s':>6} {'files':>5}"
    )
    for name, r in results.items():
        print(_row(name, r))


if __name__ == "__main__":
    main()
