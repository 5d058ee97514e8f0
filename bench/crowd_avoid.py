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
prints one table row per configuration (controller, robot, safety layer on or off) and
writes the rows as JSON.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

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
            res = drive(scenario(case, people, kind), controller, safety=safety, oracle=True)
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=50)
    ap.add_argument("--people", type=int, default=5)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--only", default="", help="configurations as iapf-unicycle-on,...")
    args = ap.parse_args()
    rows = run(args.cases, args.people, args.only)
    if args.json:
        args.json.write_text(
            json.dumps({"cases": args.cases, "people": args.people, "rows": rows}, indent=1)
        )


if __name__ == "__main__":
    main()
