"""Grid path search: iapf against its Python peers, on the same maps and the same queries.

Three stages, as in OMPL's benchmarking: **run** every method on every query of every map
and re-score each returned path here (cost, validity, corner cuts, against an independent
optimal cost); **store** every per-query record with the machine in one JSON file;
**summarise** the JSON into tables (printed) and a growth plot.

Maps: seeded indoor floors (:func:`iapf.scenarios.gridfloor.indoor_grid`, seed 0) at 128²,
512², 1024² and 2048², with pairs from :func:`~iapf.scenarios.gridfloor.query_pairs`; and
the MovingAI maps of ``--movingai DIR``, with pairs taken from evenly spaced lines of each
``.scen`` file so that short and long problems both occur.

Isolation: each method runs in a child process of its own (``--in-process`` to run all in
one), so that no method inherits another's memory and caches.

Timing: each method first answers one query untimed (numba compiles, caches fill); then
each query is timed once with ``time.perf_counter``, and a query that took under 1 ms is
run 4 more times and its median taken. Setup (building a graph or a grid object, once per
map) is timed separately. Pure-Python peers are capped: on maps over 256² cells they get
the first ``--slow-pairs`` queries, and on any map they stop once ``--slow-limit`` seconds
have been spent; the tables say how many queries each method ran.

Usage::

    python bench/grid_search.py                 # full run
    python bench/grid_search.py --quick         # 128² and 512² indoor floors, 5 pairs
    python bench/grid_search.py --summarise bench/results/grid_search.json
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import platform
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
from grid_methods import FACTORIES, Method, load_methods
from grid_report import growth_plot, report
from grid_scoring import cost_matches, move_graph, optimal_cost, score_path
from numpy.typing import NDArray

import iapf
from iapf.io.movingai import read_map, read_scen
from iapf.scenarios.gridfloor import indoor_grid, query_pairs

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
SIZES = (128, 512, 1024, 2048)
QUICK_SIZES = (128, 512)
SMALL_MAP_CELLS = 256 * 256  # slow peers run every query only on maps up to this size
REPEAT_BELOW_S = 1e-3
REPEATS = 5
PACKAGES = (
    "iapf",
    "numpy",
    "numba",
    "scipy",
    "pyastar2d",
    "pathfinding",
    "networkx",
    "scikit-image",
    "python-motion-planning",
    "matplotlib",
)
TIMING = (
    "one untimed warm-up query per method and map; then one perf_counter run per query "
    "with the garbage collector paused, "
    f"median of {REPEATS} runs when a query takes under {REPEAT_BELOW_S * 1e3:g} ms; "
    "setup (grid/graph objects, once per map) timed apart"
)


@dataclass
class Map:
    """A map and its queries; ``file_optimal`` holds the .scen lengths (None for floors)."""

    name: str
    kind: str  # "indoor" or "movingai"
    occupied: NDArray[np.bool_]
    queries: list[tuple[tuple[int, int], tuple[int, int]]]
    file_optimal: list[float | None]
    file_tolerance: list[float | None]
    notes: list[str] = field(default_factory=list)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--movingai",
        default=None,
        metavar="DIR",
        help="folder of MovingAI .map/.map.scen files "
        "(default: ../shared/data/movingai beside the repository)",
    )
    p.add_argument("--pairs", type=int, default=20, help="queries per map (default 20)")
    p.add_argument("--seed", type=int, default=0, help="seed of floors and pairs (default 0)")
    p.add_argument(
        "--sizes",
        type=int,
        nargs="+",
        default=list(SIZES),
        help="indoor floor sides (default 128 512 1024 2048)",
    )
    p.add_argument(
        "--quick", action="store_true", help="smoke run: indoor 128² and 512² only, 5 pairs"
    )
    p.add_argument(
        "--slow-pairs",
        type=int,
        default=5,
        help="queries for pure-Python peers on maps over 256² (default 5)",
    )
    p.add_argument(
        "--slow-limit",
        type=float,
        default=30.0,
        help="seconds a pure-Python peer may spend on one map (default 30)",
    )
    p.add_argument(
        "--graph-max-cells",
        type=int,
        default=1024 * 1024,
        help="networkx is skipped on maps with more cells (default 1024²: a "
        "2048² graph needs about 11 GB)",
    )
    p.add_argument(
        "--methods",
        nargs="+",
        choices=list(FACTORIES),
        metavar="NAME",
        help=f"run only these methods; choices: {', '.join(FACTORIES)}",
    )
    p.add_argument("--maps", nargs="+", metavar="NAME", help="run only these maps")
    p.add_argument("--out", type=Path, default=RESULTS / "grid_search.json")
    p.add_argument("--plot", type=Path, default=RESULTS / "growth.png")
    p.add_argument(
        "--in-process",
        action="store_true",
        help="run every method in this one process (default: each method in a process of "
        "its own, so that one method's memory and caches do not slow another)",
    )
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    p.add_argument(
        "--summarise",
        type=Path,
        metavar="JSON",
        help="only print the report of a stored run (and redraw its plot)",
    )
    args = p.parse_args(argv)
    if args.quick:
        args.sizes = list(QUICK_SIZES)
        args.pairs = 5
    if args.pairs < 1:
        p.error(f"--pairs must be >= 1, got {args.pairs}")
    return args


# --- maps ----------------------------------------------------------------------------------


def indoor_maps(sizes: list[int], pairs: int, seed: int) -> list[Map]:
    out = []
    for size in sizes:
        occ = indoor_grid(seed, size)
        queries = query_pairs(occ, pairs, seed)
        none: list[float | None] = [None] * len(queries)
        out.append(Map(f"indoor-{size}", "indoor", occ, queries, none, list(none)))
    return out


def movingai_maps(folder: Path, pairs: int) -> tuple[list[Map], list[str]]:
    if not folder.is_dir():
        return [], [f"MovingAI maps skipped: no folder {folder}"]
    out = []
    for map_path in sorted(folder.glob("*.map")):
        scen_path = map_path.with_name(map_path.name + ".scen")
        if not scen_path.exists():
            continue
        occ = read_map(map_path).occupied
        entries = read_scen(scen_path)
        # evenly spaced lines: the files run from short to long problems
        picks = np.unique(np.linspace(0, len(entries) - 1, pairs).round().astype(int))
        chosen = [entries[i] for i in picks]
        out.append(
            Map(
                map_path.stem,
                "movingai",
                occ,
                [(e.start, e.goal) for e in chosen],
                [e.optimal for e in chosen],
                [e.tolerance() for e in chosen],
                [f"queries: .scen lines {', '.join(str(e.line) for e in chosen)}"],
            )
        )
    return out, []


# --- run -----------------------------------------------------------------------------------


def timed(method: Method, state: Any, s: tuple[int, int], g: tuple[int, int]) -> tuple:
    """(cells, seconds, runs) for one query under the timing protocol."""
    cells, elapsed = _once(method, state, s, g)
    if elapsed >= REPEAT_BELOW_S:
        return cells, elapsed, 1
    times = [elapsed] + [_once(method, state, s, g)[1] for _ in range(REPEATS - 1)]
    return cells, statistics.median(times), REPEATS


def _once(method: Method, state: Any, s: tuple[int, int], g: tuple[int, int]) -> tuple:
    # the collector is paused, as timeit does, so that no method pays for another's garbage
    if method.reset:
        method.reset(state)
    gc.disable()
    try:
        t0 = time.perf_counter()
        cells = method.solve(state, s, g)
        elapsed = time.perf_counter() - t0
    finally:
        gc.enable()
    return cells, elapsed


def references(m: Map) -> tuple[list[float], list[NDArray[np.int64]], list[str]]:
    """Optimal no-corner-cutting cost of each query (scipy Dijkstra), and iapf's paths.

    iapf's A* (octile) runs first, untimed, which also compiles it; its cost bounds the
    Dijkstra search. Any disagreement between Dijkstra, iapf and the .scen file is noted.
    """
    graph = move_graph(m.occupied)
    costs, paths, notes = [], [], []
    for i, (s, g) in enumerate(m.queries):
        ours = iapf.astar(m.occupied, s, g, heuristic="octile")
        bound = ours.cost if math.isfinite(ours.cost) else math.inf
        best = optimal_cost(graph, m.occupied.shape, s, g, bound=bound)
        if not math.isfinite(best) and math.isfinite(bound):
            best = optimal_cost(graph, m.occupied.shape, s, g)
        if not cost_matches(ours.cost, best):
            notes.append(f"query {i}: iapf A* cost {ours.cost} but Dijkstra says {best}")
        file_opt, tol = m.file_optimal[i], m.file_tolerance[i]
        if file_opt is not None and not cost_matches(best, file_opt, tol):
            notes.append(f"query {i}: Dijkstra cost {best} but the .scen file says {file_opt}")
        costs.append(best)
        paths.append(ours.cells)
    return costs, paths, notes


def run_method(
    method: Method, m: Map, optimal: list[float], warm: tuple, args: argparse.Namespace
) -> tuple[list[dict[str, Any]], float, list[str]]:
    """Every allowed query of ``m`` with ``method``: records, setup seconds, notes."""
    t0 = time.perf_counter()
    state = method.prepare(m.occupied)
    setup = time.perf_counter() - t0
    method.solve(state, *warm)  # warm-up, untimed
    indices = list(range(len(m.queries)))
    notes = []
    if method.slow and m.occupied.size > SMALL_MAP_CELLS and len(indices) > args.slow_pairs:
        indices = indices[: args.slow_pairs]
        notes.append(
            f"{method.name}: first {args.slow_pairs} queries only (--slow-pairs, maps over 256²)"
        )
    records, spent = [], 0.0
    for i in indices:
        if method.slow and spent > args.slow_limit:
            notes.append(
                f"{method.name}: stopped after {len(records)} queries, "
                f"{spent:.0f} s > --slow-limit {args.slow_limit:g} s"
            )
            break
        s, g = m.queries[i]
        cells, seconds, runs = timed(method, state, s, g)
        spent += seconds * runs
        records.append(record(m, method, i, cells, seconds, runs, optimal[i]))
    return records, setup, notes


def record(
    m: Map, method: Method, i: int, cells: Any, seconds: float, runs: int, optimal: float
) -> dict[str, Any]:
    s, g = m.queries[i]
    score = score_path(m.occupied, cells, s, g)
    match = score.valid and score.corner_cuts == 0 and cost_matches(score.cost, optimal)
    excess = None
    if score.valid and optimal > 0:
        same = cost_matches(score.cost, optimal)
        excess = 0.0 if same else (score.cost / optimal - 1.0) * 100.0
    return {
        "map": m.name,
        "method": method.name,
        "query": i,
        "start": list(s),
        "goal": list(g),
        "ms": seconds * 1e3,
        "runs": runs,
        **asdict(score),
        "optimal": optimal,
        "optimal_file": m.file_optimal[i],
        "match": bool(match),
        "excess_pct": excess,
    }


def warm_query(m: Map, path: NDArray[np.int64], slow: bool) -> tuple:
    """The first query; for a pure-Python peer, a short hop along its path instead."""
    s, g = m.queries[0]
    if slow and len(path) > 1:
        return s, tuple(int(v) for v in path[min(10, len(path) - 1)])
    return s, g


def run_map(m: Map, methods: list[Method], args: argparse.Namespace) -> tuple[list, dict]:
    log(f"{m.name} {m.occupied.shape}: references ...")
    optimal, paths, ref_notes = references(m)
    m.notes.extend(ref_notes)
    records: list[dict[str, Any]] = []
    setup_s: dict[str, float] = {}
    for method in methods:
        if method.name == "networkx" and m.occupied.size > args.graph_max_cells:
            m.notes.append(
                f"networkx: skipped, {m.occupied.size:,} cells > --graph-max-cells "
                f"{args.graph_max_cells:,}"
            )
            continue
        log(f"  {method.name} ...")
        warm = warm_query(m, paths[0], method.slow)
        recs, setup, notes = run_method(method, m, optimal, warm, args)
        records += recs
        setup_s[method.name] = setup
        m.notes.extend(notes)
        med = statistics.median(r["ms"] for r in recs) if recs else math.nan
        log(f"    {len(recs)} queries, median {med:.3f} ms, setup {setup:.2f} s")
    info = {
        "name": m.name,
        "kind": m.kind,
        "shape": list(m.occupied.shape),
        "cells": int(m.occupied.size),
        "free_cells": int((~m.occupied).sum()),
        "queries": len(m.queries),
        "pairs": [[list(s), list(g)] for s, g in m.queries],
        "setup_s": setup_s,
        "notes": m.notes,
    }
    return records, info


# --- store ---------------------------------------------------------------------------------


def machine() -> dict[str, Any]:
    cpu = platform.processor() or "unknown CPU"
    memory_gb: float | None = None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                memory_gb = round(int(line.split()[1]) / 1024**2, 1)
    except OSError:
        pass
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    try:
        git = subprocess.run(
            ["git", "describe", "--always", "--dirty"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        git = "unknown"
    return {
        "platform": platform.platform(),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "memory_gb": memory_gb,
        "python": platform.python_version(),
        "packages": versions,
        "git": git,
    }


def _clean(value: Any) -> Any:
    """JSON without Infinity/NaN: non-finite floats become null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if isinstance(value, np.generic):
        return _clean(value.item())
    return value


def log(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    if args.summarise:
        stored = json.loads(args.summarise.read_text())
        print(report(stored))
        growth_plot(stored, args.plot)
        return 0
    started = time.perf_counter()
    if not args.in_process and not args.child:
        return isolated(args, argv if argv is not None else sys.argv[1:], started)
    maps = indoor_maps(args.sizes, args.pairs, args.seed)
    notes: list[str] = []
    if not args.quick:
        folder = Path(args.movingai) if args.movingai else ROOT.parent / "shared/data/movingai"
        more, more_notes = movingai_maps(folder, args.pairs)
        maps += more
        notes += more_notes
    if args.maps:
        maps = [m for m in maps if m.name in args.maps]
    methods, method_notes = load_methods(args.methods)
    notes += method_notes
    records, infos = [], []
    for m in maps:
        recs, info = run_map(m, methods, args)
        records += recs
        infos.append(info)
    run = {
        "command": shlex.join([Path(sys.executable).name, *sys.argv]),
        "machine": machine(),
        "timing": TIMING,
        "wall_s": time.perf_counter() - started,
        "methods": [{"name": x.name, "package": x.package, "note": x.note} for x in methods],
        "notes": notes,
        "maps": infos,
        "records": records,
    }
    run = _clean(run)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(run, indent=1) + "\n")
    if args.child:
        return 0
    print(report(run))
    print(f"\nwall time {run['wall_s']:.0f} s; records: {args.out}; plot: {args.plot}")
    growth_plot(run, args.plot)
    return 0


def isolated(args: argparse.Namespace, argv: list[str], started: float) -> int:
    """Run each method in a child process of its own, then merge the stored records.

    In one process, a pure-Python peer that builds a multi-gigabyte graph leaves the
    allocator and the caches in a state that slowed the next map's compiled searches two
    to three times (iapf A* on the 1024² floor: 43.7 ms after the peers, 15.6 ms alone);
    a process per method gives every method the same clean start.
    """
    names = args.methods or list(FACTORIES)
    keep = [a for a in _strip(argv, ("--methods", "--out", "--plot"))]
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            out = Path(tmp) / f"{len(runs)}.json"
            cmd = [sys.executable, __file__, *keep, "--child", "--methods", name, "--out",
                   str(out)]
            subprocess.run(cmd, check=True)
            runs.append(json.loads(out.read_text()))
    first = runs[0]
    run = {
        **first,
        "command": shlex.join([Path(sys.executable).name, Path(__file__).name, *argv]),
        "timing": TIMING + "; each method in a process of its own",
        "wall_s": time.perf_counter() - started,
        "methods": [m for r in runs for m in r["methods"]],
        "notes": sorted({n for r in runs for n in r["notes"]}),
        "records": [x for r in runs for x in r["records"]],
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(run, indent=1) + "\n")
    print(report(run))
    print(f"\nwall time {run['wall_s']:.0f} s; records: {args.out}; plot: {args.plot}")
    growth_plot(run, args.plot)
    return 0


def _strip(argv: list[str], options: tuple[str, ...]) -> list[str]:
    """``argv`` without the given options and their values."""
    out: list[str] = []
    skipping = False
    for a in argv:
        if a in options:
            skipping = True
            continue
        if skipping and not a.startswith("--"):
            continue
        skipping = False
        out.append(a)
    return out


if __name__ == "__main__":
    sys.exit(main())
