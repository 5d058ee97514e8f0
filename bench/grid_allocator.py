"""Why the old A* slowed down in a busy process: the allocator's state, measured.

BENCHMARKS.md once recorded iapf's A* 2-3x slower after pure-Python work in the same
process, cause unknown. This script measures the old A* (``grid_legacy.py``, revision
58a928e), which allocated about 62 bytes a cell per query; the same old kernel on arrays
allocated once and cleared by memset (so the difference is what the allocations cost);
and today's :func:`iapf.astar`, which reuses its buffers and clears nothing. One process,
the 1024² indoor floor, the same queries, the three taking turns, in three states:

1. fresh (after one warm-up query each);
2. after one 30 MiB numpy array was freed: glibc then raises its dynamic mmap threshold to
   30 MiB, so later blocks below that come from the heap instead of fresh mmaps;
3. after a pure-Python peer built and dropped a graph (networkx, the 512² floor's move
   graph, as the grid benchmark's peers do).

For each state and search: the median time of the queries and of a query to a
neighbour cell, the page faults and the kernel (system) time per query, the transparent
huge pages faulted in, and whether an 8 MiB ``np.zeros`` is served by a fresh mmap.
``--mallopt`` fixes glibc's mmap threshold at 128 KiB first (``mallopt``), which turns
the dynamic threshold off: every large block is then a fresh mmap.

Usage: ``python bench/grid_allocator.py [--mallopt] [--out bench/results/grid_allocator.json]``
"""

from __future__ import annotations

import argparse
import ctypes
import gc
import resource
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from grid_legacy import BYTES_PER_CELL, KeptBuffers, legacy_astar, legacy_astar_kept
from grid_scoring import corner_free_edges

import iapf
from iapf.io.files import write_json
from iapf.scenarios.gridfloor import indoor_grid, query_pairs

RESULTS = Path(__file__).resolve().parent / "results"
M_MMAP_THRESHOLD = -3  # glibc's mallopt parameter


class MallInfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in (
        "arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks",
        "fordblks", "keepcost",
    )]  # fmt: skip


def libc() -> ctypes.CDLL:
    lib = ctypes.CDLL("libc.so.6")
    lib.mallinfo2.restype = MallInfo2
    return lib


def thp_faults() -> int:
    for line in Path("/proc/vmstat").read_text().splitlines():
        if line.startswith("thp_fault_alloc "):
            return int(line.split()[1])
    return 0


def calloc_is_mmap(lib: ctypes.CDLL, nbytes: int) -> bool:
    """Whether glibc serves an ``np.zeros`` of ``nbytes`` by a fresh mmap (not the heap)."""
    before = lib.mallinfo2().hblkhd
    block = np.zeros(nbytes, dtype=np.uint8)
    mapped = lib.mallinfo2().hblkhd > before
    del block
    return mapped


def one(search: Any, occ: np.ndarray, s: tuple, g: tuple) -> dict[str, float]:
    gc.disable()
    thp = thp_faults()
    r0 = resource.getrusage(resource.RUSAGE_SELF)
    t0 = time.perf_counter()
    search(occ, s, g, heuristic="octile")
    seconds = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_SELF)
    gc.enable()
    return {
        "ms": seconds * 1e3,
        "faults": r1.ru_minflt - r0.ru_minflt,
        "sys_ms": (r1.ru_stime - r0.ru_stime) * 1e3,
        "thp": thp_faults() - thp,
    }


SEARCHES = ("old", "old, arrays kept", "now", "pyastar2d")
ROUNDS = 3


def searches(occ: np.ndarray) -> dict[str, Any]:
    import pyastar2d

    kept = KeptBuffers(occ)
    weights = np.where(occ, np.inf, 1.0).astype(np.float32)
    return {
        "old": legacy_astar,
        "old, arrays kept": lambda o, s, g, heuristic: legacy_astar_kept(o, s, g, kept),
        "now": iapf.astar,
        "pyastar2d": lambda o, s, g, heuristic: pyastar2d.astar_path(weights, s, g, True),
    }


def phase(label: str, occ: np.ndarray, pairs: list, adjacent: tuple, lib: ctypes.CDLL) -> dict:
    """Every search on every query, taking turns in a rotating order, ``ROUNDS`` rounds."""
    found = searches(occ)
    names = list(found)
    per: dict[str, dict[str, list]] = {k: {"q": [], "adj": []} for k in names}
    for i, (s, g) in enumerate([*pairs, adjacent]):
        order = names[i % len(names) :] + names[: i % len(names)]
        runs: dict[str, list] = {k: [] for k in names}
        for _ in range(ROUNDS):
            for name in order:
                runs[name].append(one(found[name], occ, s, g))
        for name in names:  # the median run of this query
            best = sorted(runs[name], key=lambda x: x["ms"])[len(runs[name]) // 2]
            per[name]["adj" if i == len(pairs) else "q"].append(best)
    out: dict[str, Any] = {"state": label, "calloc_8MiB_is_mmap": calloc_is_mmap(lib, 2**23)}
    for name in names:
        q, adj = per[name]["q"], per[name]["adj"]
        out[name] = {
            "query_ms": statistics.median(x["ms"] for x in q),
            "adjacent_ms": adj[0]["ms"],
            "faults_per_query": statistics.median(x["faults"] for x in q),
            "sys_ms_per_query": statistics.mean(x["sys_ms"] for x in q),
            "huge_pages_per_query": statistics.mean(x["thp"] for x in q),
        }
    # the cost of the old per-query allocations: old over kept, query by query
    pairs_of_runs = zip(per["old"]["q"], per["old, arrays kept"]["q"], strict=True)
    ratios = [a["ms"] / b["ms"] for a, b in pairs_of_runs]
    out["old_over_kept"] = statistics.median(ratios)
    return out


def busy_with_peers() -> None:
    """What the grid benchmark's pure-Python peers did before a map: build and query."""
    from grid_methods import FACTORIES

    occ = indoor_grid(0, 512)
    pairs = query_pairs(occ, 2, 1)
    for name in ("pathfinding", "networkx", "scikit-image MCP"):
        method = FACTORIES[name]()
        state = method.prepare(occ)
        for s, g in pairs:
            if method.reset:
                method.reset(state)
            method.solve(state, s, g)
        del state
    gc.collect()


def busy_with_networkx() -> None:
    import networkx as nx

    u, v, w = corner_free_edges(indoor_grid(0, 512))
    graph = nx.Graph()
    graph.add_weighted_edges_from(zip(u.tolist(), v.tolist(), w.tolist(), strict=True))
    del graph
    gc.collect()


def table(results: list[dict]) -> str:
    head = ["state", "search", "query ms", "adjacent ms", "faults/query", "sys ms/query",
            "huge pages/query"]  # fmt: skip
    lines = ["| " + " | ".join(head) + " |", "|---|---|" + "--:|" * 5]
    for r in results:
        for name in SEARCHES:
            x = r[name]
            lines.append(
                f"| {r['state']} | {name} | {x['query_ms']:.1f} | {x['adjacent_ms']:.3f} | "
                f"{x['faults_per_query']:.0f} | {x['sys_ms_per_query']:.2f} | "
                f"{x['huge_pages_per_query']:.1f} |"
            )
    notes = []
    for r in results:
        where = "a fresh mmap" if r["calloc_8MiB_is_mmap"] else "taken from the heap"
        notes.append(
            f"- {r['state']}: old / old with arrays kept = {r['old_over_kept']:.2f} (median "
            f"over queries); an 8 MiB np.zeros is {where}"
        )
    return "\n".join([*lines, "", *notes])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--mallopt", action="store_true", help="fix glibc's mmap threshold first")
    p.add_argument("--pairs", type=int, default=10)
    p.add_argument("--out", type=Path, default=RESULTS / "grid_allocator.json")
    args = p.parse_args(argv)
    lib = libc()
    if args.mallopt:
        lib.mallopt(M_MMAP_THRESHOLD, 128 * 1024)
    occ = indoor_grid(0, 1024)
    pairs = query_pairs(occ, args.pairs, 0)
    free = np.argwhere(~occ[:, :-1] & ~occ[:, 1:])
    r, c = (int(x) for x in free[len(free) // 2])
    adjacent = ((r, c), (r, c + 1))
    legacy_astar(occ, *pairs[0])  # warm-up: kernels loaded
    iapf.astar(occ, *pairs[0])
    cells = (occ.shape[0] + 2) * (occ.shape[1] + 2)
    print(f"old A*: {BYTES_PER_CELL} bytes a cell per query, {BYTES_PER_CELL * cells / 1e6:.0f} "
          f"MB on this {occ.shape[0]}x{occ.shape[1]} floor", file=sys.stderr)  # fmt: skip
    results = [phase("fresh process", occ, pairs, adjacent, lib)]
    block = np.ones(30 * 2**20 // 8)
    del block
    results.append(phase("after a 30 MiB array was freed", occ, pairs, adjacent, lib))
    busy_with_networkx()
    results.append(phase("after a networkx graph was dropped", occ, pairs, adjacent, lib))
    busy_with_peers()
    results.append(phase("after the benchmark's pure-Python peers", occ, pairs, adjacent, lib))
    text = table(results)
    print(("mallopt(M_MMAP_THRESHOLD, 128 KiB) first\n\n" if args.mallopt else "") + text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    command = " ".join(["python", *sys.argv])
    write_json(args.out, {"command": command, "mallopt": args.mallopt, "phases": results})
    return 0


if __name__ == "__main__":
    sys.exit(main())
