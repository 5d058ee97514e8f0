"""A hash of what the planners and the controllers do, to show that a change left it alone.

A fixed set of problems is planned and driven with default arguments: the built-in offline
cases with every offline method, random floors 0-19 and the BARN test worlds with IAPF and the
classic field, the built-in online scenarios and a BARN world with every controller. Then
the planner's variants: floors 20-39 (two pairs each) with IAPF, and the built-in cases and
floors 0-9 with IAPF on the octile heuristic, on JPS, without clearance margin and with
targets on a trap only, and with A* alone; and each of floors 0-19 planned a second time on
the same world (which keeps its grids, and what it learnt of them, from the first plan). Each
result is reduced to what it did (status, every path point and target bit for bit, the
measures but the timings) and hashed; the table prints one short hash per problem and the
hash of all of them, and the JSON keeps both.

    python bench/behaviour_hash.py                    # prints the table, writes JSON
    python bench/behaviour_hash.py --out before.json  # then compare two files:
    python bench/behaviour_hash.py --compare before.json after.json
    python bench/behaviour_hash.py --only plan       # the cases whose name starts so

Timings (planning time, compute time of a control step, replanning time) are left out: they
are measurements of the machine, not of the method.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

import iapf
from iapf.experiments.suites import parse_suite

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BARN = ROOT / "tests" / "data" / "barn"
DEFAULT_OUT = HERE / "results" / "behaviour_hash.json"

OFFLINE_METHODS = ("apf", "iapf", "astar")
CONTROLLERS = ("iapf", "apf", "dwa", "rpp")
ONLINE = ("indoor-box", "indoor-door", "corridor-people", "lab-crowd")
VARIANTS: dict[str, dict[str, Any]] = {
    "octile": {"heuristic": "octile"},
    "jps": {"global_planner": "jps"},
    "nomargin": {"clearance_margin": 0.0},
    "ontrap": {"targets": "on-trap"},
}
"""The planner's settings hashed besides its defaults, by name."""


def _is_timing(key: str) -> bool:
    """Timings in the measures (planning time, milliseconds of compute): machine figures."""
    return key == "planning_time" or "_ms" in key


def _digest(parts: list[Any]) -> str:
    h = hashlib.sha256()
    for part in parts:
        if isinstance(part, np.ndarray):
            h.update(str(part.dtype).encode())
            h.update(str(part.shape).encode())
            h.update(np.ascontiguousarray(part).tobytes())
        else:
            h.update(repr(part).encode())
        h.update(b"|")
    return h.hexdigest()[:16]


def _measures(obj: Any) -> list[tuple[str, Any]]:
    fields = getattr(obj, "__dataclass_fields__", {})
    return [(k, getattr(obj, k)) for k in sorted(fields) if not _is_timing(k)]


def plan_hash(scenario: Any, method: str, repeat: int = 1, **overrides: Any) -> str:
    for _ in range(repeat):
        res = iapf.plan(scenario, method=method, **overrides)
    return _digest(
        [str(res.status), res.path, res.targets, len(res.trap_events), *_measures(res.metrics)]
    )


def drive_hash(scenario: Any, controller: str, **options: Any) -> str:
    res = iapf.drive(scenario, controller, **options)
    tr = res.trajectory
    return _digest(
        [
            str(res.status),
            res.collided_with,
            len(tr.time),
            tr.pose,
            tr.command,
            tr.target,
            tr.people,
            len(res.plans),
            *[(k, v) for k, v in _measures(res.measures) if k != "time_s"],
        ]
    )


def cases() -> list[tuple[str, Any]]:
    """(name, thunk) of every problem hashed, in a fixed order."""
    out: list[tuple[str, Any]] = []
    for name in iapf.builtin_names():
        for m in OFFLINE_METHODS:
            out.append((f"plan {name} {m}", lambda n=name, m=m: plan_hash(iapf.builtin(n), m)))
    problems = parse_suite("floors:seeds=0-19") + (parse_suite(str(BARN)) if BARN.is_dir() else [])
    for p in problems:
        for m in ("iapf", "apf"):
            out.append((f"plan {p.name} {m}", lambda p=p, m=m: plan_hash(p.scenario(), m)))
    for p in problems[:20]:
        out.append((f"plan {p.name} iapf again", lambda p=p: plan_hash(p.scenario(), "iapf", 2)))
    for p in parse_suite("floors:seeds=20-39,pairs=2"):
        out.append((f"plan {p.name} iapf", lambda p=p: plan_hash(p.scenario(), "iapf")))
    variant_problems = [(n, lambda n=n: iapf.builtin(n)) for n in iapf.builtin_names()] + [
        (p.name, p.scenario) for p in parse_suite("floors:seeds=0-9")
    ]
    for name, make in variant_problems:
        for v, over in VARIANTS.items():
            out.append(
                (f"plan {name} iapf {v}", lambda m=make, o=over: plan_hash(m(), "iapf", **o))
            )
        if name.startswith("floor"):
            out.append((f"plan {name} astar", lambda m=make: plan_hash(m(), "astar")))
    for name in ONLINE:
        for c in CONTROLLERS:
            out.append((f"drive {name} {c}", lambda n=name, c=c: drive_hash(n, c, time_limit=20.0)))
    if BARN.is_dir():
        world = parse_suite(str(BARN))[0]
        for c in CONTROLLERS:
            out.append(
                (
                    f"drive {world.name} {c}",
                    lambda c=c: drive_hash(world.scenario(), c, known="none", time_limit=30.0),
                )
            )
    return out


def run(out: Path, only: str = "") -> dict[str, Any]:
    hashes: dict[str, str] = {}
    for name, thunk in cases():
        if not name.startswith(only):
            continue
        hashes[name] = thunk()
        print(f"{hashes[name]}  {name}", flush=True)
    total = _digest(sorted(hashes.items()))
    print(f"{total}  all {len(hashes)}")
    doc = {"all": total, "count": len(hashes), "hashes": hashes}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    return doc


def compare(a: Path, b: Path) -> int:
    ha = json.loads(a.read_text())["hashes"]
    hb = json.loads(b.read_text())["hashes"]
    differ = [k for k in ha if hb.get(k) != ha[k]] + [k for k in hb if k not in ha]
    for k in differ:
        print(f"differs: {k}: {ha.get(k)} -> {hb.get(k)}")
    print(f"{len(ha) - len([k for k in differ if k in ha])} of {len(ha)} identical")
    return 1 if differ else 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--compare", nargs=2, type=Path, metavar=("BEFORE", "AFTER"))
    ap.add_argument("--only", default="", metavar="PREFIX", help="the cases named so")
    args = ap.parse_args()
    if args.compare:
        return compare(*args.compare)
    run(args.out, args.only)
    return 0


if __name__ == "__main__":
    sys.exit(main())
