"""Grid path search: iapf against its peers, every method in one process, as users call them.

Three stages, as in OMPL's benchmarking: **run** every method on every query of every map
and re-score each returned path here (cost, validity, corner cuts, against an independent
optimal cost); **store** every per-query record with the machine in one JSON file;
**summarise** the JSON into tables (printed) and, with several floor sizes, a growth plot.

Maps: a seeded indoor floor (:func:`iapf.scenarios.gridfloor.indoor_grid`, seed 0) of
1024² (``--sizes`` for more), with pairs from :func:`~iapf.scenarios.gridfloor.query_pairs`;
and the MovingAI maps of ``--movingai DIR``, with pairs taken from evenly spaced lines of
each ``.scen`` file so that short and long problems both occur.

One process, default arguments: every method runs in this process, beside the others, with
the arguments a user would give it (``iapf.astar(grid, s, g)``), and the pure-Python peers
build and drop their multi-gigabyte graphs in the same process, as in a user's busy one.
The machine's speed drifts between and within runs (other work shares its cores), so the
methods take turns query by query and repetition by repetition, and every ratio to
pyastar2d compares times of the same queries taken in the same minutes.

Timing: each method first answers one query untimed (numba loads its kernels, caches
fill); then, for each query, ``--repeats`` rounds in which every fast method answers once
(in an order that rotates from query to query), each run timed with ``time.perf_counter``
with the garbage collector paused; a method's time for the query is the median of its
runs. Pure-Python peers answer each query once, on maps over 256² only the first
``--slow-pairs`` queries, and stop once ``--slow-limit`` seconds are spent on a map.
Setup (a graph, a grid object, ``GridSearch``'s build) is timed apart, once per map.

Fixed cost: ``--adjacent`` queries per map from a free cell to a free neighbour, every fast
method's bare call (what a user's line costs, without this script's conversion of the
answer), in batches of ``--adjacent-runs`` calls between two clock reads, as ``timeit``.

Usage::

    python bench/grid_search.py                 # full run (make bench)
    python bench/grid_search.py --quick         # 128² and 256² floors, 5 pairs, fast methods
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
from iapf.io.files import write_json
from iapf.io.movingai import read_map, read_scen
from iapf.scenarios.gridfloor import indoor_grid, query_pairs

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
SIZES = (1024,)
QUICK_SIZES = (128, 256)
QUICK_METHODS = ("iapf.astar", "iapf.jps", "GridSearch.astar", "GridSearch.jps", "pyastar2d")
SMALL_MAP_CELLS = 256 * 256  # slow peers run every query only on maps up to this size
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

Query = tuple[tuple[int, int], tuple[int, int]]


@dataclass
class Map:
    """A map and its queries; ``file_optimal`` holds the .scen lengths (None for floors)."""

    name: str
    kind: str  # "indoor" or "movingai"
    occupied: NDArray[np.bool_]
    queries: list[Query]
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
    p.add_argument("--repeats", type=int, default=5, help="timed runs per query (default 5)")
    p.add_argument("--adjacent", type=int, default=20, help="adjacent-cell queries per map")
    p.add_argument("--adjacent-runs", type=int, default=21, help="runs per adjacent query")
    p.add_argument("--builds", type=int, default=3, help="GridSearch builds timed per map")
    p.add_argument("--seed", type=int, default=0, help="seed of floors and pairs (default 0)")
    p.add_argument("--sizes", type=int, nargs="+", default=list(SIZES), help="indoor floor sides")
    p.add_argument(
        "--quick",
        action="store_true",
        help="smoke run: indoor 128² and 256², 5 pairs, no MovingAI, fast methods only",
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
        "--summarise",
        type=Path,
        metavar="JSON",
        help="only print the report of a stored run (and redraw its plot)",
    )
    args = p.parse_args(argv)
    if args.quick:
        args.sizes = list(QUICK_SIZES)
        args.pairs = 5
        args.repeats = 3
        args.adjacent = 5
        args.builds = 1
        args.movingai = args.movingai or "-"
        args.methods = args.methods or list(QUICK_METHODS)
    for name in ("pairs", "repeats", "adjacent_runs", "builds"):
        if getattr(args, name) < 1:
            p.error(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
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


def adjacent_queries(occ: NDArray[np.bool_], count: int, seed: int) -> list[Query]:
    """``count`` queries from a random free cell to a free orthogonal neighbour."""
    rng = np.random.default_rng(seed)
    rows, cols = occ.shape
    free = np.argwhere(~occ)
    out: list[Query] = []
    for _ in range(50 * count):
        if len(out) == count or len(free) == 0:
            break
        r, c = (int(v) for v in free[rng.integers(len(free))])
        dr, dc = ((0, 1), (1, 0), (0, -1), (-1, 0))[rng.integers(4)]
        if 0 <= r + dr < rows and 0 <= c + dc < cols and not occ[r + dr, c + dc]:
            out.append(((r, c), (r + dr, c + dc)))
    return out


# --- run -----------------------------------------------------------------------------------


def _once(method: Method, state: Any, s: tuple[int, int], g: tuple[int, int]) -> tuple:
    """(cells, seconds) of one run; the collector is paused, as timeit does."""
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

    iapf's A* runs first, untimed, which also loads its kernels; its cost bounds the
    Dijkstra search. Any disagreement between Dijkstra, iapf and the .scen file is noted.
    """
    graph = move_graph(m.occupied)
    costs, paths, notes = [], [], []
    for i, (s, g) in enumerate(m.queries):
        ours = iapf.astar(m.occupied, s, g)
        bound = ours.cost if math.isfinite(ours.cost) else math.inf
        best = optimal_cost(graph, m.occupied.shape, s, g, bound=bound)
        if not math.isfinite(best) and math.isfinite(bound):
            best = optimal_cost(graph, m.occupied.shape, s, g)
        if not cost_matches(ours.cost, best):
            notes.append(f"query {i}: iapf.astar cost {ours.cost} but Dijkstra says {best}")
        file_opt, tol = m.file_optimal[i], m.file_tolerance[i]
        if file_opt is not None and not cost_matches(best, file_opt, tol):
            notes.append(f"query {i}: Dijkstra cost {best} but the .scen file says {file_opt}")
        costs.append(best)
        paths.append(ours.cells)
    return costs, paths, notes


def allowed_queries(method: Method, m: Map, args: argparse.Namespace) -> tuple[list[int], str]:
    """Which queries a method answers on ``m``, and a note when it is capped."""
    indices = list(range(len(m.queries)))
    if method.slow and m.occupied.size > SMALL_MAP_CELLS and len(indices) > args.slow_pairs:
        note = f"{method.name}: first {args.slow_pairs} queries only (--slow-pairs, maps over 256²)"
        return indices[: args.slow_pairs], note
    return indices, ""


def timed_queries(
    m: Map, methods: list[Method], states: dict[str, Any], args: argparse.Namespace
) -> tuple[dict[tuple[str, int], list[float]], dict[tuple[str, int], Any], list[str]]:
    """Every method on every allowed query, taking turns; run times and paths per query."""
    times: dict[tuple[str, int], list[float]] = {}
    cells: dict[tuple[str, int], Any] = {}
    spent = {x.name: 0.0 for x in methods}
    allowed = {x.name: allowed_queries(x, m, args) for x in methods}
    notes = sorted({note for _, note in allowed.values() if note})
    stopped: set[str] = set()
    for i, (s, g) in enumerate(m.queries):
        shift = i % len(methods)
        order = methods[shift:] + methods[:shift]  # nobody always runs first, or last
        for rep in range(args.repeats):
            for method in order:
                if i not in allowed[method.name][0] or method.name in stopped:
                    continue
                if method.slow and rep > 0:
                    continue  # pure Python: one run per query
                if method.slow and spent[method.name] > args.slow_limit:
                    stopped.add(method.name)
                    done = len({q for (n, q) in times if n == method.name})
                    notes.append(
                        f"{method.name}: stopped after {done} queries, "
                        f"{spent[method.name]:.0f} s > --slow-limit {args.slow_limit:g} s"
                    )
                    continue
                path, seconds = _once(method, states[method.name], s, g)
                spent[method.name] += seconds
                times.setdefault((method.name, i), []).append(seconds)
                cells[(method.name, i)] = path
    return times, cells, notes


def adjacent_times(
    m: Map, methods: list[Method], states: dict[str, Any], args: argparse.Namespace
) -> dict[str, float]:
    """Microseconds per query to a neighbour cell, each fast method's bare call.

    As ``timeit`` does: ``--adjacent-runs`` calls in a row between two clock reads, the
    methods taking turns batch by batch (3 batches a query); per query the median batch,
    then the median over the queries.
    """
    queries = adjacent_queries(m.occupied, args.adjacent, args.seed)
    fast = [x for x in methods if not x.slow]
    per: dict[str, list[float]] = {x.name: [] for x in fast}
    for s, g in queries:
        batches: dict[str, list[float]] = {x.name: [] for x in fast}
        for _ in range(3):
            for method in fast:
                call = method.call or method.solve
                state = states[method.name]
                gc.disable()
                t0 = time.perf_counter()
                for _ in range(args.adjacent_runs):
                    call(state, s, g)
                batches[method.name].append((time.perf_counter() - t0) / args.adjacent_runs)
                gc.enable()
        for name, b in batches.items():
            per[name].append(statistics.median(b))
    return {name: statistics.median(v) * 1e6 for name, v in per.items() if v}


def build_times(m: Map, builds: int) -> dict[str, Any]:
    """GridSearch's build time (median of ``builds``), its memory and landmark count."""
    seconds = []
    gs = None
    for _ in range(builds):
        t0 = time.perf_counter()
        gs = iapf.GridSearch(m.occupied)
        seconds.append(time.perf_counter() - t0)
    assert gs is not None
    return {
        "build_s": statistics.median(seconds),
        "build_runs_s": seconds,
        "nbytes": gs.nbytes,
        "landmarks": gs.landmarks,
    }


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


def warm_query(m: Map, path: NDArray[np.int64], slow: bool) -> Query:
    """The first query; for a pure-Python peer, a short hop along its path instead."""
    s, g = m.queries[0]
    if slow and len(path) > 1:
        return s, tuple(int(v) for v in path[min(10, len(path) - 1)])  # type: ignore[return-value]
    return s, g


def run_map(m: Map, methods: list[Method], args: argparse.Namespace) -> tuple[list, dict]:
    log(f"{m.name} {m.occupied.shape}: references ...")
    optimal, paths, ref_notes = references(m)
    m.notes.extend(ref_notes)
    here = []
    for method in methods:
        if method.name == "networkx" and m.occupied.size > args.graph_max_cells:
            m.notes.append(
                f"networkx: skipped, {m.occupied.size:,} cells > --graph-max-cells "
                f"{args.graph_max_cells:,}"
            )
            continue
        here.append(method)
    states: dict[str, Any] = {}
    setup_s: dict[str, float] = {}
    for method in here:
        t0 = time.perf_counter()
        states[method.name] = method.prepare(m.occupied)
        setup_s[method.name] = time.perf_counter() - t0
        method.solve(states[method.name], *warm_query(m, paths[0], method.slow))  # untimed
    log(f"  {len(m.queries)} queries x {len(here)} methods, taking turns ...")
    times, cells, notes = timed_queries(m, here, states, args)
    m.notes.extend(notes)
    records = [
        record(m, x, i, cells[(x.name, i)], statistics.median(t), len(t), optimal[i])
        for x in here
        for i in range(len(m.queries))
        if (t := times.get((x.name, i)))
    ]
    log("  adjacent cells ...")
    adjacent = adjacent_times(m, here, states, args)
    del states  # the peers' graphs go now, in this process, as a user's would
    built = any(x.name.startswith("GridSearch") for x in here)
    build = build_times(m, args.builds) if built else None
    for x in here:
        med = [r["ms"] for r in records if r["method"] == x.name]
        log(f"    {x.name}: {len(med)} queries, median {statistics.median(med):.3f} ms")
    info = {
        "name": m.name,
        "kind": m.kind,
        "shape": list(m.occupied.shape),
        "cells": int(m.occupied.size),
        "free_cells": int((~m.occupied).sum()),
        "queries": len(m.queries),
        "pairs": [[list(s), list(g)] for s, g in m.queries],
        "setup_s": setup_s,
        "adjacent_us": adjacent,
        "grid_search": build,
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


def load_average() -> list[float] | None:
    """The 1, 5 and 15 minute load averages (other work sharing the cores), if known."""
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except OSError:
        return None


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


def timing_note(args: argparse.Namespace) -> str:
    return (
        "every method in this one process, default arguments; one untimed warm-up query "
        f"per method and map; then per query {args.repeats} rounds in which each fast "
        "method runs once, in an order rotating from query to query (its time: the median "
        "of its runs), pure-Python peers once per query; perf_counter, garbage collector "
        f"paused; adjacent-cell queries: {args.adjacent} per map, the bare call timed in 3 "
        f"batches of {args.adjacent_runs} calls each, taking turns; setup (graphs, grid "
        "objects, GridSearch) timed apart"
    )


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    if args.summarise:
        stored = json.loads(args.summarise.read_text())
        print(report(stored))
        growth_plot(stored, args.plot)
        return 0
    started = time.perf_counter()
    load_before = load_average()
    maps = indoor_maps(args.sizes, args.pairs, args.seed)
    notes: list[str] = []
    if args.movingai != "-":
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
        "load_average": {"start": load_before, "end": load_average()},
        "timing": timing_note(args),
        "wall_s": time.perf_counter() - started,
        "methods": [{"name": x.name, "package": x.package, "note": x.note} for x in methods],
        "notes": notes,
        "maps": infos,
        "records": records,
    }
    run = _clean(run)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_json(args.out, run)
    print(report(run))
    print(f"\nwall time {run['wall_s']:.0f} s; records: {args.out}")
    if growth_plot(run, args.plot):
        print(f"plot: {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
