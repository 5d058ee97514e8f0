"""Safety and smoothness of IAPF beside the classic field and the A* path it follows.

Run → store → summarise, like the other benchmarks: every figure is measured here, printed
as tables and written with the machine to ``bench/results/smoothness.json``.

Suites (defaults, robot and parameters as each suite has them):

- ``builtin``: the five problem cases and the paper's indoor map;
- ``corridors``: the corridors of docs/notes/results.md, 8 m long, 1.2 to 4 m wide, on and
  off the axis;
- ``barn``: BARN's worlds as ROS maps (``../shared/data/barn`` when present, else the
  eight in ``tests/data/barn``), robot radius 0.25 m;
- ``floors``: seeded random floors (shapes), seeds 0-99, two pairs each;
- ``rosfloors``: the same floors rasterised at 0.05 m and read back as ROS maps.

Per suite: success and collisions of each method; total turning (``smoothness_sum``, rad)
and jitter (sign changes of the heading change) of IAPF, of the classic APF on the
problems both reach, and of the A* path IAPF follows (its ``reference_path``); how many
problems IAPF turns or wiggles more than either. Then IAPF at steps of 0.3, 0.1 and
0.05 m on BARN and the built-in cases, with the 0.05 m path also measured on points 0.3 m
apart along it (the same curve at the coarse step's resolution).

Usage::

    python bench/smoothness.py                 # every suite (a few minutes on 2 cores)
    python bench/smoothness.py --suites builtin,corridors --workers 1
"""

from __future__ import annotations

import argparse
import dataclasses
import multiprocessing as mp
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from grid_search import machine

import iapf
from iapf.experiments.suites import parse_suite
from iapf.io.files import write_json
from iapf.metrics import jitter, smoothness

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"
SHARED_BARN = ROOT.parent / "shared" / "data" / "barn"
SUITES = ("builtin", "corridors", "barn", "floors", "rosfloors")
FLOORS = "floors:seeds=0-99,pairs=2"
STEPS = (0.3, 0.1, 0.05)

_PROBLEMS: list[tuple[str, Any]] = []


def corridors() -> list[iapf.Scenario]:
    """The corridors of docs/notes/results.md: walls 8 m long, 1.2 to 4 m apart, rho0 = 1.5 m."""
    out = []
    for width in (1.2, 2.0, 2.6, 3.2, 4.0):
        lo, hi = 4.0 - width / 2, 4.0 + width / 2
        walls = [(6.0, 0.0, 14.0, lo), (6.0, hi, 14.0, 8.0)]
        world = iapf.ShapeWorld((20.0, 8.0), rectangles=walls)
        out.append(iapf.Scenario(f"corridor-{width:g}-axis", world, (2.0, 4.0), (18.0, 4.0)))
        out.append(iapf.Scenario(f"corridor-{width:g}-off", world, (2.0, 3.0), (18.0, 5.0)))
    return out


def problems(suites: list[str], barn: Path, rosfloors: Path | None) -> list[tuple[str, Any]]:
    out: list[tuple[str, Any]] = []
    for suite in suites:
        if suite == "builtin":
            out += [(suite, p) for p in parse_suite("builtin")]
        elif suite == "corridors":
            out += [(suite, sc) for sc in corridors()]
        elif suite == "barn":
            out += [(suite, p) for p in parse_suite(str(barn))]
        elif suite == "floors":
            out += [(suite, p) for p in parse_suite(FLOORS)]
        elif suite == "rosfloors" and rosfloors is not None:
            out += [(suite, p) for p in parse_suite(str(rosfloors))]
    return out


def _scenario(item: Any) -> iapf.Scenario:
    return item if isinstance(item, iapf.Scenario) else item.scenario()


def _measure(res: iapf.PlanResult) -> dict[str, Any]:
    m = res.metrics
    return {
        "status": res.status.value,
        "turn": m.smoothness_sum,
        "jitter": m.jitter,
        "clearance": m.min_clearance,
        "steps": m.steps,
        "ratio": m.length_ratio,
    }


def run_problem(index: int) -> dict[str, Any]:
    suite, item = _PROBLEMS[index]
    sc = _scenario(item)
    row: dict[str, Any] = {"suite": suite, "name": sc.name}
    row["apf"] = _measure(iapf.plan(sc, "apf"))
    imp = iapf.plan(sc, "iapf")
    row["iapf"] = _measure(imp)
    if imp.reference_path is not None:
        ref = imp.reference_path
        row["astar"] = {"turn": smoothness(ref)[0], "jitter": jitter(ref)}
    return row


def _resample(path: np.ndarray, spacing: float) -> np.ndarray:
    seg = np.hypot(*np.diff(path, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    s = np.append(np.arange(0.0, cum[-1], spacing), cum[-1])
    return np.column_stack([np.interp(s, cum, path[:, 0]), np.interp(s, cum, path[:, 1])])


def run_steps(index: int) -> dict[str, Any]:
    suite, item = _PROBLEMS[index]
    sc = _scenario(item)
    row: dict[str, Any] = {"suite": suite, "name": sc.name}
    for step in STEPS:
        robot = dataclasses.replace(sc.robot, step=step)
        limit = int(round(dict(sc.planner).get("max_iterations", 500) * 0.3 / step))
        res = iapf.plan(dataclasses.replace(sc, robot=robot), "iapf", max_iterations=limit)
        row[str(step)] = _measure(res)
        if step == STEPS[-1] and res:
            row[str(step)]["turn_at_0.3"] = smoothness(_resample(res.path, 0.3))[0]
    return row


def _init(items: list[tuple[str, Any]]) -> None:
    _PROBLEMS[:] = items
    from iapf.warmup import compile_kernels

    compile_kernels()


def _pool_map(fn: Any, items: list[tuple[str, Any]], workers: int) -> list[dict[str, Any]]:
    if workers <= 1:
        _init(items)
        return [fn(i) for i in range(len(items))]
    with mp.get_context("fork").Pool(workers, initializer=_init, initargs=(items,)) as pool:
        return pool.map(fn, range(len(items)), chunksize=4)


def _mean(xs: list[float]) -> float:
    return float(np.mean(xs)) if xs else float("nan")


def summarize(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for suite in dict.fromkeys(r["suite"] for r in rows):
        rs = [r for r in rows if r["suite"] == suite]
        ok = [r for r in rs if r["iapf"]["status"] == "reached"]
        both = [r for r in ok if r["apf"]["status"] == "reached"]
        eps = iapf.metrics.HEADING_EPS
        out.append(
            {
                "suite": suite,
                "problems": len(rs),
                "iapf_reached": len(ok),
                "iapf_collided": sum(r["iapf"]["status"] == "collided" for r in rs),
                "apf_reached": sum(r["apf"]["status"] == "reached" for r in rs),
                "apf_collided": sum(r["apf"]["status"] == "collided" for r in rs),
                "iapf_turn": _mean([r["iapf"]["turn"] for r in ok]),
                "iapf_jitter": _mean([r["iapf"]["jitter"] for r in ok]),
                "astar_turn": _mean([r["astar"]["turn"] for r in ok]),
                "astar_jitter": _mean([r["astar"]["jitter"] for r in ok]),
                "both_reached": len(both),
                "iapf_turn_both": _mean([r["iapf"]["turn"] for r in both]),
                "apf_turn_both": _mean([r["apf"]["turn"] for r in both]),
                "iapf_jitter_both": _mean([r["iapf"]["jitter"] for r in both]),
                "apf_jitter_both": _mean([r["apf"]["jitter"] for r in both]),
                "turns_more_than_apf": sum(
                    r["iapf"]["turn"] > r["apf"]["turn"] + eps for r in both
                ),
                "wiggles_more_than_apf": sum(
                    r["iapf"]["jitter"] > r["apf"]["jitter"] for r in both
                ),
                "turns_more_than_astar": sum(
                    r["iapf"]["turn"] > r["astar"]["turn"] + eps for r in ok
                ),
                "wiggles_more_than_astar": sum(
                    r["iapf"]["jitter"] > r["astar"]["jitter"] for r in ok
                ),
                "iapf_clearance": _mean([r["iapf"]["clearance"] for r in ok]),
            }
        )
    return out


def summarize_steps(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for suite in dict.fromkeys(r["suite"] for r in rows):
        rs = [r for r in rows if r["suite"] == suite]
        ok = [r for r in rs if all(r[str(s)]["status"] == "reached" for s in STEPS)]
        entry: dict[str, Any] = {"suite": suite, "problems": len(rs), "reached_at_all": len(ok)}
        for s in STEPS:
            entry[f"turn_{s}"] = _mean([r[str(s)]["turn"] for r in ok])
            entry[f"jitter_{s}"] = _mean([r[str(s)]["jitter"] for r in ok])
            entry[f"collided_{s}"] = sum(r[str(s)]["status"] == "collided" for r in rs)
        entry["turn_0.05_at_0.3"] = _mean([r[str(STEPS[-1])]["turn_at_0.3"] for r in ok])
        out.append(entry)
    return out


def print_tables(summary: list[dict[str, Any]], steps: list[dict[str, Any]]) -> None:
    print("\nIAPF beside the classic APF and the A* path it follows (defaults; turning in rad)")
    head = (
        f"{'suite':10} {'n':>4} {'IAPF ok':>7} {'coll':>4} {'APF ok':>6} {'coll':>4} | "
        f"{'turn IAPF':>9} {'A*':>6} {'jit IAPF':>8} {'A*':>5} | {'both':>4} "
        f"{'turn IAPF':>9} {'APF':>6} {'jit IAPF':>8} {'APF':>5} | {'>APF t/j':>8} "
        f"{'>A* t/j':>8} {'clear':>5}"
    )
    print(head)
    print("-" * len(head))
    for s in summary:
        print(
            f"{s['suite']:10} {s['problems']:4d} {s['iapf_reached']:7d} {s['iapf_collided']:4d} "
            f"{s['apf_reached']:6d} {s['apf_collided']:4d} | {s['iapf_turn']:9.2f} "
            f"{s['astar_turn']:6.2f} {s['iapf_jitter']:8.1f} {s['astar_jitter']:5.1f} | "
            f"{s['both_reached']:4d} {s['iapf_turn_both']:9.2f} {s['apf_turn_both']:6.2f} "
            f"{s['iapf_jitter_both']:8.1f} {s['apf_jitter_both']:5.1f} | "
            f"{s['turns_more_than_apf']:3d}/{s['wiggles_more_than_apf']:<4d} "
            f"{s['turns_more_than_astar']:3d}/{s['wiggles_more_than_astar']:<4d} "
            f"{s['iapf_clearance']:5.2f}"
        )
    print("\nIAPF against the step (problems reached at every step; turning in rad)")
    head = (
        f"{'suite':10} {'n':>4} "
        + " ".join(f"{'turn ' + str(s):>9}" for s in STEPS)
        + f" {'0.05@0.3':>9} "
        + " ".join(f"{'jit ' + str(s):>8}" for s in STEPS)
        + " collided"
    )
    print(head)
    print("-" * len(head))
    for s in steps:
        print(
            f"{s['suite']:10} {s['reached_at_all']:4d} "
            + " ".join(f"{s[f'turn_{t}']:9.2f}" for t in STEPS)
            + f" {s['turn_0.05_at_0.3']:9.2f} "
            + " ".join(f"{s[f'jitter_{t}']:8.1f}" for t in STEPS)
            + " "
            + "/".join(str(s[f"collided_{t}"]) for t in STEPS)
        )


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--suites", default=",".join(SUITES), help=f"of {','.join(SUITES)}")
    ap.add_argument("--barn", type=Path, default=None, help="a BARN folder with pairs.csv")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    suites = [s for s in args.suites.split(",") if s]
    barn = args.barn or (SHARED_BARN if SHARED_BARN.exists() else ROOT / "tests/data/barn")
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        rosfloors = None
        if "rosfloors" in suites:
            rosfloors = Path(tmp) / "rosfloors"
            subprocess.run(
                [
                    str(Path(sys.executable).parent / "iapf"),
                    "generate",
                    "--out",
                    str(rosfloors),
                    "--seeds",
                    "0-99",
                    "--pairs",
                    "2",
                    "--format",
                    "ros",
                ],
                check=True,
                capture_output=True,
            )
        items = problems(suites, barn, rosfloors)
        rows = _pool_map(run_problem, items, args.workers)
        step_items = [it for it in items if it[0] in ("builtin", "barn")]
        step_rows = _pool_map(run_steps, step_items, args.workers)
    summary, steps = summarize(rows), summarize_steps(step_rows)
    record = {
        "machine": machine(),
        "command": " ".join(["python", *sys.argv]),
        "barn": str(barn),
        "seconds": time.perf_counter() - t0,
        "summary": summary,
        "steps": steps,
        "problems": rows,
        "step_problems": step_rows,
    }
    RESULTS.mkdir(parents=True, exist_ok=True)
    write_json(RESULTS / "smoothness.json", record)
    print_tables(summary, steps)
    print(f"\n{time.perf_counter() - t0:.0f} s; records in {RESULTS / 'smoothness.json'}")


if __name__ == "__main__":
    main()
