"""Online navigation measured: BARN and crowded floors, every registered controller.

Run → store → summarise, as a user does it: each experiment is the ``iapf bench run``
command itself, timed from the outside (wall clock, and the CPU time of the command and
its worker processes), then ``iapf bench summarize`` of its records; the figures are
copied to ``bench/results/`` and everything measured goes with the machine, the load
average and the git revision to ``bench/results/navigation.json``.

- **BARN**: the 150 worlds of ``--barn`` (default ``../shared/data/barn``, or
  ``$IAPF_BARN``) x the controllers (``--methods``; default: those ``iapf bench run
  --drive`` takes, the registered ones) under BARN's protocol, on 2 local workers.
- **Crowded floors**: ``floors:seeds=0-29`` with 0, 5, 10 and 20 people (walls known,
  furniture not) x the same controllers, on 2 local workers.

Usage::

    python bench/navigation.py                  # both (BARN a few minutes, crowds longer)
    python bench/navigation.py --only barn      # one of them
    python bench/navigation.py --crowd-seeds 0-9
    python bench/navigation.py --only barn --barn-worlds evaluation   # BARN's 50 worlds
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from grid_search import machine

ROOT = Path(__file__).resolve().parents[1]
RESULTS = Path(__file__).parent / "results"
OUT = ROOT / "out" / "navigation"
IAPF = [sys.executable, "-m", "iapf.cli"]
DENSITIES = (0, 5, 10, 20)


def _tree_cpu(root: int, seen: dict[int, float]) -> None:
    """The CPU seconds (user + system) so far of ``root`` and every process below it, into
    ``seen`` by pid: polled while the command runs, because its pool's workers are not
    reaped by the command itself, so ``RUSAGE_CHILDREN`` never counts them."""
    tick = os.sysconf("SC_CLK_TCK")
    parent: dict[int, int] = {}
    cpu: dict[int, float] = {}
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            with open(f"/proc/{entry.name}/stat") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        pid = int(entry.name)
        parent[pid] = int(fields[1])
        cpu[pid] = (int(fields[11]) + int(fields[12])) / tick
    for pid, seconds in cpu.items():
        p = pid
        while p > 1 and p != root:
            p = parent.get(p, 0)
        if p == root:
            seen[pid] = max(seen.get(pid, 0.0), seconds)


def _timed(cmd: list[str]) -> tuple[int, str, str, float, float, list[float]]:
    """Run ``cmd``: exit code, stdout, stderr, wall seconds, CPU seconds of its whole
    process tree (sampled every 0.2 s: at most that much of each process's end is lost),
    and the 1-minute load average sampled while it ran."""
    seen: dict[int, float] = {}
    loads: list[float] = []
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=out, stderr=err, text=True)
        while proc.poll() is None:
            _tree_cpu(proc.pid, seen)
            loads.append(os.getloadavg()[0])
            time.sleep(0.2)
        wall = time.perf_counter() - t0
        out.seek(0)
        err.seek(0)
        return proc.returncode, out.read(), err.read(), wall, sum(seen.values()), loads


def run(
    name: str,
    suites: list[str],
    extra: list[str],
    out: Path,
    results: Path,
    by_suite: bool = False,
    keep: bool = False,
) -> dict[str, Any]:
    """One ``iapf bench run`` into a fresh folder of ``out`` (with ``keep``, the folder's
    records are kept and only the episodes it has none of run), timed; then its summary,
    whose figures go to ``results``."""
    folder = out / name
    if not keep:
        shutil.rmtree(folder, ignore_errors=True)
    cmd = [*IAPF, "bench", "run", *suites, "--drive", "--out", str(folder), *extra]
    shown = " ".join(["iapf", *cmd[3:]])
    print(f"$ {shown}", flush=True)
    load0 = os.getloadavg()
    code, stdout, stderr, wall, cpu, loads = _timed([*cmd, "--progress", "off", "--json"])
    load1 = os.getloadavg()
    if code != 0:
        raise SystemExit(f"{shown} failed ({code}): {stderr[-2000:]}")
    report = json.loads(stdout)
    print(
        f"  {report['recorded']} episodes in {wall:.1f} s wall, {cpu:.1f} s CPU of the "
        f"command and its workers (load {load0[0]:.2f} before, {load1[0]:.2f} after, "
        f"{sum(loads) / max(len(loads), 1):.2f} mean while running)",
        flush=True,
    )
    out = summarize(folder, name, results, by_suite)
    out.update(
        command=shown,
        wall_s=wall,
        cpu_s=cpu,
        load_before=load0,
        load_after=load1,
        load_while={"mean": sum(loads) / max(len(loads), 1), "max": max(loads, default=0.0)},
        run=report,
    )
    return out


def summarize(
    folder: Path, name: str, results: Path, by_suite: bool = False, gallery: int = 3
) -> dict[str, Any]:
    """``iapf bench summarize`` of the results folder ``folder``: its table (printed) and
    JSON summary; the figures go to ``results`` as ``NAME_FIGURE.png`` (with ``gallery``
    worst episodes of each controller replayed)."""
    summary_dir = folder / "summary"
    shown = ["--gallery", str(gallery)]
    summary = subprocess.run(
        [*IAPF, "bench", "summarize", str(folder), "--out", str(summary_dir), "--json", *shown],
        capture_output=True,
        text=True,
        check=True,
    )
    split = ["--by-suite"] if by_suite else []
    table = subprocess.run(
        [*IAPF, "bench", "summarize", str(folder), "--no-report", *split],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    print(table, flush=True)
    for png in summary_dir.glob("*.png"):
        shutil.copy(png, results / f"{name}_{png.name}")
    return {"summary": json.loads(summary.stdout), "table": table}


def barn_subset(barn: Path, worlds: list[int], folder: Path) -> Path:
    """A BARN folder of ``worlds`` only (links to ``barn``'s files, its tables cut to them)."""
    folder.mkdir(parents=True, exist_ok=True)
    keep = {f"world_{w}" for w in worlds}
    for f in barn.iterdir():
        stem = f.stem.replace("cylinders_", "world_").replace("ref_path_", "world_")
        if f.suffix in (".yaml", ".pgm", ".csv") and stem.startswith("world_") and stem not in keep:
            continue
        if f.name in ("pairs.csv", "barn.csv"):
            lines = f.read_text().splitlines()
            rows = [ln for ln in lines[1:] if ln.split(",")[0] in keep]
            (folder / f.name).write_text("\n".join([lines[0], *rows]) + "\n")
        elif not (folder / f.name).exists():
            (folder / f.name).symlink_to(f.resolve())
    return folder


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    default_barn = os.environ.get("IAPF_BARN", str(ROOT.parent / "shared" / "data" / "barn"))
    ap.add_argument("--barn", default=default_barn, help="the BARN folder")
    ap.add_argument("--only", choices=("barn", "crowds"))
    ap.add_argument(
        "--barn-worlds",
        choices=("all", "evaluation"),
        default="all",
        help="every world of --barn, or the challenge's 50 (0, 6, ..., 294) of them",
    )
    ap.add_argument("--seeds", help="seeds of each drive (BARN: its runs), e.g. 0-2")
    ap.add_argument("--crowd-seeds", default="0-29")
    ap.add_argument("--densities", default=",".join(map(str, DENSITIES)), help="people: 0,5,10,20")
    ap.add_argument("--methods", help="controllers (default: iapf bench run's)")
    ap.add_argument("--workers", default="2")
    ap.add_argument("--limit", help="at most N problems of each suite (a quick look)")
    ap.add_argument("--out", default=str(OUT), help="where the records go")
    ap.add_argument("--results", default=str(RESULTS), help="where the JSON and figures go")
    args = ap.parse_args()
    out_dir, results = Path(args.out), Path(args.results)
    results.mkdir(parents=True, exist_ok=True)
    extra = ["--workers", args.workers] + (["--methods", args.methods] if args.methods else [])
    extra += ["--limit", args.limit] if args.limit else []
    extra += ["--seeds", args.seeds] if args.seeds else []
    out: dict[str, Any] = {"machine": machine(), "started": time.strftime("%FT%T%z")}
    if args.only in (None, "barn"):
        barn = Path(args.barn)
        if args.barn_worlds == "evaluation":
            from iapf.experiments.barn import EVALUATION_WORLDS

            barn = barn_subset(barn, list(EVALUATION_WORLDS), out_dir / "barn-evaluation-worlds")
        out["barn"] = run("barn", [str(barn)], extra, out_dir, results)
        if args.barn_worlds == "evaluation":  # the subset is this script's own folder
            out["barn"]["command"] = "python bench/navigation.py " + " ".join(sys.argv[1:])
    if args.only in (None, "crowds"):
        people = [int(n) for n in args.densities.split(",")]
        suites = [f"floors:seeds={args.crowd_seeds},people={n}" for n in people]
        out["crowds"] = run("crowds", suites, extra, out_dir, results, by_suite=True)
    path = results / "navigation.json"
    if path.exists():  # keep the other experiment's last measurement
        old = json.loads(path.read_text())
        out = {**{k: v for k, v in old.items() if k in ("barn", "crowds")}, **out}
    path.write_text(json.dumps(out, indent=1, default=str))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
