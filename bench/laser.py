"""The laser: nanoseconds a beam, beam by beam against the bucket walk, and beside ir-sim.

Run → store → summarise: every figure is measured here, printed, and written with the
machine and its load to ``bench/results/laser.json``.

- **Worlds**: a box world (20 x 20 m, 30 rectangles), a polygon world (12 x 12 m, 60 rotated
  0.6 m squares) and a BARN world (``tests/data/barn/world_4.yaml``, the grid world that a
  BARN drive casts against), each from 40 seeded free poses, with no people and with ten
  people (discs of 0.3 m, 1 to 5 m from the scanner, in view). The scanner: 1,081 beams
  over 270 deg, 10 m, as the online scenarios' laser.
- **Beam by beam**: the fan (``iapf.online.raycast``: the world cast part by part, each
  part on the beams inside the angle it subtends) against the cell walk that it replaced
  (``method="cells"``) and the bucket walk before that (``iapf.online.laser.cast_reference``):
  every range bit for bit, without noise and with the laser's seeded noise, and the same
  through ``iapf.online.laser.sense``.
- **Speed**: CPU time (``time.thread_time``) of whole scans, the best of several rounds over
  all poses, the casters interleaved; nanoseconds a beam: the bucket walk, the cell walk and
  the fan called from Python as ``scan_ranges``, the fan's compiled loop alone (every pose
  cast inside one compiled call: no Python, no dispatch), and ``sense`` as the simulator
  calls it (the scan's Python wrapper and its ``Scan`` included).
- **ir-sim** (2.12, its ``lidar2d``), when it is installed in the same interpreter: the same
  worlds (every box and polygon of the packed world as an ir-sim polygon, the people as
  ir-sim circles), the same poses, one process, timed against ``sense``; its ranges are
  compared with ours (misses: ir-sim reads ``range_max`` and flags the beam invalid, we
  read ``inf``), and the ratio of time a scan is printed. ir-sim draws a circle as a
  polygon (shapely's buffer), so with people a few ranges differ by up to a millimetre:
  the table says how many and by how much.

Usage::

    python bench/laser.py            # the whole table (about a minute; more with ir-sim)
    python bench/laser.py --quick    # fewer poses and rounds
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from grid_search import _clean, load_average, machine

from iapf.online.laser import Laser
from iapf.online.messages import beam_units
from iapf.world.gridworld import GridWorld
from iapf.world.shapes import ShapeWorld

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
OUT = HERE / "results" / "laser.json"
BARN = ROOT / "tests" / "data" / "barn" / "world_4.yaml"
LASER = Laser(beams=1081, fov=1.5 * math.pi, range_max=10.0, noise=0.0)


def _squares(rng: np.random.Generator, n: int, side: float, size: float) -> list[list[tuple]]:
    out = []
    for _ in range(n):
        cx, cy = rng.uniform(0.8, size - 0.8, 2)
        th, h = rng.uniform(0, math.pi / 2), side / 2
        out.append(
            [
                (
                    cx + h * (math.cos(th + k * math.pi / 2) - math.sin(th + k * math.pi / 2)),
                    cy + h * (math.sin(th + k * math.pi / 2) + math.cos(th + k * math.pi / 2)),
                )
                for k in range(4)
            ]
        )
    return out


def worlds() -> dict[str, Any]:
    """The three worlds of the table."""
    from iapf.io.maps import read_any_map

    rng = np.random.default_rng(7)
    rects = []
    for _ in range(30):
        x, y = rng.uniform(1, 17, 2)
        rects.append((x, y, x + rng.uniform(0.2, 2.0), y + rng.uniform(0.2, 2.0)))
    return {
        "boxes": ShapeWorld((20.0, 20.0), rectangles=rects),
        "polygons": ShapeWorld((12.0, 12.0), polygons=_squares(rng, 60, 0.6, 12.0)),
        "barn": GridWorld(read_any_map(BARN)),
    }


def poses(world: Any, n: int, seed: int) -> list[tuple[float, float, float]]:
    """``n`` seeded poses at least 0.3 m from every obstacle."""
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = world.bounds
    out: list[tuple[float, float, float]] = []
    while len(out) < n:
        x, y = rng.uniform(x0 + 0.3, x1 - 0.3), rng.uniform(y0 + 0.3, y1 - 0.3)
        if world.clearance(np.array([x, y])) > 0.3:
            out.append((float(x), float(y), float(rng.uniform(-math.pi, math.pi))))
    return out


def crowd(world: Any, pose: tuple[float, float, float], seed: int) -> np.ndarray:
    """Ten people (0.3 m) in free space 1 to 5 m from ``pose``, within its field of view."""
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = world.bounds
    out: list[tuple[float, float, float]] = []
    while len(out) < 10:
        d, a = rng.uniform(1.0, 5.0), pose[2] + rng.uniform(-0.7, 0.7) * LASER.fov
        x, y = pose[0] + d * math.cos(a), pose[1] + d * math.sin(a)
        if x0 < x < x1 and y0 < y < y1 and world.clearance(np.array([x, y])) > 0.35:
            out.append((x, y, 0.3))
    return np.array(out)


def _casters(world: Any) -> tuple[Any, Any, Any, Any]:
    """The fan (``scan_ranges`` as the laser picks it), the cell walk that it replaced,
    the bucket walk before that, and the laser's ``sense`` as a simulator calls it."""
    from iapf.online.laser import cast_reference, index_of, sense
    from iapf.online.raycast import scan_ranges

    packed, ix = world.arrays, index_of(world.arrays)
    angles = LASER.angles()
    ca, sa = beam_units(float(angles[0]), LASER.increment, LASER.beams)
    a0, inc, reach = float(angles[0]), LASER.increment, LASER.range_max

    def new(p: tuple[float, float, float], discs: np.ndarray, noise: float = 0.0) -> np.ndarray:
        return scan_ranges(ix, discs, p[0], p[1], p[2], ca, sa, a0, inc, reach, noise, 1, 2)

    def cells(p: tuple[float, float, float], discs: np.ndarray, noise: float = 0.0) -> np.ndarray:
        return scan_ranges(
            ix, discs, p[0], p[1], p[2], ca, sa, a0, inc, reach, noise, 1, 2, method="cells"
        )

    def old(p: tuple[float, float, float], discs: np.ndarray, noise: float = 0.0) -> np.ndarray:
        return cast_reference(packed, discs, p[0], p[1], p[2], ca, sa, reach, noise, 1, 2)

    lasers = {0.0: LASER, 0.01: dataclasses.replace(LASER, noise=0.01)}

    def call(p: tuple[float, float, float], discs: np.ndarray, noise: float = 0.0) -> np.ndarray:
        pose = np.array(p)
        return sense(packed, discs, pose, lasers[noise], seed=1, step=2, time=0.0).ranges

    return new, cells, old, call


def _kernel_ns(world: Any, cases: list[tuple[Any, np.ndarray]], rounds: int) -> float:
    """CPU ns a beam of the fan's compiled loop alone: every case cast inside one compiled
    call, so neither Python nor the dispatch to compiled code is counted."""
    from iapf.online.laser import index_of

    ix = index_of(world.arrays)
    angles = LASER.angles()
    ca, sa = beam_units(float(angles[0]), LASER.increment, LASER.beams)
    poses_ = np.array([p for p, _ in cases], dtype=np.float64).reshape(-1, 3)
    people = max(len(d) for _, d in cases)
    discs = np.zeros((len(cases), people, 3))
    for k, (_, d) in enumerate(cases):
        discs[k, : len(d)] = d
        discs[k, len(d) :, 2] = -1.0  # unused rows: a disc that no beam meets
    args = (ix.prim, ix.boxes, ix.eps, poses_, discs, ca, sa, float(angles[0]), LASER.increment)
    _fan_loop(*args, LASER.range_max, 1)
    best = math.inf
    for _ in range(rounds):
        t0 = time.thread_time()
        _fan_loop(*args, LASER.range_max, 5)
        best = min(best, (time.thread_time() - t0) / (5 * len(cases) * LASER.beams) * 1e9)
    return best


def _fan_loop(*args: Any) -> float:
    global _FAN_LOOP
    if _FAN_LOOP is None:
        _FAN_LOOP = _compile_fan_loop()
    return float(_FAN_LOOP(*args))


_FAN_LOOP: Any = None


def _compile_fan_loop() -> Any:
    import numba

    from iapf.online.raycast import _disc_ranges, _fan

    @numba.njit
    def loop(prim, boxes, eps, poses_, discs, ca, sa, a0, inc, reach, times):  # type: ignore[no-untyped-def]
        out = np.empty(len(ca))
        total = 0.0
        for _ in range(times):
            for k in range(len(poses_)):
                ox, oy, yaw = poses_[k, 0], poses_[k, 1], poses_[k, 2]
                _fan(prim, boxes, eps, ox, oy, yaw, ca, sa, a0, inc, reach, out)
                _disc_ranges(discs[k], ox, oy, yaw, ca, sa, a0, inc, reach, out)
                total += out[0]
        return total

    return loop


def _best_ns(fn: Any, cases: list[tuple[Any, np.ndarray]], rounds: int) -> float:
    """Least CPU nanoseconds a beam over ``rounds`` rounds of all cases."""
    best = math.inf
    for _ in range(rounds):
        t0 = time.thread_time()
        for p, discs in cases:
            fn(p, discs)
        best = min(best, (time.thread_time() - t0) / (len(cases) * LASER.beams) * 1e9)
    return best


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.array_equal(a, b))


def irsim_env(world: Any, discs: np.ndarray, folder: Path) -> Any:
    """An ir-sim environment of the packed world's boxes and polygons and the discs."""
    import irsim
    import yaml

    w = world.arrays
    shapes, states = [], []
    for x0, y0, x1, y1 in w.box.tolist():
        shapes.append({"name": "polygon", "vertices": [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]})
        states.append([0.0, 0.0, 0.0])
    for q in range(len(w.poly_start) - 1):
        e = slice(int(w.poly_start[q]), int(w.poly_start[q + 1]))
        shapes.append({"name": "polygon", "vertices": np.column_stack([w.ax[e], w.ay[e]]).tolist()})
        states.append([0.0, 0.0, 0.0])
    for x, y, r in discs:
        shapes.append({"name": "circle", "radius": float(r)})
        states.append([float(x), float(y), 0.0])
    bx0, by0, bx1, by1 = world.bounds
    spec = {
        "world": {
            "height": float(by1 - by0),
            "width": float(bx1 - bx0),
            "offset": [float(bx0), float(by0)],
            "step_time": 0.05,
            "collision_mode": "unobstructed",
        },
        "robot": [
            {
                "kinematics": {"name": "diff"},
                "shape": {"name": "circle", "radius": 0.01},
                "state": [float(bx0 + 1), float(by0 + 1), 0.0],
                "sensors": [
                    {
                        "name": "lidar2d",
                        "range_min": 0.0,
                        "range_max": LASER.range_max,
                        "angle_range": LASER.fov,
                        "number": LASER.beams,
                    }
                ],
            }
        ],
        "obstacle": [
            {
                "number": len(shapes),
                "distribution": {"name": "manual"},
                "kinematics": {"name": "static"},
                "shape": shapes,
                "state": states,
            }
        ],
    }
    path = folder / "world.yaml"
    path.write_text(yaml.safe_dump(spec))
    return irsim.make(str(path), display=False, log_level="ERROR")


def irsim_scan(env: Any, pose: tuple[float, float, float]) -> np.ndarray:
    lidar = env.robot.sensors[0]
    lidar.step(np.array([[pose[0]], [pose[1]], [pose[2]]]))
    return np.where(lidar.valid, lidar.range_data, np.inf)


def compare_irsim(world: Any, cases: list[tuple[Any, np.ndarray]], rounds: int) -> dict[str, Any]:
    """ir-sim beside the cell index on the same poses (one crowd for all poses)."""
    new, _, _, call = _casters(world)
    discs = cases[0][1]
    with tempfile.TemporaryDirectory() as tmp:
        env = irsim_env(world, discs, Path(tmp))
        irsim_scan(env, cases[0][0])
        worst, differing = 0.0, 0
        for p, _d in cases:
            a, b = new(p, discs), irsim_scan(env, p)
            hit = np.isfinite(a) & np.isfinite(b)
            if not np.array_equal(np.isfinite(a), np.isfinite(b)):
                differing += int(np.sum(np.isfinite(a) != np.isfinite(b)))
            diff = np.abs(a[hit] - b[hit])
            differing += int(np.sum(diff > 1e-9))
            worst = max(worst, float(diff.max(initial=0.0)))
        t_irsim = math.inf
        for _ in range(rounds):
            t0 = time.thread_time()
            for p, _d in cases:
                irsim_scan(env, p)
            t_irsim = min(t_irsim, (time.thread_time() - t0) / (len(cases) * LASER.beams) * 1e9)
        env.end(0) if hasattr(env, "end") else None
    t_new = _best_ns(lambda p, _d: call(p, discs), cases, max(rounds, 5))
    return {
        "irsim_ns_per_beam": t_irsim,
        "iapf_ns_per_beam": t_new,  # sense(), as the simulator calls it
        "ratio": t_irsim / t_new,
        "beams_compared": len(cases) * LASER.beams,
        "beams_differing": differing,
        "max_abs_difference_m": worst,
    }


def run(quick: bool) -> dict[str, Any]:
    n_poses, rounds = (12, 3) if quick else (40, 7)
    try:
        import irsim

        irsim_version: str | None = getattr(irsim, "__version__", None) or "installed"
    except ImportError:
        irsim_version = None
    from iapf.online.laser import index_of

    index_of(ShapeWorld((2.0, 2.0)).arrays)  # load the index's kernels before timing a build
    rows: list[dict[str, Any]] = []
    for name, world in worlds().items():
        t0 = time.perf_counter()
        ix = index_of(world.arrays)
        build_ms = (time.perf_counter() - t0) * 1e3
        new, cells, old, call = _casters(world)
        ps = poses(world, n_poses, seed=len(name))
        for people in (0, 10):
            cases = [
                (p, crowd(world, p, i) if people else np.empty((0, 3))) for i, p in enumerate(ps)
            ]
            same = all(
                _same(new(p, d), old(p, d))
                and _same(cells(p, d), old(p, d))
                and _same(call(p, d), old(p, d))
                for p, d in cases
            )
            same_noisy = all(
                _same(new(p, d, 0.01), old(p, d, 0.01))
                and _same(cells(p, d, 0.01), old(p, d, 0.01))
                and _same(call(p, d, 0.01), old(p, d, 0.01))
                for p, d in cases
            )
            t_old, t_cells, t_new, t_call = math.inf, math.inf, math.inf, math.inf
            for _ in range(rounds):  # interleaved: a busy spell slows all
                t_old = min(t_old, _best_ns(old, cases, 1))
                t_cells = min(t_cells, _best_ns(cells, cases, 1))
                t_new = min(t_new, _best_ns(new, cases, 1))
                t_call = min(t_call, _best_ns(call, cases, 1))
            row: dict[str, Any] = {
                "world": name,
                "people": people,
                "parts": len(ix.prim),
                "cell_m": ix.cell,
                "cells": ix.nx * ix.ny,
                "build_ms": build_ms,
                "poses": len(cases),
                "bit_identical": same,
                "bit_identical_with_noise": same_noisy,
                "old_ns_per_beam": t_old,
                "cells_ns_per_beam": t_cells,
                "new_ns_per_beam": t_new,
                "call_ns_per_beam": t_call,
                "kernel_ns_per_beam": _kernel_ns(world, cases, rounds),
                "speedup": t_cells / t_new,
            }
            if irsim_version is not None:
                # one crowd for every pose: ir-sim's obstacles are fixed when it is made
                fixed = [(p, cases[0][1]) for p, _ in cases[: max(4, len(cases) // 4)]]
                if people:
                    fixed = [(p, cases[0][1]) for p in _facing(world, cases[0][1], len(fixed))]
                row["irsim"] = compare_irsim(world, fixed, max(1, rounds // 3))
            rows.append(row)
            print(_line(row), flush=True)
    return {
        "command": "python bench/laser.py" + (" --quick" if quick else ""),
        "machine": machine(),
        "load_average": load_average(),
        "laser": {"beams": LASER.beams, "fov_rad": LASER.fov, "range_max_m": LASER.range_max},
        "irsim": irsim_version,
        "table": rows,
    }


def _facing(world: Any, discs: np.ndarray, n: int) -> list[tuple[float, float, float]]:
    """``n`` free poses 1.5 to 4 m from the crowd's centre, facing it."""
    rng = np.random.default_rng(11)
    c = discs[:, :2].mean(axis=0)
    x0, y0, x1, y1 = world.bounds
    out: list[tuple[float, float, float]] = []
    while len(out) < n:
        d, a = rng.uniform(1.5, 4.0), rng.uniform(-math.pi, math.pi)
        x, y = c[0] + d * math.cos(a), c[1] + d * math.sin(a)
        if not (x0 < x < x1 and y0 < y < y1) or world.clearance(np.array([x, y])) < 0.3:
            continue
        if np.min(np.hypot(discs[:, 0] - x, discs[:, 1] - y) - discs[:, 2]) < 0.3:
            continue
        out.append((x, y, a + math.pi))
    return out


def _line(r: dict[str, Any]) -> str:
    s = (
        f"{r['world']:9s} people {r['people']:2d}  bucket walk {r['old_ns_per_beam']:6.1f}  "
        f"cell walk {r['cells_ns_per_beam']:6.1f}  fan {r['new_ns_per_beam']:5.1f} "
        f"(kernel {r['kernel_ns_per_beam']:5.1f}, sense() {r['call_ns_per_beam']:5.1f}) "
        f"ns a beam ({r['speedup']:.1f}x the cell walk)  "
        f"bit-identical {r['bit_identical']}/{r['bit_identical_with_noise']}"
    )
    if "irsim" in r:
        i = r["irsim"]
        s += (
            f"  | ir-sim {i['irsim_ns_per_beam']:8.0f} ns a beam, {i['ratio']:.0f}x; "
            f"{i['beams_differing']} of {i['beams_compared']} beams differ "
            f"(max {i['max_abs_difference_m']:.2g} m)"
        )
    return s


def control_step(name: str = "lab-crowd") -> dict[str, Any]:
    """CPU milliseconds of each part of every control step of an ``iapf`` drive of
    ``name`` (the drive loop unrolled, as ``bench/online.py`` does): the scan, the
    navigator's tick (belief update, blocked-path test, controller), the simulator's step."""
    from iapf.online import Twist
    from iapf.online.controllers import GoalChecker, ProgressChecker, make_controller
    from iapf.online.drive import _belief, drive, resolve_scenario
    from iapf.online.navigator import Navigator
    from iapf.online.pedestrians import Crowd
    from iapf.online.planning import PlanningConfig
    from iapf.online.sim import Truth, initial_state, sense, step

    sc = resolve_scenario(name)
    drive(sc, "iapf", time_limit=1.0)  # load the compiled kernels
    truth = Truth(sc.truth, Crowd(sc.people), sc.robot, sc.laser)
    nav = Navigator(
        _belief(sc, sc.known, sc.laser),
        make_controller("iapf", sc.robot, truth.dt),
        sc.goal,
        sc.robot.radius,
        PlanningConfig(),
        GoalChecker(),
        ProgressChecker(),
    )
    state = initial_state(truth, sc.start)
    parts: dict[str, list[float]] = {"sense": [], "tick": [], "step": [], "total": []}
    for _ in range(int(sc.time_limit * truth.rate)):
        plans = len(nav.events)
        t0 = time.thread_time()
        scan = sense(truth, state)
        t1 = time.thread_time()
        cmd, end = nav.tick(state.pose, Twist(*state.velocity), scan, state.time)
        t2 = time.thread_time()
        if end:
            break
        nxt = step(truth, state, cmd.twist)
        t3 = time.thread_time()
        state = nxt
        if len(nav.events) != plans:
            continue  # a replan: counted apart by bench/online.py
        for key, v in (
            ("sense", t1 - t0),
            ("tick", t2 - t1),
            ("step", t3 - t2),
            ("total", t3 - t0),
        ):
            parts[key].append(v * 1e3)
    return {
        "scenario": name,
        "people": len(sc.people),
        "beams": sc.laser.beams,
        "steps": len(parts["total"]),
        "median_ms": {k: float(np.median(v)) for k, v in parts.items()},
        "mean_ms": {k: float(np.mean(v)) for k, v in parts.items()},
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer poses and rounds")
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument(
        "--step", action="store_true", help="only time the parts of a control step and print"
    )
    args = ap.parse_args(argv)
    if args.step:
        print(json.dumps(control_step(), indent=1))
        return 0
    print(f"load average {os.getloadavg()}", flush=True)
    res = run(args.quick)
    print(f"load average {os.getloadavg()}; ir-sim: {res['irsim'] or 'not installed'}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(_clean(res), indent=2) + "\n", encoding="utf-8")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
