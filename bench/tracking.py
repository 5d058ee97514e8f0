"""The laser people tracker: one update's time, and how well it follows the people.

Run → store → summarise: every figure is measured here, printed, and written with the
machine to ``bench/results/tracking.json``.

- **One update** of :class:`iapf.online.tracking.PeopleTracker` (the clusters of a 1,081
  beam scan, the filters, the assignment, the message) with N people walking to and fro
  across the view of a robot standing in an empty 20 m room (2.5 - 7 m away, spread over
  the field of view): CPU time (``time.thread_time``) per update over 400 scans cast by
  the laser, after the kernels are loaded; median and 99th percentile, and the people
  reported on average (some hide others now and then).
- **Tracking quality** on the built-in scenarios with people, ``iapf`` driving: the mean
  position and velocity error of the tracks matched to true people, the share of people
  in view who were tracked, and the false tracks per step (:mod:`iapf.online.track_quality`),
  with the laser tracker and with the oracle (the true people).

Usage::

    python bench/tracking.py            # everything (about a minute)
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from grid_search import machine

from iapf.online.drive import drive
from iapf.online.laser import Laser, sense
from iapf.online.tracking import PeopleTracker
from iapf.world.shapes import ShapeWorld

OUT = Path(__file__).parent / "results" / "tracking.json"
ROBOT = np.array([10.0, 10.0, 0.0])


def update_time(people: int, scans: int = 400, seed: int = 1) -> dict[str, Any]:
    """CPU microseconds per update with ``people`` walking in view (module docstring)."""
    world, laser = ShapeWorld((20.0, 20.0)), Laser()
    rng = np.random.default_rng(seed)
    # spread over the field of view, 2.5 - 7 m away, each walking to and fro across its
    # bearing (1.5 m either way, at 0.6 - 1.2 m/s)
    bearing = np.linspace(-2.0, 2.0, people) if people > 1 else np.zeros(1)
    far = 2.5 + 4.5 * rng.permutation(np.linspace(0.0, 1.0, people))
    centre = ROBOT[:2] + far[:, None] * np.column_stack([np.cos(bearing), np.sin(bearing)])
    across = np.column_stack([-np.sin(bearing), np.cos(bearing)])
    speed = rng.uniform(0.6, 1.2, people)
    shots = []
    for k in range(scans):
        pos = centre + (1.5 * np.sin(speed * 0.05 * k / 1.5))[:, None] * across
        discs = np.column_stack([pos, np.full(people, 0.25)])
        shots.append(sense(world.arrays, discs, ROBOT, laser, seed=0, step=k, time=0.05 * k))
    tracker = PeopleTracker()
    for s in shots[:20]:  # load the kernels
        tracker.update(ROBOT, s)
    tracker.reset()
    cpu, tracked = [], []
    for s in shots:
        c0 = time.thread_time()
        t = tracker.update(ROBOT, s)
        cpu.append(time.thread_time() - c0)
        tracked.append(len(t))
    us = np.array(cpu[40:]) * 1e6  # the tracks are born in the first scans
    return {
        "people": people,
        "scans": scans,
        "median_us": float(np.median(us)),
        "p99_us": float(np.percentile(us, 99)),
        "mean_tracked": float(np.mean(tracked[40:])),
    }


def quality(scenario: str, perception: str) -> dict[str, Any]:
    """The tracking measures of one drive."""
    res = drive(scenario, "iapf", perception=perception)
    m = res.measures
    return {
        "scenario": scenario,
        "perception": perception,
        "status": res.status.value,
        "time_s": m.time_s,
        "position_error_m": m.track_position_error_m,
        "velocity_error_mps": m.track_velocity_error_mps,
        "recall": m.track_recall,
        "false_per_step": m.track_false_per_step,
    }


def main() -> int:
    t0 = time.time()
    times = [update_time(n) for n in (1, 5, 10, 20)]
    print("people  median us  p99 us  tracked")
    for r in times:
        print(
            f"{r['people']:>6}  {r['median_us']:9.1f}  {r['p99_us']:6.1f}  {r['mean_tracked']:7.2f}"
        )
    rows = [quality(sc, p) for sc in ("corridor-people", "lab-crowd") for p in ("laser", "oracle")]
    print("scenario         perception  status   pos m  vel m/s  recall  false/step")
    for r in rows:
        print(
            f"{r['scenario']:<16} {r['perception']:<11} {r['status']:<8} "
            f"{r['position_error_m']:.3f}  {r['velocity_error_mps']:.3f}    "
            f"{r['recall']:.3f}   {r['false_per_step']:.3f}"
        )
    run = {
        "command": "python bench/tracking.py",
        "machine": machine(),
        "wall_s": time.time() - t0,
        "update": times,
        "quality": rows,
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(run, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
