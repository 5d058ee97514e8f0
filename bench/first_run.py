"""The first command of a fresh install: how long a new user waits, with and without
compiling ahead.

Every loop of iapf is a numba kernel, compiled on its first run and cached on disk. This
script installs the project into a new virtual environment (``pip install ROOT``, as a
user would), then times commands in new processes, each with a numba cache of its own:

- **cold**: an empty cache, as after ``pip install`` (the command compiles what it needs);
- **after iapf compile**: the cache that ``iapf compile`` fills (``make venv`` runs it);
- **warm**: the same command again with the cache it wrote.

Commands: ``iapf plan --scenario indoor`` (a shape world), ``iapf plan --map`` on a BARN
world (a ROS map, a grid world) and ``iapf demo``. Wall-clock seconds, one run each (the
first run is the thing measured); the table and ``bench/results/first_run.json``.

Usage::

    python bench/first_run.py          # about two minutes, most of it compiling
    python bench/first_run.py --venv .venv   # reuse an environment instead of a new one
"""

from __future__ import annotations

import argparse
import os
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
BARN = ROOT / "tests" / "data" / "barn" / "world_4.yaml"


def commands(out: Path) -> dict[str, list[str]]:
    return {
        "plan indoor": ["plan", "--scenario", "indoor"],
        "plan ROS map": [
            "plan",
            "--map",
            str(BARN),
            "--start=-2.25,3",
            "--goal=-2.25,13",
            "--robot-radius",
            "0.25",
        ],
        "demo": ["demo", "--out", str(out)],
    }


def timed(exe: Path, args: list[str], cache: Path) -> dict[str, Any]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "MPLBACKEND": "Agg"}
    t = time.perf_counter()
    proc = subprocess.run([str(exe), *args], env=env, capture_output=True, text=True)
    seconds = time.perf_counter() - t
    return {
        "seconds": seconds,
        "exit": proc.returncode,
        "notice": "compiling the planner's kernels" in proc.stderr,
    }


def measure(exe: Path, tmp: Path) -> dict[str, Any]:
    out: dict[str, Any] = {}
    cmds = commands(tmp / "demo")
    for name, args in cmds.items():
        cache = tmp / f"cold-{name.replace(' ', '-')}"
        cold = timed(exe, args, cache)
        warm = timed(exe, args, cache)
        out[name] = {"cold": cold, "warm": warm}
    ahead = tmp / "ahead"
    out["iapf compile"] = timed(exe, ["compile"], ahead)
    for name, args in cmds.items():
        out[name]["after_compile"] = timed(exe, args, ahead)
    return out


def install(tmp: Path) -> tuple[Path, float]:
    venv = tmp / "venv"
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    subprocess.run([str(venv / "bin" / "pip"), "install", "--quiet", str(ROOT)], check=True)
    return venv, time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--venv", type=Path, help="an environment with iapf installed already")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        if args.venv:
            venv, install_s = args.venv, None
        else:
            venv, install_s = install(tmp)
        results = measure(venv / "bin" / "iapf", tmp)
    record = {
        "machine": machine(),
        "command": " ".join(["python", *sys.argv]),
        "install_seconds": install_s,
        "results": results,
        "load": os.getloadavg(),
    }
    RESULTS.mkdir(parents=True, exist_ok=True)
    write_json(RESULTS / "first_run.json", record)
    installed = "reused" if install_s is None else f"{install_s:.1f} s"
    print(f"pip install into a new venv: {installed}; load average {os.getloadavg()[0]:.2f}")
    print(f"iapf compile (fills the cache ahead): {results['iapf compile']['seconds']:.1f} s\n")
    print(f"{'command':14} {'cold':>7} {'notice':>6} {'warm':>7} {'after compile':>13}")
    for name, r in results.items():
        if name == "iapf compile":
            continue
        print(
            f"{name:14} {r['cold']['seconds']:7.1f} {'yes' if r['cold']['notice'] else 'no':>6} "
            f"{r['warm']['seconds']:7.1f} {r['after_compile']['seconds']:13.1f}"
        )


if __name__ == "__main__":
    main()
