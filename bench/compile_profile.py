"""What an iapf command compiles: every kernel, its specialisations, and the seconds each took.

Runs one ``iapf`` command in this process with a listener on numba's compile events and
prints, per kernel, how many specialisations were compiled, how many distinct argument
types they had, and the seconds spent in it without the kernels it compiled in turn
(``self``), largest first, then the call tree of the compilations above a threshold. Run it
with an empty cache to see what a first run pays for::

    NUMBA_CACHE_DIR=$(mktemp -d) python bench/compile_profile.py plan --scenario indoor
    NUMBA_CACHE_DIR=$(mktemp -d) python bench/compile_profile.py --tree 1 \\
        drive --scenario indoor-box
    python bench/compile_profile.py --json out.json compile   # every record as JSON

A kernel loaded from the cache is not compiled and so not listed.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from collections import defaultdict
from typing import Any

from numba.core import event


class _Recorder(event.Listener):
    """Each compilation as it ends: kernel, argument types, seconds with and without the
    compilations it started."""

    def __init__(self) -> None:
        self.stack: list[list[Any]] = []
        self.records: list[dict[str, Any]] = []

    def on_start(self, ev: event.Event) -> None:
        data = ev.data or {}
        fn = getattr(data.get("dispatcher"), "py_func", None)
        name = f"{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', '?')}"
        self.stack.append([name, str(data.get("args")), time.perf_counter(), 0.0])

    def on_end(self, ev: event.Event) -> None:
        name, args, t0, inner = self.stack.pop()
        total = time.perf_counter() - t0
        if self.stack:
            self.stack[-1][3] += total
        self.records.append(
            {"kernel": name, "args": args, "total": total, "self": total - inner,
             "depth": len(self.stack)}
        )  # fmt: skip


def _tree(records: list[dict[str, Any]], threshold: float) -> list[str]:
    """The compilations as a call tree (a record ends after those it started)."""
    children: dict[int, list[int]] = {}
    waiting: dict[int, list[int]] = {}
    for i, r in enumerate(records):
        children[i] = waiting.pop(r["depth"] + 1, [])
        waiting.setdefault(r["depth"], []).append(i)
    lines: list[str] = []

    def show(i: int, indent: int) -> None:
        r = records[i]
        if r["total"] < threshold:
            return
        lines.append(f"{'  ' * indent}{r['total']:7.2f} s (self {r['self']:5.2f}) {r['kernel']}")
        for c in children[i]:
            show(c, indent + 1)

    for i in waiting.get(0, []):
        show(i, 0)
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--top", type=int, default=30, help="kernels listed (default 30)")
    ap.add_argument("--tree", type=float, help="print the call tree of compilations >= S s")
    ap.add_argument("--json", help="write every record to this file")
    ap.add_argument("command", nargs=argparse.REMAINDER, help="the iapf command and its options")
    args = ap.parse_args()
    recorder = _Recorder()
    event.register("numba:compile", recorder)
    t0 = time.perf_counter()
    from iapf.cli import main as iapf_main

    try:
        status: object = iapf_main(args.command)
    except SystemExit as stop:  # --help, a usage error
        status = stop.code
    wall = time.perf_counter() - t0
    use = resource.getrusage(resource.RUSAGE_SELF)
    records = recorder.records
    per: dict[str, list[Any]] = defaultdict(lambda: [0, set(), 0.0])
    for r in records:
        per[r["kernel"]][0] += 1
        per[r["kernel"]][1].add(r["args"])
        per[r["kernel"]][2] += r["self"]
    internal = sum(v[2] for k, v in per.items() if not k.startswith("iapf."))
    print(
        f"iapf {' '.join(args.command)}: exit {status}, {wall:.1f} s wall, "
        f"{use.ru_utime + use.ru_stime:.1f} s CPU; {len(records)} compilations "
        f"({sum(r['self'] for r in records):.1f} s, {internal:.1f} s of them numba's own "
        f"overloads) of {len(per)} kernels",
        file=sys.stderr,
    )
    print(f"{'self s':>7} {'comp.':>5} {'types':>5}  kernel", file=sys.stderr)
    for name, (n, sigs, self_s) in sorted(per.items(), key=lambda kv: -kv[1][2])[: args.top]:
        print(f"{self_s:7.2f} {n:5d} {len(sigs):5d}  {name}", file=sys.stderr)
    if args.tree is not None:
        print("\n".join(["", *_tree(records, args.tree)]), file=sys.stderr)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"wall": wall, "exit": status, "compilations": records}, f, indent=1)


if __name__ == "__main__":
    main()
