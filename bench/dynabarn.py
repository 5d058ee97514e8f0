"""DynaBARN measured: the challenge's 60 worlds of moving cylinders, every controller.

Run → store → summarise, as ``bench/navigation.py`` does: the ``iapf bench run dynabarn
--drive`` command itself, timed from the outside, then ``iapf bench summarize`` of its
records; beside the table, each world's successes by controller, the worlds that no
controller passes, and for each of those when a cylinder first touches a robot standing
at the start (:func:`iapf.online.dynabarn.start_hit_time`: a world no controller can pass
unless it leaves at once). Everything goes with the machine to
``bench/results/dynabarn.json``.

Published anchor: the ROS 2 / Gazebo port of DynaBARN (github ``Akumar201/DynaBARN``,
``docs/FINDINGS.md``): Nav2 DWB 0.22 and MPPI 0.21 success over the 60 worlds x 3 runs.

Usage::

    python bench/dynabarn.py                          # 60 worlds x seeds 0-2
    python bench/dynabarn.py --worlds 0-19 --seeds 0  # a quicker look
    python bench/dynabarn.py --delay 10               # the cylinders 10 s ahead
    python bench/dynabarn.py --keep --methods iapf,apf,dwa,rpp  # add to the records in --out

Each delay's last run is kept in the JSON (``runs``, by delay).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import shutil
import sys
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

from grid_search import machine
from navigation import run, summarize

ROOT = Path(__file__).resolve().parents[1]
RESULTS = Path(__file__).parent / "results"
OUT = ROOT / "out" / "dynabarn"
PUBLISHED = {"source": "Akumar201/DynaBARN docs/FINDINGS.md (ROS 2, Gazebo, Jackal, 60 x 3)",
             "nav2_dwb": 0.22, "nav2_mppi": 0.21}  # fmt: skip


def per_world(folder: Path, delay: float = 0.0) -> dict[str, Any]:
    """Each world's successes by controller, and the worlds no controller passes (with the
    cylinders ``delay`` seconds ahead of the robot)."""
    from iapf.experiments import load_records
    from iapf.online.dynabarn import start_hit_time

    wins: dict[str, dict[str, list[int]]] = defaultdict(lambda: defaultdict(lambda: [0, 0]))
    for r in load_records(folder).to_pylist():
        cell = wins[r["scenario"]][r["method"]]
        cell[0] += r["status"] == "reached"
        cell[1] += 1
    unpassed = sorted(
        (w for w, by in wins.items() if not any(s for s, _ in by.values())),
        key=lambda w: int(w.rpartition("-")[2]),
    )
    return {
        "worlds": {w: dict(by) for w, by in sorted(wins.items())},
        "unpassed": [
            {
                "world": w,
                "start_hit_s": start_hit_time(
                    int(w.rpartition("-")[2]), horizon=100.0, delay=delay
                ),
            }
            for w in unpassed
        ],
    }


def common(folder: Path) -> dict[str, Any]:
    """Successes by controller over the episodes (world and seed) that every controller
    drove: the fair comparison of runs that stopped short in different places."""
    from iapf.experiments import load_records

    won: dict[tuple[str, int], dict[str, bool]] = defaultdict(dict)
    for r in load_records(folder).to_pylist():
        won[r["scenario"], r["seed"]][r["method"]] = r["status"] == "reached"
    methods = sorted({m for by in won.values() for m in by})
    shared = [by for by in won.values() if len(by) == len(methods)]
    worlds = sorted({int(w.rpartition("-")[2]) for (w, _), by in won.items() if by in shared})
    return {
        "episodes": len(shared),
        "worlds": worlds,
        "success": {m: sum(by[m] for by in shared) for m in methods},
    }


TUNING = range(20, 40)
"""The worlds the passage gate was shaped on (docs/guide/online.md, "DynaBARN"); the rest
are held out."""


def subsets(worlds: dict[str, dict[str, list[int]]]) -> dict[str, dict[str, list[int]]]:
    """Successes and episodes ``[reached, n]`` by controller over the tuning worlds, the
    held-out ones and all."""
    out: dict[str, dict[str, list[int]]] = {}
    for w, by in worlds.items():
        tuning = int(w.rpartition("-")[2]) in TUNING
        for part in ("tuning 20-39" if tuning else "held out 0-19, 40-59", "all"):
            for method, (won, n) in by.items():
                cell = out.setdefault(part, {}).setdefault(method, [0, 0])
                cell[0] += won
                cell[1] += n
    return out


def merge(sources: list[Path], folder: Path, suite: str, methods: str, seeds: str) -> None:
    """One results folder ``folder`` of the records of ``sources`` (folders of runs of the
    same suite and seeds, each with some of ``methods``): the manifest of the design with
    all of them, the records journals one after the other (each episode once)."""
    from iapf.experiments.design import Design
    from iapf.experiments.runner import _check_manifest
    from iapf.experiments.suites import parse_int_list

    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    design = Design(
        (suite,),
        methods=tuple(m.strip() for m in methods.split(",")),
        seeds=tuple(parse_int_list(seeds, "--seeds")),
        drive=True,
    )
    problems = design.problems()
    _check_manifest(folder, design, problems, design.count(problems), print)
    lines: list[str] = []
    seen: set[tuple[str, str, str]] = set()
    for src in sources:
        with open(src / "records.csv", newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
        head = rows[0]
        if not lines:
            lines.append(",".join(head))
        key = [head.index(k) for k in ("scenario", "method", "seed")]
        for row, text in zip(rows[1:], _lines(src / "records.csv")[1:], strict=True):
            k = (row[key[0]], row[key[1]], row[key[2]])
            if k not in seen:
                seen.add(k)
                lines.append(text)
    (folder / "records.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")


def _source(folder: Path) -> dict[str, Any]:
    """What a merged folder holds: its methods and episodes, the wall time from its
    manifest's writing to its last record, and its records' summed episode times."""
    manifest = json.loads((folder / "manifest.json").read_text())
    with open(folder / "records.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    start = time.mktime(time.strptime(manifest["created"][:19], "%Y-%m-%dT%H:%M:%S"))
    end = (folder / "records.csv").stat().st_mtime
    return {
        "folder": str(folder),
        "methods": manifest["design"]["methods"],
        "episodes": len(rows),
        "of": manifest["episodes"],
        "wall_s": end - start,
        "episode_s": sum(float(r["episode_time"] or 0.0) for r in rows),
        "workers": sorted({r["worker"] for r in rows}),
    }


def _lines(path: Path) -> list[str]:
    """The records of a journal, one CSV record a line (a field may hold a newline)."""
    out = []
    with open(path, newline="", encoding="utf-8") as fh:
        for row in csv.reader(fh):
            buf = io.StringIO()
            csv.writer(buf, lineterminator="").writerow(row)
            out.append(buf.getvalue())
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--worlds", default="0-59")
    ap.add_argument("--seeds", default="0-2", help="the laser's noise")
    ap.add_argument("--delay", default="0", help="seconds the cylinders are ahead of the robot")
    ap.add_argument("--methods", help="controllers (default: iapf bench run's)")
    ap.add_argument("--workers", default="2")
    ap.add_argument("--chunk", help="episodes per task (records are written task by task)")
    ap.add_argument(
        "--gallery", type=int, default=3, help="with --merge: worst episodes replayed a controller"
    )
    ap.add_argument(
        "--merge",
        nargs="+",
        metavar="FOLDER",
        help="run nothing: summarise the records of these results folders (runs of the same "
        "worlds and seeds, each with some of --methods) as one run",
    )
    ap.add_argument("--out", default=str(OUT), help="where the records go")
    ap.add_argument("--results", default=str(RESULTS), help="where the JSON and figures go")
    ap.add_argument(
        "--keep",
        action="store_true",
        help="keep the records already in --out (run only the episodes missing there; the "
        "times then cover those only)",
    )
    args = ap.parse_args()
    out_dir, results = Path(args.out), Path(args.results)
    results.mkdir(parents=True, exist_ok=True)
    extra = ["--workers", args.workers, "--seeds", args.seeds]
    extra += ["--methods", args.methods] if args.methods else []
    extra += ["--chunk", args.chunk] if args.chunk else []
    delay = float(args.delay)
    name = "dynabarn" if delay == 0 else f"dynabarn_delay{args.delay}"
    suite = f"dynabarn:worlds={args.worlds},delay={args.delay}"
    if args.merge:  # the records are there: merge them and summarise, run nothing
        if not args.methods:
            raise SystemExit("--merge needs --methods (the merged design's)")
        merge([Path(f) for f in args.merge], out_dir / name, suite, args.methods, args.seeds)
        this = summarize(out_dir / name, name, results, gallery=args.gallery)
        this["merged"] = [_source(Path(f)) for f in args.merge]
        this["command"] = f"iapf bench run {suite} --drive --seeds {args.seeds} (merged)"
    else:
        this = run(name, [suite], extra, out_dir, results, keep=args.keep)
    this["kept"] = args.keep
    this.update(per_world(out_dir / name, delay), delay=delay, figures=name)
    this["subsets"] = subsets(this["worlds"])
    this["common"] = common(out_dir / name)
    path = results / "dynabarn.json"
    runs = json.loads(path.read_text()).get("runs", []) if path.exists() else []
    runs = sorted([r for r in runs if r["delay"] != delay] + [this], key=lambda r: r["delay"])
    out: dict[str, Any] = {
        "machine": machine(),
        "started": time.strftime("%FT%T%z"),
        "command": "python bench/dynabarn.py " + " ".join(sys.argv[1:]),
        "runs": runs,
        "published": PUBLISHED,
    }
    path.write_text(json.dumps(out, indent=1, default=str))
    print("worlds no controller passes:", this["unpassed"])
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
