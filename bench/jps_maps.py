"""Jump Point Search on MovingAI's city and room maps beside pyastar2d, in one process.

Maps: every city map (``<City>_<n>_<size>.map``, MovingAI's street maps) and every room map
(``<n>room_<id>.map``) that has its ``.scen`` file in ``--movingai DIR``; ``--pairs``
queries from evenly spaced ``.scen`` lines, short and long problems both. Every cost is
checked against an independent optimal cost (scipy's Dijkstra, as ``bench/grid_search.py``
does) and the ``.scen`` length.

Methods, taking turns query by query (``bench/grid_search.py``'s timing, which this script
reuses): ``iapf.jps`` as users call it, ``iapf.jps scans`` (the same search on a scratch of
its own that never holds a jump table: what a query costs on a grid asked about once, or
before :func:`iapf.jps` has built the table), ``GridSearch.jps`` and pyastar2d. The ratio
asked for is ``iapf.jps``'s median time over pyastar2d's, on the same queries in the same
minutes. Apart, per map: the jump table's build time (what :func:`iapf.jps` pays once for
a grid it is asked about often), after how many calls ``iapf.jps`` built it, the
neighbour-cell fixed cost, and a sha256 over the costs of the queries (the same before and
after a change to the search means the same answers).

Usage::

    python bench/jps_maps.py                 # all city and room maps, 20 pairs each
    python bench/jps_maps.py --pairs 5 --repeats 3
"""

from __future__ import annotations

import argparse
import hashlib
import math
import re
import shlex
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from grid_methods import Method, load_methods
from grid_report import markdown_table
from grid_search import (
    Map,
    _clean,
    adjacent_times,
    load_average,
    log,
    machine,
    movingai_maps,
    record,
    references,
    timed_queries,
)
from numpy.typing import NDArray

import iapf
from iapf.io.files import write_json
from iapf.search.common import SHARED_POOL, Scratch, as_occupied, run
from iapf.search.core import pad_free
from iapf.search.jps import SEARCHES
from iapf.search.jumptable import build_table

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
KINDS = {"city": re.compile(r"^[A-Z][A-Za-z]+_\d+_\d+$"), "room": re.compile(r"^\d+room_\d+$")}
TARGET = 1.0 / 3.0  # iapf.jps's median query against pyastar2d's
PEERS = ("GridSearch.jps", "pyastar2d")


def kind_of(name: str) -> str | None:
    """``"city"``, ``"room"`` or None, from a MovingAI map's file name.

    Examples
    --------
    >>> kind_of("Boston_1_512"), kind_of("16room_000"), kind_of("arena2")
    ('city', 'room', None)
    """
    for kind, pattern in KINDS.items():
        if pattern.match(name):
            return kind
    return None


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--movingai",
        type=Path,
        default=ROOT.parent / "shared/data/movingai",
        metavar="DIR",
        help="folder of MovingAI .map/.map.scen files (default: ../shared/data/movingai "
        "beside the repository)",
    )
    p.add_argument("--pairs", type=int, default=20, help="queries per map (default 20)")
    p.add_argument("--repeats", type=int, default=5, help="timed runs per query (default 5)")
    p.add_argument("--adjacent", type=int, default=20, help="neighbour-cell queries per map")
    p.add_argument("--adjacent-runs", type=int, default=21, help="runs per neighbour query")
    p.add_argument("--builds", type=int, default=3, help="jump table builds timed per map")
    p.add_argument("--seed", type=int, default=0, help="seed of the neighbour queries")
    p.add_argument("--out", type=Path, default=RESULTS / "jps_maps.json")
    args = p.parse_args(argv)
    for name in ("pairs", "repeats", "adjacent", "adjacent_runs", "builds"):
        if getattr(args, name) < 1:
            p.error(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    return args


# --- methods -------------------------------------------------------------------------------


def _cells(path: Any) -> NDArray[np.int64] | None:
    return path.cells if len(path.cells) else None


def iapf_jps(built: dict[str, int | None]) -> Method:
    """``iapf.jps(grid, s, g)``; ``built[key]``: the call that built (and first used) a table."""
    calls = {"n": 0}

    def prepare(occ: NDArray[np.bool_]) -> Any:
        SHARED_POOL.spare.clear()  # a new grid, as in a fresh process
        calls["n"] = 0
        return occ

    def call(occ: NDArray[np.bool_], s: tuple[int, int], g: tuple[int, int]) -> Any:
        calls["n"] += 1
        return iapf.jps(occ, s, g)

    def reset(occ: NDArray[np.bool_]) -> None:  # untimed, before each timed run
        key = str(occ.shape) + str(id(occ))
        if built.get(key) is None and SHARED_POOL.spare and SHARED_POOL.spare[-1].table is not None:
            built[key] = calls["n"]

    def solve(occ: NDArray[np.bool_], s: tuple[int, int], g: tuple[int, int]) -> Any:
        return _cells(call(occ, s, g))

    note = "iapf.jps(grid, s, g): as users call it, defaults (octile); optimal, no corner cutting"
    return Method("iapf.jps", "iapf", note, False, prepare, solve, reset, call=call)


def iapf_jps_scans() -> Method:
    """The search of ``iapf.jps`` on a scratch of its own, which never holds a table."""
    search = SEARCHES[True]

    def prepare(occ: NDArray[np.bool_]) -> Any:
        return occ, Scratch((occ.shape[0] + 2) * (occ.shape[1] + 2))

    def call(state: Any, s: tuple[int, int], g: tuple[int, int]) -> Any:
        occ, scratch = state
        occ = as_occupied(occ)
        cols = occ.shape[1] + 2
        free = scratch.padded_free(occ)
        return run(search, free, cols, (s[0] + 1) * cols + s[1] + 1,
                   (g[0] + 1) * cols + g[1] + 1, scratch)  # fmt: skip

    def solve(state: Any, s: tuple[int, int], g: tuple[int, int]) -> Any:
        return _cells(call(state, s, g))

    note = (
        "iapf.jps's scanning search without a jump table (its own scratch): a query on a "
        "grid asked about once, or before iapf.jps has built the table"
    )
    return Method("iapf.jps scans", "iapf", note, False, prepare, solve, call=call)


# --- run -----------------------------------------------------------------------------------


def table_build_ms(occ: NDArray[np.bool_], builds: int) -> float:
    rows, cols = occ.shape[0] + 2, occ.shape[1] + 2
    free = np.empty(rows * cols, dtype=np.bool_)
    pad_free(occ, free)
    seconds = []
    for _ in range(builds):
        t0 = time.perf_counter()
        build_table(free, rows, cols)
        seconds.append(time.perf_counter() - t0)
    return statistics.median(seconds) * 1e3


def cost_hash(costs: list[tuple[str, int, float]]) -> str:
    """sha256 of ``map:query:cost`` lines, costs to 9 decimals (inf as ``inf``).

    Examples
    --------
    >>> cost_hash([("m", 0, 2.0)])[:12]
    'df256f70743d'
    """
    text = "".join(f"{m}:{i}:{c:.9f}\n" for m, i, c in costs)
    return hashlib.sha256(text.encode()).hexdigest()


def run_map(m: Map, methods: list[Method], built: dict[str, int | None], args: Any) -> tuple:
    log(f"{m.name} {m.occupied.shape}: references ...")
    optimal, paths, ref_notes = references(m)
    m.notes.extend(ref_notes)
    states: dict[str, Any] = {}
    for method in methods:
        states[method.name] = method.prepare(m.occupied)
        method.solve(states[method.name], *m.queries[0])  # untimed: the warm-up query
    log(f"  {len(m.queries)} queries x {len(methods)} methods, taking turns ...")
    times, cells, notes = timed_queries(m, methods, states, args)
    m.notes.extend(notes)
    records = [
        record(m, x, i, cells[(x.name, i)], statistics.median(t), len(t), optimal[i])
        for x in methods
        for i in range(len(m.queries))
        if (t := times.get((x.name, i)))
    ]
    log("  neighbour cells ...")
    adjacent = adjacent_times(m, methods, states, args)
    key = str(m.occupied.shape) + str(id(states["iapf.jps"]))
    ours = {r["query"]: r for r in records if r["method"] == "iapf.jps"}
    scans = {r["query"]: r for r in records if r["method"] == "iapf.jps scans"}
    same = [
        cells[("iapf.jps", i)] is not None
        and np.array_equal(cells[("iapf.jps", i)], cells[("iapf.jps scans", i)])
        for i in ours
    ]
    info = {
        "name": m.name,
        "kind": kind_of(m.name),
        "shape": list(m.occupied.shape),
        "free_cells": int((~m.occupied).sum()),
        "blocked": float(m.occupied.mean()),
        "queries": len(m.queries),
        "table_build_ms": table_build_ms(m.occupied, args.builds),
        "table_built_at_call": built.get(key),
        "adjacent_us": adjacent,
        "same_cells_as_scans": int(sum(same)),
        "costs_sha256": cost_hash([(m.name, i, ours[i]["cost"]) for i in sorted(ours)]),
        "scan_costs_sha256": cost_hash([(m.name, i, scans[i]["cost"]) for i in sorted(scans)]),
        "notes": m.notes,
    }
    for x in methods:
        med = statistics.median(r["ms"] for r in records if r["method"] == x.name)
        log(f"    {x.name}: median {med:.3f} ms")
    return records, info


# --- summary -------------------------------------------------------------------------------


def _median(run: dict[str, Any], name: str, method: str) -> float | None:
    ms = [r["ms"] for r in run["records"] if r["map"] == name and r["method"] == method]
    return statistics.median(ms) if ms else None


def _optimal(run: dict[str, Any], name: str, method: str) -> str:
    rs = [r for r in run["records"] if r["map"] == name and r["method"] == method]
    return f"{sum(r['match'] for r in rs)}/{len(rs)}"


def _f(v: float | None, digits: int = 3) -> str:
    if v is None or not math.isfinite(v):
        return "–"
    return f"{v:,.0f}" if abs(v) >= 10 ** (digits - 1) else f"{v:.{digits}g}"


def rows(run: dict[str, Any]) -> list[dict[str, Any]]:
    """One summary per map: medians, ratios to pyastar2d, neighbour cost, table build."""
    out = []
    for mi in run["maps"]:
        name = mi["name"]
        med = {x: _median(run, name, x) for x in ("iapf.jps", "iapf.jps scans", *PEERS)}
        ref = med["pyastar2d"]
        ratio = {
            x: (med[x] / ref if med[x] is not None and ref else None)
            for x in ("iapf.jps", "iapf.jps scans", "GridSearch.jps")
        }
        out.append({"map": mi, "median_ms": med, "ratio": ratio})
    return out


def summary_table(run: dict[str, Any]) -> str:
    body = []
    for r in rows(run):
        mi, med, ratio = r["map"], r["median_ms"], r["ratio"]
        met = ratio["iapf.jps"] is not None and ratio["iapf.jps"] <= TARGET
        body.append(
            [mi["name"], mi["kind"], f"{100 * mi['blocked']:.0f} %", _f(med["iapf.jps"]),
             _f(med["pyastar2d"]), f"{_f(ratio['iapf.jps'])}×", "yes" if met else "**no**",
             f"{_f(ratio['iapf.jps scans'])}×", f"{_f(ratio['GridSearch.jps'])}×",
             _optimal(run, mi["name"], "iapf.jps")]
        )  # fmt: skip
    return markdown_table(
        ["map", "kind", "blocked", "iapf.jps ms", "pyastar2d ms", "ratio", "≤ 0.333×",
         "scans only", "GridSearch.jps", "optimal"],
        body,
    )  # fmt: skip


def fixed_cost_table(run: dict[str, Any]) -> str:
    body = []
    for mi in run["maps"]:
        a = mi["adjacent_us"]
        body.append(
            [mi["name"], _f(a.get("iapf.jps")), _f(a.get("iapf.jps scans")),
             _f(a.get("GridSearch.jps")), _f(a.get("pyastar2d")), _f(mi["table_build_ms"]),
             _f(mi["table_built_at_call"]), f"{mi['same_cells_as_scans']}/{mi['queries']}",
             f"`{mi['costs_sha256'][:12]}`"]
        )  # fmt: skip
    return markdown_table(
        ["map", "iapf.jps µs", "scans µs", "GridSearch.jps µs", "pyastar2d µs",
         "table build ms", "table built at call", "same cells as scans", "costs sha256"],
        body,
    )  # fmt: skip


def report(run: dict[str, Any]) -> str:
    load = run["load_average"]
    return "\n".join(
        [
            f"- load average (1, 5, 15 min) at the start {load['start']}, at the end "
            f"{load['end']}; wall time {run['wall_s']:.0f} s",
            f"- timing: {run['timing']}",
            *[f"- {x['name']}: {x['note']}" for x in run["methods"]],
            *[f"- {n}" for n in run["notes"]],
            "",
            summary_table(run),
            "",
            fixed_cost_table(run),
        ]
    )


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    started = time.perf_counter()
    load_before = load_average()
    log(f"load average at the start: {load_before}")
    found, notes = movingai_maps(args.movingai, args.pairs)
    maps = [m for m in found if kind_of(m.name)]
    if not maps:
        print(f"jps_maps: error: no city or room map with a .scen file in {args.movingai}")
        return 2
    peers, notes_peers = load_methods(list(PEERS))
    notes += notes_peers
    built: dict[str, int | None] = {}
    methods = [iapf_jps(built), iapf_jps_scans(), *peers]
    records, infos = [], []
    for m in maps:
        recs, info = run_map(m, methods, built, args)
        records += recs
        infos.append(info)
    all_costs = [(r["map"], r["query"], r["cost"]) for r in records if r["method"] == "iapf.jps"]
    out = {
        "command": shlex.join(["python", "bench/jps_maps.py", *sys.argv[1:]]),
        "machine": machine(),
        "load_average": {"start": load_before, "end": load_average()},
        "timing": "bench/grid_search.py's: "
        f"an untimed warm-up query per method and map, then per query {args.repeats} rounds "
        "in which each method runs once, in an order rotating from query to query (its "
        "time: the median of its runs), perf_counter, garbage collector paused; neighbour "
        f"cells: {args.adjacent} queries per map, {args.adjacent_runs} bare calls between "
        f"two clock reads, 3 batches taking turns; jump table build: median of {args.builds}",
        "wall_s": time.perf_counter() - started,
        "methods": [{"name": x.name, "package": x.package, "note": x.note} for x in methods],
        "notes": notes,
        "maps": infos,
        "costs_sha256": cost_hash(all_costs),
        "all_optimal": all(r["match"] for r in records if r["method"] != "pyastar2d"),
        "records": records,
    }
    out = _clean(out)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_json(args.out, out)
    print(report(out))
    print(f"\nall costs sha256 {out['costs_sha256']}; records: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
