"""CrowdNav's crossing protocols, every registered controller, beside CrowdNav's table.

Run → store → summarise, as a user does it: one ``iapf bench run`` of the crowdnav suites
(circle and square crossing, the robot invisible and visible to the people, holonomic and
unicycle; the 270-degree laser, and the 360-degree one for the main setting) with the
controllers (``--methods``; default: every registered one, ``orca`` and ``mppi`` too when
they are there), timed from the outside; then the summary of its records by suite, printed
beside the figures Chen et al. publish (C. Chen, Y. Liu, S. Kreiss, A. Alahi,
"Crowd-Robot Interaction: Crowd-aware Robot Navigation with Attention-based Deep
Reinforcement Learning", ICRA 2019: the table of quantitative results over its 500 test
cases, circle crossing, five people, holonomic robot). Everything measured goes with the
machine and the git revision to ``bench/results/crowdnav.json``.

CrowdNav's robot is handed every person's position and velocity; ours senses them with its
laser (the controllers see people as laser hits, or as the tracks a tracker makes where one
is plugged in). A controller handed the true people (``--grid drive.perception=oracle``,
where the drive loop has that option) is run apart, for reference only.

Usage::

    python bench/crowdnav.py                 # 100 cases per setting
    python bench/crowdnav.py --cases 500     # CrowdNav's 500 test cases
    python bench/crowdnav.py --cases 20 --methods iapf,dwa
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from grid_search import machine

from iapf.experiments.drive_summary import drive_label, summarize_drives
from iapf.experiments.driving import drive_parameter_names
from iapf.experiments.records import load_records
from iapf.online import CONTROLLERS
from iapf.online.crowdnav import PEOPLE_KIND

ROOT = Path(__file__).resolve().parents[1]
RESULTS = Path(__file__).parent / "results"
OUT = ROOT / "out" / "crowdnav"
IAPF = [sys.executable, "-m", "iapf.cli"]

PUBLISHED = [  # Chen et al. 2019, quantitative results, circle crossing, 5 people, 500 cases
    {"setting": "invisible", "method": "ORCA", "success": 0.43, "collision": 0.57, "time_s": 10.86},
    {"setting": "invisible", "method": "SARL", "success": 1.00, "collision": 0.00, "time_s": 10.55},
    {"setting": "visible", "method": "ORCA", "success": 0.99, "collision": 0.00, "time_s": 12.29},
    {"setting": "visible", "method": "SARL", "success": 0.99, "collision": 0.01, "time_s": 10.58},
]  # fmt: skip


def settings(cases: int, main_cases: int, people: int) -> list[tuple[str, str]]:
    """(label, suite) of every setting measured: CrowdNav's main one (circle, invisible,
    holonomic) on ``main_cases`` test cases, the others on ``cases``."""
    out = []
    for layout in ("circle", "square"):
        for visible in ("no", "yes"):
            for robot in ("holonomic", "unicycle"):
                label = f"{layout}, {'visible' if visible == 'yes' else 'invisible'}, {robot}"
                main = (layout, visible, robot) == ("circle", "no", "holonomic")
                seeds = f"1000-{999 + (main_cases if main else cases)}"
                opts = f"people={people},seeds={seeds},visible={visible},robot={robot}"
                out.append((label, f"crowdnav:{layout}:{opts}"))
    opts = f"people={people},seeds=1000-{999 + cases},visible=no,robot=holonomic,laser=360"
    out.append(("circle, invisible, holonomic, 360-degree laser", f"crowdnav:circle:{opts}"))
    return out


def _timed(cmd: list[str]) -> tuple[subprocess.CompletedProcess[str], float]:
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True)
    return done, time.perf_counter() - t0


def run(
    suites: list[str], methods: str, workers: str, folder: Path, grid: tuple[str, ...] = ()
) -> dict[str, Any]:
    shutil.rmtree(folder, ignore_errors=True)
    cmd = [*IAPF, "bench", "run", *suites, "--drive", "--methods", methods]
    cmd += ["--workers", workers, "--out", str(folder)] + (["--grid", *grid] if grid else [])
    shown = " ".join(["iapf", *cmd[3:]]).replace(str(ROOT) + "/", "")
    print(f"$ {shown}", flush=True)
    load0 = os.getloadavg()
    done, wall = _timed([*cmd, "--progress", "off", "--json"])
    if done.returncode != 0:
        raise SystemExit(f"{shown} failed ({done.returncode}): {done.stderr[-2000:]}")
    report = json.loads(done.stdout)
    print(f"  {report['recorded']} episodes in {wall:.1f} s wall", flush=True)
    return {"bench_command": shown, "wall_s": wall, "load_before": load0, "run": report}


def _value(e: Any) -> float | None:
    return None if e.n == 0 or e.value != e.value else float(e.value)


def groups(folder: Path, labels: dict[str, str], note: str = "") -> list[dict[str, Any]]:
    """One row per setting and controller, from the records."""
    rows = []
    for g in summarize_drives(load_records(folder), by_suite=True):
        rows.append(
            {
                "setting": labels[g.suite or ""] + note,
                "suite": g.suite,
                "controller": g.method,
                "label": drive_label(g.method),
                "n": g.valid,
                "statuses": g.statuses,
                "success": _value(g.success),
                "collision": _value(g.collision),
                "collision_people": _value(g.collision_moving),
                "collision_static": _value(g.collision_static),
                "timeout": _value(g.timeout),
                "time_s": _value(g.time_s),
                "discomfort": _value(g.discomfort),
                "min_separation_m": _value(g.min_separation_m),
                "length_m": _value(g.length_m),
            }
        )
    return rows


def _f(v: float | None, digits: int = 2) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def table(rows: list[dict[str, Any]]) -> str:
    """The rows as text, CrowdNav's published rows first."""
    head = ["setting", "controller", "n", "success", "collision", "timeout", "time s", "disc.",
            "min sep m", "path m"]  # fmt: skip
    body = [
        [f"{p['setting']} (CrowdNav's table)", p["method"], "500", _f(p["success"]),
         _f(p["collision"]), "-", _f(p["time_s"]), "-", "-", "-"]
        for p in PUBLISHED
    ]  # fmt: skip
    body += [
        [r["setting"], r["label"], str(r["n"]), _f(r["success"]), _f(r["collision"]),
         _f(r["timeout"]), _f(r["time_s"]), _f(r["discomfort"]), _f(r["min_separation_m"]),
         _f(r["length_m"])]
        for r in rows
    ]  # fmt: skip
    widths = [max(len(row[i]) for row in [head, *body]) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)) for row in [head]]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)) for row in body]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=100, help="test cases per setting (seeds 1000+)")
    ap.add_argument("--main-cases", type=int, help="of circle, invisible, holonomic (--cases)")
    ap.add_argument("--people", type=int, default=5)
    ap.add_argument("--methods", default=",".join(CONTROLLERS), help="controllers")
    ap.add_argument(
        "--only", help="settings whose label holds one of these texts, split by ';' (circle, ...)"
    )
    ap.add_argument("--workers", default="2")
    ap.add_argument("--no-oracle", action="store_true", help="skip the oracle reference run")
    ap.add_argument("--out", default=str(OUT), help="where the records go")
    ap.add_argument("--results", default=str(RESULTS), help="where the JSON goes")
    args = ap.parse_args()
    results = Path(args.results)
    results.mkdir(parents=True, exist_ok=True)
    main_cases = args.main_cases or args.cases
    every = settings(args.cases, main_cases, args.people)
    wanted = (args.only or "").split(";")
    chosen = [(lb, s) for lb, s in every if any(w.strip() in lb for w in wanted)]
    labels = {s: lb for lb, s in chosen}
    started = time.strftime("%FT%T%z")
    measured = run([s for _, s in chosen], args.methods, args.workers, Path(args.out))
    rows = groups(Path(args.out), labels)
    oracle = None
    if "drive.perception" in drive_parameter_names() and not args.no_oracle:
        # for reference only: the controllers handed the true people, in the main setting
        main = [(lb, s) for lb, s in chosen if lb == "circle, invisible, holonomic"]
        if main:
            folder = Path(args.out + "-oracle")
            grid = ("drive.perception=oracle",)
            oracle = run([s for _, s in main], args.methods, args.workers, folder, grid)
            rows += groups(folder, labels, ", true people (oracle)")
    text = table(rows)
    print(text, flush=True)
    out = {
        "command": "python bench/crowdnav.py " + " ".join(sys.argv[1:]),
        "machine": machine(),
        "started": started,
        "cases": args.cases,
        "main_cases": main_cases,
        "people": args.people,
        "people_kind": PEOPLE_KIND,
        "methods": args.methods.split(","),
        "published": PUBLISHED,
        "rows": rows,
        "table": text,
        **measured,
        "oracle": oracle,
    }
    path = results / "crowdnav.json"
    path.write_text(json.dumps(out, indent=1, default=str))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
