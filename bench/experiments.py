"""Experiment throughput: episodes per second in this process, on 1 and 2 local worker
processes, and on a Dask LocalCluster of 2 single-threaded worker processes.

Every configuration runs the same suite (seeded random floors, two pairs each, classic APF
and IAPF) into a new results folder through :func:`iapf.experiments.run_experiment`, so the
time includes what a user waits for: starting the pool (or connecting to the cluster),
loading the compiled kernels in each worker, building the floors, planning, and writing
the records (CSV journal and Parquet parts). A one-episode run of each configuration gives
the fixed cost. The Dask cluster itself is started once, outside the timings, as a user's
cluster would be already running. Every configuration's records are compared with the
in-process ones (all columns but timings, host and worker).

Usage::

    python bench/experiments.py            # 250 floors x 2 pairs x 2 methods = 1,000 episodes
    python bench/experiments.py --quick    # 50 floors, one repetition
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from grid_search import machine

from iapf.experiments import (
    DaskCluster,
    Design,
    InProcess,
    LocalProcesses,
    load_records,
    run_experiment,
)
from iapf.experiments.records import VOLATILE
from iapf.io.files import write_json

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"


def _stable(folder: Path) -> Any:
    return load_records(folder).sort_by("episode").drop_columns(list(VOLATILE))


def _timed(design: Design, make: Any, scratch: Path, name: str) -> tuple[float, Path]:
    folder = scratch / f"{name}-{time.monotonic_ns()}"
    ex = make()
    t0 = time.perf_counter()
    report = run_experiment(design, folder, ex, progress=False)
    seconds = time.perf_counter() - t0
    ex.close()
    assert report.complete
    return seconds, folder


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="50 floors, one repetition")
    ap.add_argument("--floors", type=int, default=250, help="floors of the suite (250)")
    ap.add_argument("--repeats", type=int, default=3, help="runs of each configuration (3)")
    ap.add_argument("--out", default=str(RESULTS / "experiments.json"))
    args = ap.parse_args()
    floors = 50 if args.quick else args.floors
    repeats = 1 if args.quick else args.repeats
    suite = f"floors:seeds=0-{floors - 1},pairs=2"
    design = Design((suite,), methods=("apf", "iapf"))
    one = Design((suite,), methods=("iapf",), limit=1)
    n = design.count()

    from distributed import LocalCluster

    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    )
    configs = {
        "in-process": lambda: InProcess(),
        "1 local worker": lambda: LocalProcesses(1),
        "2 local workers": lambda: LocalProcesses(2),
        "Dask, 2 workers": lambda: DaskCluster(cluster.scheduler_address),
    }
    scratch = Path(tempfile.mkdtemp(prefix="iapf-bench-"))
    rows: list[dict[str, Any]] = []
    reference = None
    try:
        for name, make in configs.items():
            runs, fixed = [], []
            same = True
            for _ in range(repeats):
                seconds, folder = _timed(design, make, scratch, name)
                runs.append(seconds)
                table = _stable(folder)
                if reference is None:
                    reference = table
                same = same and table.equals(reference)
                fixed.append(_timed(one, make, scratch, name + "-one")[0])
            med = statistics.median(runs)
            rows.append(
                {
                    "config": name,
                    "episodes": n,
                    "seconds": runs,
                    "median_seconds": med,
                    "episodes_per_second": n / med,
                    "one_episode_seconds": statistics.median(fixed),
                    "same_records": same,
                }
            )
            print(
                f"{name:16s} {n / med:8.1f} episodes/s  ({med:6.2f} s for {n}; "
                f"one episode {statistics.median(fixed):.2f} s; records same: {same})"
            )
    finally:
        cluster.close()
        shutil.rmtree(scratch, ignore_errors=True)
    by = {r["config"]: r for r in rows}
    local2, dask2 = by["2 local workers"], by["Dask, 2 workers"]
    overhead = dask2["median_seconds"] / local2["median_seconds"] - 1
    speedup = by["1 local worker"]["median_seconds"] / local2["median_seconds"]
    print(
        f"2 workers vs 1: {speedup:.2f}x; Dask vs local processes (2 workers): "
        f"{100 * overhead:+.1f}% time"
    )
    out = {
        "machine": machine(),
        "command": " ".join(["python", *sys.argv]),
        "suite": suite,
        "methods": ["apf", "iapf"],
        "repeats": repeats,
        "results": rows,
        "speedup_2_vs_1_workers": speedup,
        "dask_overhead_vs_local": overhead,
    }
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    write_json(Path(args.out), out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
