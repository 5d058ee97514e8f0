"""Getting out of the way: CrowdNav's circle crossing with people who ignore the robot.

The protocol of CrowdNav (Chen et al. 2019, "Crowd-Robot Interaction"; github:vita-epfl/CrowdNav,
``crowd_sim/envs/crowd_sim.py``, ``generate_circle_crossing_human``): ``people`` people on a
4 m circle, each at ``4 (cos a, sin a)`` plus a uniform noise of +-0.5 m per axis (their
preferred speed times ``U(-0.5, 0.5)``), walking to the mirror point; a start or goal within
0.8 m (two radii plus the 0.2 m discomfort distance) of another person's start or goal, or
of the robot's, is drawn again. The robot crosses from (0, -4) to (0, 4) (shifted here by
(6, 6) into a 12 m room whose walls are far from everyone), radius 0.3 m, 1 m/s, 25 s.
The people are ``loop`` people walking at 1 m/s to their goal and standing there: they
ignore the robot (CrowdNav's "invisible" setting). The robot is handed the true people as
tracks (the oracle: :func:`iapf.online.drive.oracle_tracks`), as CrowdNav's robot is.

Our own seeded draws (``numpy.random.default_rng(1000 + case)``), not CrowdNav's stream.
For the full suite with CrowdNav's own cases see ``bench/crowdnav.py``.

Usage: ``python bench/crowd_avoid.py [--cases N] [--only iapf-unicycle-on,...] [--json PATH]``
prints one table row per configuration (controller, robot, safety layer on or off), then
the CPU time of one ``iapf`` control step among 10 people (the controller's
``compute_velocity_commands`` with the oracle's tracks, and the safety layer's filter,
each timed with ``time.thread_time`` over 5 crossings of 10 people), and writes it all as
JSON (default ``bench/results/crowd_avoid.json``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from grid_search import machine  # noqa: E402

from iapf.online import OnlineScenario, RobotModel
from iapf.online.drive import drive
from iapf.online.pedestrians import Pedestrian
from iapf.world.shapes import ShapeWorld

CENTRE = (6.0, 6.0)
ROOM = (12.0, 12.0)
RADIUS = 0.3
CIRCLE = 4.0
GAP = 2 * RADIUS + 0.2  # CrowdNav: both radii plus the discomfort distance


def circle_people(case: int, count: int) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """Starts and goals (about the origin) of ``count`` people, drawn as CrowdNav draws them."""
    rng = np.random.default_rng(1000 + case)
    taken = [((0.0, -CIRCLE), (0.0, CIRCLE))]  # the robot's start and goal
    out: list[tuple[tuple[float, float], tuple[float, float]]] = []
    while len(out) < count:
        a = rng.random() * 2 * math.pi
        px = CIRCLE * math.cos(a) + (rng.random() - 0.5)
        py = CIRCLE * math.sin(a) + (rng.random() - 0.5)
        near = any(
            math.hypot(px - s[0], py - s[1]) < GAP or math.hypot(px - g[0], py - g[1]) < GAP
            for s, g in taken
        )
        if not near:
            taken.append(((px, py), (-px, -py)))
            out.append(((px, py), (-px, -py)))
    return out


def scenario(case: int, people: int, kind: str) -> OnlineScenario:
    """Case ``case`` of the crossing as an online scenario."""
    room = ShapeWorld(ROOM)
    cx, cy = CENTRE
    crowd = tuple(
        Pedestrian(
            "loop",
            (s[0] + cx, s[1] + cy),
            waypoints=((g[0] + cx, g[1] + cy),),
            speed=1.0,
            radius=RADIUS,
        )
        for s, g in circle_people(case, people)
    )
    return OnlineScenario(
        f"circle-{case}",
        room,
        room,
        (cx, cy - CIRCLE, math.pi / 2),
        (cx, cy + CIRCLE),
        known="map",
        people=crowd,
        robot=RobotModel(kind=kind, radius=RADIUS, v_max=1.0),
        time_limit=25.0,
    )


CONFIGS = (
    ("iapf", "unicycle", False),
    ("iapf", "unicycle", True),
    ("iapf", "holonomic", False),
    ("iapf", "holonomic", True),
    ("rpp", "unicycle", True),
    ("dwa", "unicycle", True),
)


def run(cases: int, people: int, only: str = "") -> list[dict[str, object]]:
    rows = []
    for controller, kind, safety in CONFIGS:
        name = f"{controller}-{kind}-{'on' if safety else 'off'}"
        if only and name not in only.split(","):
            continue
        t0 = time.perf_counter()
        status: list[str] = []
        times, cpu99 = [], []
        for case in range(cases):
            res = drive(
                scenario(case, people, kind), controller, safety=safety, perception="oracle"
            )
            status.append(res.status.value)
            if res.status.value == "reached":
                times.append(res.measures.time_s)
            cpu99.append(res.measures.step_cpu_ms_p99)
        n = len(status)
        row = {
            "controller": controller,
            "robot": kind,
            "safety": "on" if safety else "off",
            "cases": n,
            "success": status.count("reached") / n,
            "collision": status.count("collided") / n,
            "timeout": status.count("timeout") / n,
            "other": (
                n - status.count("reached") - status.count("collided") - status.count("timeout")
            )
            / n,
            "time_to_goal_s": float(np.mean(times)) if times else math.nan,
            "step_cpu_ms_p99_max": float(np.max(cpu99)),
            "wall_s": time.perf_counter() - t0,
        }
        rows.append(row)
        print(
            f"{controller:5} {kind:9} safety {row['safety']:3}: success {row['success']:.2f} "
            f"collision {row['collision']:.2f} timeout {row['timeout']:.2f} "
            f"other {row['other']:.2f} time {row['time_to_goal_s']:.1f} s "
            f"(cpu p99 max {row['step_cpu_ms_p99_max']:.2f} ms, {row['wall_s']:.0f} s)",
            flush=True,
        )
    return rows


def step_cpu(cases: int = 5, people: int = 10) -> dict[str, float]:
    """CPU time (ms) of the iapf controller's step and of the safety layer's, among ``people``."""
    from iapf.online.controllers.iapf import FieldController
    from iapf.online.safety import SafetyLayer

    spent: dict[str, list[float]] = {"controller": [], "safety": []}
    originals = (FieldController.compute_velocity_commands, SafetyLayer.filter)

    def timed(key: str, fn: object) -> object:
        def wrapper(*args: object, **kw: object) -> object:
            t0 = time.thread_time()
            out = fn(*args, **kw)  # type: ignore[operator]
            spent[key].append((time.thread_time() - t0) * 1e3)
            return out

        return wrapper

    drive(scenario(0, people, "unicycle"), "iapf", perception="oracle")  # the kernels loaded
    FieldController.compute_velocity_commands = timed("controller", originals[0])  # type: ignore[method-assign]
    SafetyLayer.filter = timed("safety", originals[1])  # type: ignore[method-assign]
    try:
        for case in range(cases):
            drive(scenario(case, people, "unicycle"), "iapf", perception="oracle")
    finally:
        FieldController.compute_velocity_commands, SafetyLayer.filter = originals  # type: ignore[method-assign]
    out: dict[str, float] = {"people": float(people), "steps": float(len(spent["controller"]))}
    for key, values in spent.items():
        a = np.array(values)
        out[f"{key}_mean_ms"] = float(a.mean())
        out[f"{key}_p99_ms"] = float(np.percentile(a, 99))
    total = np.array(spent["controller"]) + np.array(spent["safety"])
    out["both_p99_ms"] = float(np.percentile(total, 99))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=50)
    ap.add_argument("--people", type=int, default=5)
    ap.add_argument(
        "--json", type=Path, default=Path(__file__).parent / "results" / "crowd_avoid.json"
    )
    ap.add_argument("--only", default="", help="configurations as iapf-unicycle-on,...")
    args = ap.parse_args()
    load0 = os.getloadavg()
    rows = run(args.cases, args.people, args.only)
    cpu = step_cpu()
    print(
        f"iapf step among {cpu['people']:.0f} people: controller "
        f"{cpu['controller_mean_ms']:.3f} ms mean, {cpu['controller_p99_ms']:.3f} ms p99; "
        f"safety layer {cpu['safety_mean_ms']:.3f} / "
        f"{cpu['safety_p99_ms']:.3f} ms; both p99 {cpu['both_p99_ms']:.3f} ms "
        f"(CPU time, {cpu['steps']:.0f} steps)"
    )
    command = "python bench/crowd_avoid.py " + " ".join(sys.argv[1:])
    out = {
        "command": command.strip(),
        "machine": machine(),
        "load": [load0, os.getloadavg()],
        "cases": args.cases,
        "people": args.people,
        "rows": rows,
        "step_cpu": cpu,
    }
    args.json.write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
