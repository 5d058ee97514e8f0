"""Potential-field speed: force evaluations, whole IAPF runs, growth, and cold start.

Run → store → summarise, like ``grid_search.py``: every figure is measured here, printed as
a table, and written with the machine to ``bench/results/fields.json``.

- **Force evaluations per second** on the paper's indoor map: the compiled resultant force
  (near-obstacle query, eq. 1-3, tangential redirection) at 200,000 random free points in
  one call, single core.
- **Whole runs** on the indoor map (130 iterations at most): ``run_field`` (global targets
  + stepping, the map already rasterised) and ``iapf.plan`` (everything, measures
  included), with A* and with JPS as the global planner. Medians of 50 warm runs; the
  rasterising on a new copy of the world each time (a world keeps the grids it made).
- **Against pyastar2d**: a whole ``iapf.plan`` beside one pyastar2d query on its planning
  grid, taking turns in one process, with the load average at the start and the end, the
  CPU time beside the wall time, and the default plan split into its stages.
- **Per-step cost against obstacles**: the force at random free points of a 100 x 100 m
  floor holding 10 ... 1,000 random rectangles.
- **Per-step cost against map size**: the force at random free points of seeded grid floors
  (:func:`iapf.scenarios.gridfloor.indoor_grid`, 0.05 m cells) of 128² ... 2048² cells.
- **Cold start**: ``iapf demo`` in a new process with an empty numba cache, then again.

Usage::

    python bench/fields.py            # everything (about two minutes)
    python bench/fields.py --quick    # fewer repetitions, no cold start
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from grid_search import load_average, machine

import iapf
from iapf.field.config import IAPFConfig
from iapf.field.simulate import motion, run_field
from iapf.field.targets import (
    PlanningGrids,
    astar_targets,
    grid_route,
    planning_grids,
    string_pulled,
)
from iapf.field.walk import Motion, force_at
from iapf.io.files import write_json
from iapf.planners import _measure
from iapf.scenarios.gridfloor import indoor_grid

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results"


def _motion(cfg: IAPFConfig, radius: float = 0.0, step: float = 0.3) -> Motion:
    return motion(cfg, iapf.Robot(radius=radius, step=step))


def free_points(world: iapf.World, n: int, seed: int, margin: float = 0.05) -> np.ndarray:
    """``n`` seeded random points at least ``margin`` from every obstacle."""
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = world.bounds
    out: list[np.ndarray] = []
    while len(out) < n:
        p = rng.uniform((x0, y0), (x1, y1), size=(4 * n, 2))
        out.extend(q for q in p if world.clearance(q) > margin)
    return np.array(out[:n])


def evals_per_second(world: iapf.World, points: np.ndarray, repeat: int) -> float:
    """Forces per second of one compiled call over all ``points`` (best of ``repeat``)."""
    m = _motion(IAPFConfig())
    goal = points[0]
    force_at(world.arrays, m, points[:10], goal[0], goal[1], goal[0], goal[1])  # compile
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        force_at(world.arrays, m, points, goal[0], goal[1], goal[0], goal[1])
        best = min(best, time.perf_counter() - t)
    return len(points) / best


def whole_runs(repeat: int) -> dict[str, Any]:
    sc = iapf.builtin("indoor")
    out: dict[str, Any] = {}
    for planner in ("astar", "jps"):
        cfg = IAPFConfig(max_iterations=130, global_planner=planner)
        grids = planning_grids(sc.world, sc.robot.radius, cfg)
        start, goal = np.array(sc.start), np.array(sc.goal)
        run_field(sc.world, start, goal, sc.robot, cfg, grids)
        field_t, plan_t, raster_t = [], [], []
        fresh = [_fresh(sc) for _ in range(repeat)]  # a world keeps its grids: new ones
        for _ in range(repeat):
            world = fresh.pop().world
            t = time.perf_counter()
            planning_grids(world, sc.robot.radius, cfg)
            raster_t.append(time.perf_counter() - t)
            t = time.perf_counter()
            tr = run_field(sc.world, start, goal, sc.robot, cfg, grids)
            field_t.append(time.perf_counter() - t)
            t = time.perf_counter()
            res = iapf.plan(sc, "iapf", config=cfg)
            plan_t.append(time.perf_counter() - t)
        out[planner] = {
            "status": res.status.value,
            "steps": len(tr.path) - 1,
            "rasterise_ms": 1e3 * float(np.median(raster_t)),
            "run_field_ms": 1e3 * float(np.median(field_t)),
            "run_with_raster_ms": 1e3 * float(np.median(np.add(field_t, raster_t))),
            "plan_ms": 1e3 * float(np.median(plan_t)),
        }
    return out


def _fresh(sc: iapf.Scenario) -> iapf.Scenario:
    """``sc`` on a new copy of its world: nothing rasterised or learnt kept from a plan."""
    w = sc.world
    assert isinstance(w, iapf.ShapeWorld)
    return dataclasses.replace(sc, world=iapf.ShapeWorld(w.size, w.rectangles, w.polygons))


def _stages(sc: iapf.Scenario) -> dict[str, Any]:
    """The parts of one default ``iapf.plan`` on ``sc``, each a thunk: rasterising its two
    grids on a new world, the shortest length (its search, then the string-pulling), the
    route behind the targets, the targets from it (turning points, thinning, centring),
    the walk, the measures."""
    cfg = IAPFConfig(**dict(sc.planner))
    r = sc.robot.radius
    start, goal = np.array(sc.start), np.array(sc.goal)
    grids = planning_grids(sc.world, r, cfg)
    tight = PlanningGrids(grids.tight, grids.tight, r, 0.0)
    scfg = IAPFConfig(grid_resolution=cfg.grid_resolution, clearance_margin=0.0, heuristic="octile")
    short_route, short_grid, _ = grid_route(sc.world, tight, start, goal, scfg)
    traj = run_field(sc.world, start, goal, sc.robot, cfg, grids)
    fresh = [_fresh(sc) for _ in range(64)]
    return {
        "rasterise": lambda: planning_grids(fresh.pop().world, r, cfg),
        "shortest: search": lambda: grid_route(sc.world, tight, start, goal, scfg),
        "shortest: pull": lambda: string_pulled(
            sc.world, short_grid, short_route, start, goal, r + 1e-9
        ),
        "targets: search": lambda: grid_route(sc.world, grids, start, goal, cfg),
        "targets: from route": lambda: astar_targets(sc.world, grids, start, goal, r, cfg),
        "walk": lambda: run_field(sc.world, start, goal, sc.robot, cfg, grids),
        "measures": lambda: _measure(sc, traj, 1.0, 0.0),
    }


def _split(med: dict[str, float]) -> dict[str, float]:
    """Stage times from the thunks' medians: the targets without their search, the walk
    without the targets (the thunks nest so)."""
    out = dict(med)
    out["targets: from route"] = med["targets: from route"] - med["targets: search"]
    out["walk"] = med["walk"] - med["targets: from route"]
    return out


def against_pyastar2d(repeat: int, floors: int) -> dict[str, Any]:
    """A whole ``iapf.plan`` (global search, walk, measures) beside one pyastar2d query
    between the same points on the same inflated planning grid, in this process, taking
    turns, on the indoor map and on random floors like it. Medians of wall time and of
    this thread's CPU time (what the other work on a shared machine does not inflate);
    ratio = plan / query. The default plan also on a new copy of its world each time
    (``new world``: its grids rasterised again, nothing learnt kept), and split into its
    stages (CPU time)."""
    try:
        import pyastar2d
    except ImportError:
        return {}
    from iapf.scenarios.generate import random_floor

    load_start = load_average()
    problems = [iapf.builtin("indoor")] + [random_floor(seed)[0] for seed in range(floors)]
    variants = {"default": {}, "octile": {"heuristic": "octile"}, "jps": {"global_planner": "jps"}}
    rows = []
    for sc in problems:
        cfg = IAPFConfig(**dict(sc.planner))
        grid = planning_grids(sc.world, sc.robot.radius, cfg).margin
        weights = np.where(grid.occupied, np.inf, 1.0).astype(np.float32)
        s, g = (tuple(int(v) for v in grid.xy_to_rc(np.array(p))) for p in (sc.start, sc.goal))
        fresh = [_fresh(sc) for _ in range(repeat + 1)]
        # each lambda is called in this iteration only; the defaults bind its values anyway
        calls = {
            "pyastar2d": lambda w=weights, s=s, g=g: pyastar2d.astar_path(
                w, s, g, allow_diagonal=True
            )
        }
        for name, over in variants.items():
            calls[name] = lambda over=over, sc=sc: iapf.plan(sc, "iapf", **over)
        calls["new world"] = lambda fresh=fresh: iapf.plan(fresh.pop(), "iapf")
        stages = _stages(sc)
        calls.update(stages)
        wall: dict[str, list[float]] = {k: [] for k in calls}
        cpu: dict[str, list[float]] = {k: [] for k in calls}
        for f in calls.values():
            f()
        for _ in range(repeat):
            for k, f in calls.items():
                t, c = time.perf_counter(), time.thread_time()
                f()
                cpu[k].append(time.thread_time() - c)
                wall[k].append(time.perf_counter() - t)
        med = {k: 1e3 * float(np.median(wall[k])) for k in calls if k not in stages}
        cpu_med = {k: 1e3 * float(np.median(v)) for k, v in cpu.items()}
        plans = [*variants, "new world"]
        stage_ms = _split({k: cpu_med[k] for k in stages})
        stage_ms["rest"] = cpu_med["default"] - sum(
            v for k, v in stage_ms.items() if k != "rasterise"
        )
        rows.append(
            {
                "scenario": sc.name,
                "cells": int(grid.occupied.size),
                "ms": med,
                "cpu_ms": {k: cpu_med[k] for k in ["pyastar2d", *plans]},
                "ratio": {k: med[k] / med["pyastar2d"] for k in plans},
                "cpu_ratio": {k: cpu_med[k] / cpu_med["pyastar2d"] for k in plans},
                "stages_cpu_ms": stage_ms,
            }
        )
    return {
        "rows": rows,
        "median_ratio": {
            k: float(np.median([r["ratio"][k] for r in rows])) for k in rows[0]["ratio"]
        },
        "median_cpu_ratio": {
            k: float(np.median([r["cpu_ratio"][k] for r in rows])) for k in rows[0]["cpu_ratio"]
        },
        "load_average": {"start": load_start, "end": load_average()},
    }


def per_step_vs_obstacles(counts: list[int], n: int) -> list[dict[str, Any]]:
    rows = []
    for count in counts:
        rng = np.random.default_rng(count)
        lo = rng.uniform(1.0, 97.0, size=(count, 2))
        size = rng.uniform(0.5, 2.0, size=(count, 2))
        world = iapf.ShapeWorld((100.0, 100.0), rectangles=np.hstack([lo, lo + size]).tolist())
        pts = free_points(world, n, seed=1)
        eps = evals_per_second(world, pts, 3)
        rows.append({"rectangles": count, "us_per_eval": 1e6 / eps})
    return rows


def per_step_vs_cells(sizes: list[int], n: int) -> list[dict[str, Any]]:
    rows = []
    for size in sizes:
        grid = iapf.OccupancyGrid(indoor_grid(0, size), resolution=0.05)
        world = iapf.GridWorld(grid)
        pts = free_points(world, n, seed=2)
        eps = evals_per_second(world, pts, 3)
        rows.append({"cells": size * size, "side": size, "us_per_eval": 1e6 / eps})
    return rows


def cold_start() -> dict[str, float]:
    exe = Path(sys.executable).parent / "iapf"
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache, "MPLBACKEND": "Agg"}
        times = []
        for _ in range(2):
            t = time.perf_counter()
            subprocess.run(
                [str(exe), "demo", "--out", out], env=env, check=True, capture_output=True
            )
            times.append(time.perf_counter() - t)
    return {"first_s": times[0], "second_s": times[1]}


def per_step_plot(obstacles: list[dict[str, Any]], cells: list[dict[str, Any]], path: Path) -> None:
    """Two log-log panels: microseconds per force against rectangles and against cells."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, rows, key, label in (
        (axes[0], obstacles, "rectangles", "rectangles on a 100 x 100 m floor"),
        (axes[1], cells, "cells", "cells of a grid floor (0.05 m)"),
    ):
        x = [r[key] for r in rows]
        y = [r["us_per_eval"] for r in rows]
        ax.loglog(x, y, "o-", label=f"measured (k = {_slope(x, y):.2f})")
        ax.loglog(x, [y[0] * v / x[0] for v in x], ":", color="0.5", label="linear (k = 1)")
        ax.set_xlabel(label)
        ax.set_ylabel("microseconds per force evaluation")
        ax.set_ylim(min(y) / 3, max(y) * 30)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.suptitle("Per-step cost of the potential field (one core)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _slope(x: list[float], y: list[float]) -> float:
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    reps = 5 if args.quick else 50
    n = 20_000 if args.quick else 200_000
    indoor = iapf.builtin("indoor").world
    eps = evals_per_second(indoor, free_points(indoor, n, seed=0), 3 if args.quick else 7)
    runs = whole_runs(reps)
    versus = against_pyastar2d(5 if args.quick else 30, 3 if args.quick else 10)
    obstacles = per_step_vs_obstacles([10, 30, 100, 300, 1000], 20_000)
    cells = per_step_vs_cells([128, 512, 1024, 2048], 20_000)
    cold = {} if args.quick else cold_start()
    record = {
        "machine": machine(),
        "indoor_evals_per_second": eps,
        "whole_runs": runs,
        "per_step_vs_obstacles": obstacles,
        "per_step_vs_cells": cells,
        "cold_start": cold,
        "against_pyastar2d": versus,
        "command": " ".join(["python", *sys.argv]),
    }
    RESULTS.mkdir(parents=True, exist_ok=True)
    write_json(RESULTS / "fields.json", record)
    per_step_plot(obstacles, cells, RESULTS / "per_step.png")
    print(f"force evaluations on the indoor map: {eps:,.0f} per second (one core)")
    print("\nwhole IAPF run on the indoor map (medians, ms)")
    print(
        f"{'planner':8} {'status':8} {'steps':>5} {'raster':>7} {'run':>7} {'run+raster':>10} "
        f"{'plan()':>7}"
    )
    for k, v in runs.items():
        print(
            f"{k:8} {v['status']:8} {v['steps']:5d} {v['rasterise_ms']:7.2f} "
            f"{v['run_field_ms']:7.2f} {v['run_with_raster_ms']:10.2f} {v['plan_ms']:7.2f}"
        )
    if versus:
        load = versus["load_average"]
        print(
            "\na whole iapf.plan beside one pyastar2d query on its planning grid (medians, ms; "
            f"load average {load['start']} at the start, {load['end']} at the end)"
        )
        print(
            f"{'scenario':10} {'cells':>6} {'pyastar2d':>9} {'default':>8} {'octile':>7} "
            f"{'jps':>6} {'new world':>9}   ratios wall: default octile jps new; cpu: default"
        )
        for r in versus["rows"]:
            m, q, c = r["ms"], r["ratio"], r["cpu_ratio"]
            print(
                f"{r['scenario']:10} {r['cells']:6d} {m['pyastar2d']:9.2f} {m['default']:8.2f} "
                f"{m['octile']:7.2f} {m['jps']:6.2f} {m['new world']:9.2f}   {q['default']:.2f} "
                f"{q['octile']:.2f} {q['jps']:.2f} {q['new world']:.2f}; {c['default']:.2f}"
            )
        mr, mc = versus["median_ratio"], versus["median_cpu_ratio"]
        print(
            f"median ratio (wall): default (Euclidean A*) {mr['default']:.2f}x, octile A* "
            f"{mr['octile']:.2f}x, JPS {mr['jps']:.2f}x, default on a new world "
            f"{mr['new world']:.2f}x; CPU time: default {mc['default']:.2f}x"
        )
        print("\nwhere a default plan's time goes (CPU ms; rasterise: on a new world only)")
        names = list(versus["rows"][0]["stages_cpu_ms"])
        print(f"{'scenario':10} " + " ".join(f"{n[:12]:>12}" for n in names))
        for r in versus["rows"]:
            st = r["stages_cpu_ms"]
            print(f"{r['scenario']:10} " + " ".join(f"{st[n]:12.3f}" for n in names))
    print("\nper-step cost against obstacles (100 x 100 m floor)")
    for r in obstacles:
        print(f"  {r['rectangles']:5d} rectangles: {r['us_per_eval']:6.2f} us per force")
    k = _slope([r["rectangles"] for r in obstacles], [r["us_per_eval"] for r in obstacles])
    print(f"  growth: time ~ obstacles^{k:.2f}")
    print("\nper-step cost against map size (grid floors, 0.05 m cells)")
    for r in cells:
        print(f"  {r['side']:5d}^2 cells: {r['us_per_eval']:6.2f} us per force")
    k = _slope([r["cells"] for r in cells], [r["us_per_eval"] for r in cells])
    print(f"  growth: time ~ cells^{k:.2f}")
    if cold:
        print(
            f"\ncold start: iapf demo {cold['first_s']:.1f} s with an empty numba cache, "
            f"{cold['second_s']:.1f} s the second time"
        )


if __name__ == "__main__":
    main()
