"""One control step of ``mppi`` (1000 sampled sequences x 56 steps), and where its time goes.

The controller alone, closed loop (see :func:`control_steps`), and the whole drive tick of
a crowd, timed in CPU time (``time.thread_time``: a busy machine's preemption inflates only
the wall clock), pinned to one core; then each kernel of one step apart. Prints a table and writes
``bench/results/mppi.json``.

Usage::

    python bench/mppi.py            # three repetitions
    python bench/mppi.py --quick    # one
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from iapf.online.controllers import make_controller
from iapf.online.controllers import mppi_kernels as k
from iapf.online.controllers.points import distance_grid
from iapf.online.drive import drive, resolve_scenario
from iapf.online.laser import sense
from iapf.online.messages import Tracks, Twist
from iapf.online.robot import RobotModel, integrate

OUT = Path(__file__).parent / "results" / "mppi.json"


def control_steps(repeat: int = 3) -> dict[str, Any]:
    """The controller alone, closed loop on the ``indoor-box`` world from its start along
    its first plan (sense, control, the robot's limits, the exact arc), 200 steps, with five
    people standing by the way as tracks; and whole drive ticks (the robot's map, the
    replans and the controller) of ``drive("lab-crowd", "mppi")``."""
    sc = resolve_scenario("indoor-box")
    robot = RobotModel()
    path = drive("indoor-box", "mppi").plans[0][1]
    tracks = Tracks(
        np.arange(5), path[[5, 10, 15, 20, 25]] + 1.0, np.zeros((5, 2)), np.zeros((5, 4, 4)),
        np.full(5, 0.3),
    )  # fmt: skip
    best: list[float] | None = None
    for _ in range(repeat):
        c = make_controller("mppi", robot, 0.05)
        c.set_plan(path)
        p, v, times = np.array(sc.start, float), Twist(), []
        for i in range(200):
            scan = sense(sc.truth.arrays, np.empty((0, 3)), p, sc.laser, seed=0, step=i, time=0.0)
            t0 = time.thread_time()
            cmd = c.compute_velocity_commands(p, v, scan, tracks)
            times.append((time.thread_time() - t0) * 1e3)
            v = robot.limit(v, cmd.twist, 0.05)
            p = np.array(integrate(*p, v.linear_x, v.linear_y, v.angular_z, 0.05))
        best = times if best is None or np.median(times) < np.median(best) else best
    assert best is not None
    a = np.array(best[1:])  # the first step compiles nothing but warms the caches
    res = drive("lab-crowd", "mppi")
    return {
        "controller": {
            "scenario": "indoor-box",
            "steps": len(a),
            "cpu_ms_median": float(np.median(a)),
            "cpu_ms_mean": float(a.mean()),
            "cpu_ms_p99": float(np.percentile(a, 99)),
        },
        "drive": {
            "scenario": "lab-crowd",
            "status": res.status.value,
            "tick_cpu_ms_mean": float(np.mean(res.trajectory.step_cpu_ms)),
            "tick_cpu_ms_p99": res.measures.step_cpu_ms_p99,
        },
    }


def kernels(repeat: int = 50) -> dict[str, float]:
    """Each kernel of one step alone, on 1000 x 56 sampled sequences (median ms)."""
    rng = np.random.default_rng(0)
    b, t = 1000, 56
    noise = rng.standard_normal((b, t, 3)) * [0.4, 0.0, 0.4]
    seq = np.tile([0.8, 0.0, 0.0], (t, 1))
    controls, v, xyt = (np.empty((b, t, 3)) for _ in range(3))
    lengths, costs = np.empty(b), np.zeros(b)
    pose, speed, acc = np.zeros(3), np.array([0.8, 0.0, 0.0]), np.array([1.5, 3.0])
    path = np.column_stack([np.arange(61) * 0.05, np.zeros(61)])
    along = path[:, 0].copy()
    valid = np.ones(61, bool)
    walls = np.column_stack([np.linspace(-1, 4, 200), np.full(200, 0.8)])
    grid = distance_grid(walls, 0.0, 0.0, 3.1, 0.7)
    people = np.tile([[2.0, 0.5]], (t, 5, 1))
    reach = np.full((t, 5), 0.6)
    hit = np.zeros(b, bool)
    std = np.array([0.4, 0.0, 0.4])

    def timed(f: Any) -> float:
        f()
        out = []
        for _ in range(repeat):
            t0 = time.thread_time()
            f()
            out.append((time.thread_time() - t0) * 1e3)
        return float(np.median(out))

    return {
        "rollout": timed(
            lambda: k.rollout(pose, speed, noise, seq, 0.05, acc, False, controls, v, xyt, lengths)
        ),
        "cost critic": timed(
            lambda: k.cost_critic(
                xyt, grid, 0.3, 0.7, 3.0, 2, False, 3.81, 1, 300.0, 253.0, 1e6, costs, hit
            )
        ),
        "path critics": timed(
            lambda: (
                k.furthest_reached(xyt, lengths, path, along),
                k.path_align_critic(xyt, path, along, valid, 40, 20, 0.05, 4, 14.0, 1, costs),
                k.path_follow_critic(xyt, path, valid, 40, 5, 5.0, 1, costs),
            )
        ),
        "people critic (5)": timed(
            lambda: k.people_critic(xyt, people, reach, 2, 0.7, 3.0, 300.0, 3.81, 1, costs)
        ),
        "softmax update": timed(
            lambda: k.softmax_update(costs, controls, seq, std, 0.015, 0.3, False)
        ),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one repetition")
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    run = {
        "load_average": list(os.getloadavg()),
        "step": control_steps(repeat=1 if args.quick else 3),
        "kernels_ms": kernels(),
    }
    s, d = run["step"]["controller"], run["step"]["drive"]
    print(
        f"mppi alone on {s['scenario']} ({s['steps']} steps): CPU ms median "
        f"{s['cpu_ms_median']:.2f}, mean {s['cpu_ms_mean']:.2f}, p99 {s['cpu_ms_p99']:.2f}"
    )
    print(
        f"drive {d['scenario']} with mppi ({d['status']}): tick CPU ms mean "
        f"{d['tick_cpu_ms_mean']:.2f}, p99 {d['tick_cpu_ms_p99']:.2f}"
    )
    for name, ms in run["kernels_ms"].items():
        print(f"  {name:18s} {ms:6.3f} ms")
    print(f"load average {run['load_average']}")
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(json.dumps(run, indent=2) + "\n")


if __name__ == "__main__":
    main()
