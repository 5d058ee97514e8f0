"""A million episodes on one driver: throughput, the driver's memory against episodes,
resuming a finished folder, and summarising its records.

The run is the command a user types, ``iapf bench run`` in a child process, on a cheap
method (``astar``) over small seeded floors, perturbed by seeds, on local worker processes
(``--workers``) or on a Dask cluster (``--dask``: ``dask scheduler`` and ``dask worker
--nworkers 2`` started from the command line, as a user starts a cluster, and the
scheduler's address given to the command). While it runs, the
driver's resident memory (``VmRSS`` of the child, its workers not counted) is sampled
beside the number of records in the journal (counted from the bytes appended since the
last sample). Then the same command runs again on the finished folder (the resume: it
reads the manifest and the journal's episode column, and finds nothing to run), and
``iapf bench summarize`` reads the records (its peak RSS from ``getrusage``).

``--replicate N`` measures the resume and the summary at ``N`` episodes without running
them: the folder of a finished run (``--from``) is grown to the ``N``-episode design of
the same command (its manifest written by the command itself, killed once it exists),
every record of the design taking the measures of a real record of the run, in turn, and
its own episode, seed and key; the Parquet dataset is built from that journal. What is
then timed is the real command on a real folder of ``N`` records.

Usage::

    python bench/scale.py                       # 1,000,000 episodes, 2 local workers
    python bench/scale.py --episodes 20000      # a smaller run
    python bench/scale.py --dask --episodes 100000
    python bench/scale.py --replicate 1000000 --from /tmp/run20k
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from grid_search import machine

from iapf.io.files import write_json

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
DASK = "Dask: `dask scheduler`, `dask worker --nworkers 2 --nthreads 1`"
FLOORS = 1000  # floors of the suite; the seeds make up the rest of the episodes


def _rss_mb(pid: int) -> float:
    try:
        with open(f"/proc/{pid}/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return float("nan")


def _command(folder: Path, episodes: int, workers: int, address: str | None) -> list[str]:
    seeds = max(1, episodes // FLOORS)
    cmd = [
        sys.executable, "-m", "iapf.cli", "bench", "run",
        f"floors:seeds=0-{FLOORS - 1},size=8x8,furniture=1",
        "--methods", "astar", "--perturb", "0.3", "--seeds", f"0-{seeds - 1}",
        "--out", str(folder), "--progress", "off",
    ]  # fmt: skip
    if address:
        cmd += ["--scheduler", address]
    else:
        cmd += ["--workers", str(workers)]
    return cmd


def _readable(card: Path) -> bool:
    try:
        return "address" in json.loads(card.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False


def _dask_cluster(scratch: Path, procs: list[subprocess.Popen[bytes]]) -> str:
    """A Dask cluster started as a user starts one, from the command line: ``dask scheduler``
    and ``dask worker --nworkers 2 --nthreads 1``; returns the scheduler's address."""
    from distributed import Client

    dask = str(Path(sys.executable).with_name("dask"))
    card = scratch / "scheduler.json"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    scheduler = [dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard"]
    procs.append(subprocess.Popen([*scheduler, "--scheduler-file", str(card)], **quiet))
    while not _readable(card):
        time.sleep(0.2)
    worker = [dask, "worker", "--nworkers", "2", "--nthreads", "1", "--no-dashboard"]
    procs.append(subprocess.Popen([*worker, "--scheduler-file", str(card)], **quiet))
    with Client(scheduler_file=str(card)) as client:
        client.wait_for_workers(2, timeout=120)
        return str(client.scheduler.address)


def _watch(proc: subprocess.Popen[bytes], journal: Path, every: float) -> list[dict[str, float]]:
    """Samples of (seconds, records, driver RSS) until ``proc`` ends."""
    samples: list[dict[str, float]] = []
    t0 = time.perf_counter()
    lines, read = 0, 0
    while proc.poll() is None:
        time.sleep(every)
        try:
            with open(journal, "rb") as fh:
                fh.seek(read)
                chunk = fh.read()
        except OSError:
            continue
        read += len(chunk)
        lines += chunk.count(b"\n")
        rss = _rss_mb(proc.pid)
        if rss == rss:
            samples.append(
                {"seconds": time.perf_counter() - t0, "records": max(0, lines - 1), "rss_mb": rss}
            )
    return samples


def plot(result: dict[str, Any], png: Path) -> None:
    """The driver's resident memory against the records written, from ``result``'s samples."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    samples = result["samples"]
    records = [s["records"] for s in samples]
    rss = [s["rss_mb"] for s in samples]
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.plot(records, rss, ".-", markersize=3, label=f"driver ({result['executor']})")
    ax.set_xlabel("records written")
    ax.set_ylabel("driver resident memory (MB)")
    ax.set_ylim(0, max(600.0, max(rss, default=0.0) * 1.2))
    ax.axhline(500, color="0.5", linestyle=":", label="500 MB")
    ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:,.0f}"))
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right")
    ax.set_title(f"iapf bench run, {result['episodes']:,} episodes")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def _timed(cmd: list[str]) -> tuple[float, float, float, str]:
    """Wall seconds, CPU seconds and peak RSS (MB) of the child, and its output."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({done.returncode}): {done.stderr[-2000:]}")
    return seconds, cpu, max(after.ru_maxrss, before.ru_maxrss) / 1024, done.stdout + done.stderr


def _grow(source: Path, folder: Path, episodes: int) -> list[str]:
    """``folder``: the ``episodes``-episode design of the command, its records taken in
    turn from ``source``'s (see the module); returns the command."""
    import numpy as np
    import pyarrow as pa
    import pyarrow.csv as pa_csv
    import pyarrow.parquet as pq

    from iapf.experiments import Design, load_records

    cmd = _command(folder, episodes, 1, None)
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    manifest = folder / "manifest.json"
    while not manifest.exists() and proc.poll() is None:
        time.sleep(0.2)
    proc.kill()
    proc.wait()
    design = Design.from_dict(json.loads(manifest.read_text())["design"])
    real = load_records(source).sort_by("episode")
    n = design.count()
    take = pa.array(np.arange(n) % real.num_rows)
    table = real.take(take)
    keys = list(zip(*((e.index, *e.key) for e in design.iter_episodes()), strict=True))
    names = ("episode", "suite", "scenario", "method", "params", "seed")
    for name, values in zip(names, keys, strict=True):
        kind = table.schema.field(name).type
        table = table.set_column(table.schema.get_field_index(name), name, pa.array(values, kind))
    shutil.rmtree(folder / "records.parquet", ignore_errors=True)
    (folder / "records.parquet").mkdir()
    pa_csv.write_csv(table, folder / "records.csv")
    pq.write_table(table, folder / "records.parquet" / "part-000000.parquet")
    return cmd


def replicate(args: argparse.Namespace, out: Path) -> None:
    scratch = Path(tempfile.mkdtemp(prefix="iapf-scale-"))
    try:
        folder = args.keep or scratch / "grown"
        t0 = time.perf_counter()
        cmd = _grow(args.source, folder, args.replicate)
        grow_s = time.perf_counter() - t0
        load = os.getloadavg()
        resume_s, resume_cpu, resume_peak, resume_out = _timed(cmd)
        summary_s, summary_cpu, summary_peak, _ = _timed(
            [sys.executable, "-m", "iapf.cli", "bench", "summarize", str(folder)]
        )
        result = {
            "machine": machine(),
            "load_before": load,
            "load_after": os.getloadavg(),
            "command": "python bench/scale.py " + " ".join(sys.argv[1:]),
            "run_command": " ".join(cmd),
            "records": args.replicate,
            "measures_from": str(args.source),
            "grow_seconds": grow_s,
            "resume_seconds": resume_s,
            "resume_cpu_seconds": resume_cpu,
            "resume_peak_rss_mb": resume_peak,
            "resume_output": resume_out.strip().splitlines()[-3:],
            "summarize_seconds": summary_s,
            "summarize_cpu_seconds": summary_cpu,
            "summarize_peak_rss_mb": summary_peak,
            "journal_mb": (folder / "records.csv").stat().st_size / 2**20,
        }
        write_json(out, result)
        print(f"load {load[0]:.1f} -> {os.getloadavg()[0]:.1f}")
        print("| records | resume s | resume peak RSS MB | summarize s | summarize peak RSS MB |")
        print("|--:|--:|--:|--:|--:|")
        print(
            f"| {args.replicate:,} | {resume_s:.1f} | {resume_peak:.0f} | {summary_s:.1f} "
            f"| {summary_peak:.0f} |"
        )
        print(f"JSON: {out}")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--episodes", type=int, default=1_000_000, help="episodes (1,000,000)")
    ap.add_argument("--workers", type=int, default=2, help="local worker processes (2)")
    ap.add_argument("--dask", action="store_true", help="on a Dask cluster of 2 workers")
    ap.add_argument("--every", type=float, default=2.0, help="seconds between samples (2)")
    ap.add_argument("--keep", type=Path, help="keep the results folder here")
    ap.add_argument("--replicate", type=int, help="resume and summarise at this many records")
    ap.add_argument("--from", dest="source", type=Path, help="a finished run's folder")
    ap.add_argument("--out", type=Path, help="JSON (default bench/results/scale[_dask].json)")
    ap.add_argument("--plot-from", type=Path, help="only draw the memory plot of this JSON")
    args = ap.parse_args()
    if args.plot_from:
        result = json.loads(args.plot_from.read_text(encoding="utf-8"))
        plot(result, RESULTS / result["figure"])
        return
    if args.replicate:
        if args.source is None:
            ap.error("--replicate needs --from FOLDER (a finished run of this script: --keep)")
        replicate(args, args.out or RESULTS / "scale_replicated.json")
        return
    out = args.out or RESULTS / ("scale_dask.json" if args.dask else "scale.json")
    scratch = Path(tempfile.mkdtemp(prefix="iapf-scale-"))
    folder = args.keep or scratch / "run"
    cluster: list[subprocess.Popen[bytes]] = []
    address = None
    if args.dask:
        address = _dask_cluster(scratch, cluster)
    try:
        cmd = _command(folder, args.episodes, args.workers, address)
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        load = os.getloadavg()
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
        box: dict[str, Any] = {}
        watcher = threading.Thread(
            target=lambda: box.update(samples=_watch(proc, folder / "records.csv", args.every))
        )
        watcher.start()
        stdout, stderr = proc.communicate()
        watcher.join()
        run_s = time.perf_counter() - t0
        if proc.returncode != 0:
            raise SystemExit(f"the run failed ({proc.returncode}): {stderr.decode()[-2000:]}")
        samples = box.get("samples", [])
        episodes = sum(1 for _ in open(folder / "records.csv", "rb")) - 1
        resume_s, resume_cpu, resume_peak, resume_out = _timed(cmd)
        summary_s, summary_cpu, summary_peak, _ = _timed(
            [sys.executable, "-m", "iapf.cli", "bench", "summarize", str(folder)]
        )
        peak_run = max((s["rss_mb"] for s in samples), default=float("nan"))
        result = {
            "machine": machine(),
            "load_before": load,
            "load_after": os.getloadavg(),
            "command": "python bench/scale.py " + " ".join(sys.argv[1:]),
            "run_command": " ".join(cmd),
            "executor": DASK if args.dask else f"{args.workers} local",
            "episodes": episodes,
            "run_seconds": run_s,
            "episodes_per_second": episodes / run_s,
            "driver_peak_rss_mb": peak_run,
            "resume_seconds": resume_s,
            "resume_cpu_seconds": resume_cpu,
            "resume_peak_rss_mb": resume_peak,
            "resume_output": resume_out.strip().splitlines()[-3:],
            "summarize_seconds": summary_s,
            "summarize_cpu_seconds": summary_cpu,
            "summarize_peak_rss_mb": summary_peak,
            "journal_mb": (folder / "records.csv").stat().st_size / 2**20,
            "samples": samples,
            "figure": out.stem + "_memory.png",
        }
        write_json(out, result)
        plot(result, RESULTS / result["figure"])
        print(f"load {load[0]:.1f} -> {os.getloadavg()[0]:.1f}")
        print("| episodes | run s | episodes/s | driver peak RSS MB | resume s | summarize s "
              "| summarize peak RSS MB |")  # fmt: skip
        print("|--:|--:|--:|--:|--:|--:|--:|")
        print(
            f"| {episodes:,} | {run_s:.0f} | {episodes / run_s:.0f} | {peak_run:.0f} "
            f"| {resume_s:.1f} | {summary_s:.1f} | {summary_peak:.0f} |"
        )
        for s in samples[:: max(1, len(samples) // 10)]:
            print(f"  {s['seconds']:7.0f} s  {s['records']:>9,} records  {s['rss_mb']:6.0f} MB")
        print(f"JSON: {out}")
    finally:
        for proc in reversed(cluster):
            proc.terminate()
            proc.wait()
        if args.keep is None:
            shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
