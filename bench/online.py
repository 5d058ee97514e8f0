"""Online driving speed and every registered controller on the four online scenarios.

Run → store → summarise: every figure is measured here, printed, and written with the
machine to ``bench/results/online.json``.

- **One control step** of ``iapf`` as a robot runs it: the scan (1,081 beams, 270 deg,
  10 m, exact ray casting against the world and the people), the update of the robot's map
  (marking and clearing along every beam), the blocked-path test, the field from the
  sensed obstacles and the command. Every step of a ``lab-crowd`` drive (ten people),
  pinned to one core; steps that replanned are counted apart. Wall-clock and CPU time
  (``time.thread_time``: a busy machine's preemption inflates only the first).
- **A run with ten people** against the clock: simulated seconds per wall-clock second of
  ``drive("lab-crowd", "iapf")`` (ten social-force pedestrians, 20 Hz, 5 physics
  sub-steps, swept-footprint collision checks), best of three.
- **The table**: every registered controller (``iapf``, ``apf``, ``dwa``, ``rpp`` and
  any a plugin adds) on each online scenario with the unicycle: status, time to goal,
  minimum clearance (static and moving), replans, step time.

Usage::

    python bench/online.py            # everything (about two minutes)
    python bench/online.py --quick    # one repetition
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from grid_search import machine

from iapf.online import CONTROLLERS, Twist, online_names
from iapf.online.controllers import GoalChecker, ProgressChecker, make_controller
from iapf.online.drive import _belief, drive, resolve_scenario
from iapf.online.navigator import Navigator
from iapf.online.pedestrians import Crowd
from iapf.online.planning import PlanningConfig
from iapf.online.sim import Truth, initial_state, sense, step

OUT = Path(__file__).parent / "results" / "online.json"


def control_steps(name: str = "lab-crowd") -> dict[str, Any]:
    """Time sense + tick for every step of a drive (the drive loop, unrolled)."""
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
    wall, cpu, replan_wall = [], [], []
    for _ in range(int(sc.time_limit * truth.rate)):
        plans = len(nav.events)
        t0, c0 = time.perf_counter(), time.thread_time()
        scan = sense(truth, state)
        cmd, end = nav.tick(state.pose, Twist(*state.velocity), scan, state.time)
        w, c = (time.perf_counter() - t0) * 1e3, (time.thread_time() - c0) * 1e3
        if end:
            break
        (replan_wall if len(nav.events) != plans else wall).append(w)
        if len(nav.events) == plans:
            cpu.append(c)
        state = step(truth, state, cmd.twist)
    wall_a, cpu_a = np.array(wall), np.array(cpu)
    return {
        "scenario": name,
        "beams": sc.laser.beams,
        "steps": len(wall) + len(replan_wall),
        "steps_with_replan": len(replan_wall),
        "wall_ms": {
            "median": float(np.median(wall_a)),
            "mean": float(wall_a.mean()),
            "p99": float(np.percentile(wall_a, 99)),
            "max": float(wall_a.max()),
        },
        "cpu_ms": {
            "median": float(np.median(cpu_a)),
            "mean": float(cpu_a.mean()),
            "p99": float(np.percentile(cpu_a, 99)),
            "max": float(cpu_a.max()),
        },
        "replan_step_ms": [round(v, 3) for v in replan_wall],
    }


def real_time(repeats: int) -> dict[str, Any]:
    best = None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        res = drive("lab-crowd", "iapf")
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        if best is None or wall < best[0]:
            best = (wall, cpu, res)
    assert best is not None
    wall, cpu, res = best
    return {
        "scenario": "lab-crowd",
        "people": int(res.trajectory.people.shape[1]),
        "status": res.status.value,
        "simulated_s": res.measures.time_s,
        "wall_s": wall,
        "cpu_s": cpu,
        "times_real_time": res.measures.time_s / wall,
        "times_real_time_cpu": res.measures.time_s / cpu,
    }


def table() -> list[dict[str, Any]]:
    rows = []
    for name in online_names():
        for ctrl in CONTROLLERS:
            res = drive(name, ctrl)
            m = res.measures
            rows.append(
                {
                    "scenario": name,
                    "controller": ctrl,
                    "status": res.status.value,
                    "collided_with": res.collided_with,
                    "time_s": m.time_s,
                    "length_m": m.length_m,
                    "clearance_static_m": m.min_clearance_static_m,
                    "clearance_moving_m": m.min_clearance_moving_m,
                    "replans": m.replans,
                    "step_ms_median": float(np.median(res.trajectory.step_ms)),
                    "step_ms_p99": m.step_ms_p99,
                    "step_cpu_ms_p99": m.step_cpu_ms_p99,
                }
            )
    return rows


def _fmt_clear(v: float) -> str:
    return "–" if not np.isfinite(v) else f"{v:.2f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})  # one core
    steps = control_steps()
    rt = real_time(1 if args.quick else 3)
    rows = table()
    print(
        f"one iapf control step, {steps['beams']} beams, {steps['steps']} steps of lab-crowd "
        f"({steps['steps_with_replan']} with a replan, apart):"
    )
    for k in ("wall_ms", "cpu_ms"):
        s = steps[k]
        print(
            f"  {k:8} median {s['median']:.3f}  mean {s['mean']:.3f}  "
            f"p99 {s['p99']:.3f}  max {s['max']:.3f}"
        )
    print(
        f"ten people: {rt['simulated_s']:.1f} s simulated in {rt['wall_s']:.2f} s wall = "
        f"{rt['times_real_time']:.0f}x real time ({rt['status']})\n"
    )
    print(
        "| scenario | controller | status | time (s) | clearance static / moving (m) | replans "
        "| step p99 (ms) |"
    )
    print("|---|---|---|--:|--:|--:|--:|")
    for r in rows:
        status = r["status"] + (f" ({r['collided_with']})" if r["collided_with"] else "")
        print(
            f"| {r['scenario']} | {r['controller']} | {status} | {r['time_s']:.1f} | "
            f"{_fmt_clear(r['clearance_static_m'])} / {_fmt_clear(r['clearance_moving_m'])} | "
            f"{r['replans']} | {r['step_ms_p99']:.2f} |"
        )
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(
        json.dumps(
            {
                "machine": machine(),
                "command": " ".join(["python", *sys.argv]),
                "load_average": os.getloadavg(),
                "control_step": steps,
                "real_time": rt,
                "table": rows,
            },
            indent=2,
        )
    )
    print(f"\nwrote {OUT}")


if __name__ == "__main__":
    main()
