"""Where one simulated control step's time goes: the drive loop of ``lab-crowd`` by part.

The drive loop of :func:`iapf.online.drive.drive` with the ``iapf`` controller among ten
people (1,081 beams, the laser tracker), unrolled: the scan (the exact ray cast against the
world and the people), the navigator's tick by part (the tracker's update, the robot's map
update, the plan check and any replan, the controller, the safety layer), the truth's step
(the robot and the people moved, the swept collision check), the record keeping and the
track-quality tally. Each part is timed with ``time.thread_time`` (CPU time: a busy
machine's preemption inflates only wall-clock time), a second pass times the whole step
without the per-part clocks; median and mean per step, microseconds. The drive is the one
``drive`` runs (same seed, same records), and the script checks that.

The controller's own parts are timed inside it too (rows ``controller: <part>``, see
:data:`INNER`): for ``iapf`` and ``apf`` the field force, the speed profile, the passage
gate, the speed regulation, give-way and the static hits; for ``dwa`` the path follower,
the local points, the distance grid, the window's samples and the trajectory scoring; for
``rpp`` the follower, the local points and the collision check.

Usage: ``python bench/step_parts.py [--controller iapf] [--scenario lab-crowd] [--json PATH]
[--before OLD.json]`` (default ``bench/results/step_parts.json`` for iapf,
``step_parts_<controller>.json`` for the others; ``--before`` keeps an earlier run's
table, of another commit, beside this one).
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from grid_search import machine  # noqa: E402

from iapf.online.controllers import GoalChecker, ProgressChecker, make_controller  # noqa: E402
from iapf.online.drive import _belief, _people, _Recorder, drive, resolve_scenario  # noqa: E402
from iapf.online.messages import Twist  # noqa: E402
from iapf.online.navigator import Navigator  # noqa: E402
from iapf.online.planning import PlanningConfig  # noqa: E402
from iapf.online.safety import SafetyLayer, SafetyParams  # noqa: E402
from iapf.online.sim import Truth, initial_state, sense, step  # noqa: E402
from iapf.online.track_quality import TrackTally, people_in_view  # noqa: E402

OUT = Path(__file__).parent / "results" / "step_parts.json"
INNER: dict[str, tuple[tuple[str, str, str], ...]] = {
    "iapf": (
        ("field force", "iapf.online.controllers.iapf:FieldController", "force"),
        ("speed", "iapf.online.controllers.iapf:FieldController", "_twist"),
        ("passage gate", "iapf.online.controllers.iapf:FieldController", "_hold"),
        ("regulate", "iapf.online.controllers.iapf:FieldController", "_regulate"),
        ("give way", "iapf.online.controllers.iapf", "give_way"),
        ("static hits", "iapf.online.controllers.iapf", "static_hits"),
    ),
    "dwa": (
        ("follow path", "iapf.online.controllers.common:PathFollower", "advance"),
        ("carrot", "iapf.online.controllers.common:PathFollower", "carrot"),
        ("local points", "iapf.online.controllers.dwa", "local_points"),
        ("distance grid", "iapf.online.controllers.dwa", "distance_grid"),
        ("samples", "iapf.online.controllers.dwa:DWAController", "_samples"),
        ("score", "iapf.online.controllers.dwa", "_score"),
    ),
    "rpp": (
        ("follow path", "iapf.online.controllers.common:PathFollower", "advance"),
        ("carrot", "iapf.online.controllers.common:PathFollower", "carrot"),
        ("local points", "iapf.online.controllers.rpp", "local_points"),
        ("collision check", "iapf.online.controllers.rpp", "_collides"),
    ),
}
INNER["apf"] = INNER["iapf"]
"""The controller's own parts timed inside it (rows ``controller: <part>``), by controller:
(label, module[:class], attribute)."""
PARTS = (
    "sense",
    "tracker",
    "belief",
    "plan check",
    "controller",
    "safety",
    "navigator rest",
    "sim step",
    "track quality",
    "records",
)


def _timed(acc: list[float], fn: Callable[..., Any]) -> Callable[..., Any]:
    def wrapper(*a: Any, **k: Any) -> Any:
        c0 = time.thread_time()
        out = fn(*a, **k)
        acc[-1] += time.thread_time() - c0
        return out

    return wrapper


def _inner(controller: str, acc: dict[str, list[float]]) -> list[Callable[[], None]]:
    """Wrap the controller's parts (:data:`INNER`) with per-step clocks; the undo calls."""
    undo: list[Callable[[], None]] = []
    for label, where, name in INNER.get(controller, ()):
        module, _, cls = where.partition(":")
        owner: Any = importlib.import_module(module)
        if cls:
            owner = getattr(owner, cls)
        fn = owner.__dict__[name] if cls else getattr(owner, name)
        key = f"controller: {label}"
        acc[key] = acc.get(key, [])
        setattr(owner, name, _timed(acc[key], fn))
        undo.append(lambda owner=owner, name=name, fn=fn: setattr(owner, name, fn))
    return undo


def run(scenario: str, controller: str, parts: bool) -> tuple[dict[str, list[float]], Any]:
    """One drive, the drive loop unrolled; per-part CPU seconds of every step."""
    sc = resolve_scenario(scenario)
    rate = 20.0
    steps = int(np.ceil(sc.time_limit * rate))
    model = sc.robot
    ctrl = make_controller(controller, model, 1.0 / rate, None)
    layer = SafetyLayer(model, 1.0 / rate, SafetyParams())
    crowd = _people(sc, None, 0)
    truth = Truth(sc.truth, crowd, model, sc.laser, rate, seed=0)
    nav = Navigator(
        _belief(sc, sc.known, sc.laser),
        ctrl,
        sc.goal,
        model.radius,
        PlanningConfig(),
        GoalChecker(0.25),
        ProgressChecker(),
        layer,
        outer=model.circumscribed_radius if model.polygon else None,
    )
    acc: dict[str, list[float]] = {k: [] for k in (*PARTS, "step")}
    undo = _inner(controller, acc) if parts else []
    if parts:
        nav.tracker.update = _timed(acc["tracker"], nav.tracker.update)  # type: ignore[method-assign]
        nav.belief.update = _timed(acc["belief"], nav.belief.update)  # type: ignore[method-assign]
        nav._trigger = _timed(acc["plan check"], nav._trigger)  # type: ignore[method-assign]
        nav._plan = _timed(acc["plan check"], nav._plan)  # type: ignore[method-assign]
        ctrl.compute_velocity_commands = _timed(  # type: ignore[method-assign]
            acc["controller"], ctrl.compute_velocity_commands
        )
        layer.filter = _timed(acc["safety"], layer.filter)  # type: ignore[method-assign]
    state = initial_state(truth, sc.start)
    rec = _Recorder(False, 10, steps, sc.laser.beams)
    tally = TrackTally()
    clock = time.thread_time
    for _ in range(steps):
        for v in acc.values():
            v.append(0.0)
        c0 = clock()
        scan = sense(truth, state)
        c1 = clock()
        cmd, end = nav.tick(state.pose, Twist(*state.velocity), scan, state.time, None)
        c2 = clock()
        if len(crowd):
            seen = people_in_view(scan, state.pose, state.people_pos, crowd.radius)
            tally.add(nav.tracks, state.people_pos, state.people_vel, seen)
        c3 = clock()
        if end is not None:
            break
        after = step(truth, state, cmd.twist)
        c4 = clock()
        rec.add(state, cmd.twist, (0.0, 0.0), ctrl.target, after, scan, nav.belief, nav.tracks)
        c5 = clock()
        state = after
        acc["sense"][-1] = c1 - c0
        inner = sum(acc[k][-1] for k in ("tracker", "belief", "plan check", "controller", "safety"))
        acc["navigator rest"][-1] = (c2 - c1) - inner
        acc["track quality"][-1] = c3 - c2
        acc["sim step"][-1] = c4 - c3
        acc["records"][-1] = c5 - c4
        acc["step"][-1] = c5 - c0
        if state.contact:
            break
    for u in undo:
        u()
    n = len(acc["records"]) - 1  # the last step ended the run (no sim step, no record)
    for v in acc.values():
        del v[n:]
    return acc, (state, rec, nav)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="lab-crowd")
    ap.add_argument("--controller", default="iapf")
    ap.add_argument(
        "--json", type=Path, help="default bench/results/step_parts.json (iapf), else _<controller>"
    )
    ap.add_argument(
        "--before", type=Path, help="an earlier run's JSON (another commit) to keep beside this"
    )
    a = ap.parse_args()
    if a.json is None:
        a.json = OUT if a.controller == "iapf" else OUT.with_name(f"step_parts_{a.controller}.json")
    drive(a.scenario, a.controller, time_limit=1.0)  # load the compiled kernels
    ref = drive(a.scenario, a.controller)
    whole, (state, rec, nav) = run(a.scenario, a.controller, parts=False)
    same = np.array_equal(np.array(rec.rows["pose"]), ref.trajectory.pose[:-1])
    acc, _ = run(a.scenario, a.controller, parts=True)
    load = os.getloadavg()
    rows = {
        k: {"median_us": float(np.median(v) * 1e6), "mean_us": float(np.mean(v) * 1e6)}
        for k, v in acc.items()
    }
    total = np.array(whole["step"])
    out = {
        "command": "python bench/step_parts.py"
        + (f" --scenario {a.scenario}" if a.scenario != "lab-crowd" else "")
        + (f" --controller {a.controller}" if a.controller != "iapf" else ""),
        "machine": machine(),
        "load_average": [round(x, 2) for x in load],
        "scenario": a.scenario,
        "controller": a.controller,
        "steps": len(total),
        "same_poses_as_drive": bool(same),
        "step_us": {"median": float(np.median(total) * 1e6), "mean": float(total.mean() * 1e6)},
        "times_real_time_cpu": float(50e-3 / np.median(total)),
        "parts": rows,
    }
    print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    print(
        f"{a.controller} on {a.scenario}: {len(total)} steps, one step (CPU) median "
        f"{out['step_us']['median']:.0f} us, mean {out['step_us']['mean']:.0f} us "
        f"({out['times_real_time_cpu']:.0f}x real time at 20 Hz); same poses as drive: {same}"
    )
    print(f"{'part':16} {'median us':>10} {'mean us':>10}")
    for k, r in rows.items():
        print(f"{k:16} {r['median_us']:10.1f} {r['mean_us']:10.1f}")
    if a.before is not None:
        old = json.loads(a.before.read_text())
        out["before"] = {k: old[k] for k in ("load_average", "steps", "step_us", "parts")}
        out["before"]["commit"] = old["machine"].get("git")
    a.json.write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
