"""What each ``iapf`` command does (SPEC §6). Exit: 0 done, 1 planning failed, 2 bad input."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..errors import IapfError, ParameterError, ScenarioError
from ..planners import PLANNERS, plan
from ..result import PlanResult
from ..scenarios import Scenario, builtin
from .drive import drive_command
from .experiments import bench_run, bench_summarize, generate
from .parser import EXIT_BAD_INPUT, _parser
from .problem import _checked_plan, _progress, _scenario, _xy

EXIT_OK, EXIT_FAILED = 0, 1
CASES = ("gnron", "single-obstacle", "wall", "u-trap", "corridor")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["bench"] and argv[1:2] and argv[1] not in ("run", "summarize", "-h", "--help"):
        argv.insert(1, "run")  # iapf bench SUITE ... is iapf bench run SUITE ...
    args = _parser().parse_args(argv)
    if args.command == "bench":
        args.command = f"bench {args.bench_command}"
    commands = {
        "demo": _demo,
        "plan": _plan,
        "scen": _scen,
        "show": _show,
        "field": _field,
        "animate": _animate,
        "export": _export,
        "bench run": bench_run,
        "bench summarize": bench_summarize,
        "generate": generate,
        "drive": drive_command,
    }
    try:
        return commands[args.command](args)
    except IapfError as exc:
        print(f"iapf: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:  # a file that cannot be written or read: the path is the input
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"iapf: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("iapf: interrupted", file=sys.stderr)
        return 130


def _plan(args: argparse.Namespace) -> int:
    from ..io.files import write_json, write_path_csv

    suffix = Path(args.out).suffix if args.out else ""
    if args.out and suffix not in (".csv", ".json", ".yaml", ".yml"):
        raise ParameterError(f"--out must end in .csv, .json or .yaml, got {args.out}")
    sc = _scenario(args)
    res = _checked_plan(sc, args.method)
    if suffix == ".csv":
        write_path_csv(args.out, res.path)
    elif suffix == ".json":
        write_json(args.out, res.as_dict())
    elif suffix in (".yaml", ".yml"):
        from ..io.paths import write_path_yaml

        write_path_yaml(args.out, res.path)
    if args.plot:
        from ..plots import case_figure

        case_figure(sc, {args.method: res}, args.plot)
    if args.json:
        print(json.dumps({"scenario": sc.name, **res.as_dict()}))
    else:
        print(_table([(sc.name, res)]))
    return EXIT_OK if res else EXIT_FAILED


def _table(rows: list[tuple[str, PlanResult]]) -> str:
    head = (
        f"{'scenario':16} {'method':11} {'status':15} {'steps':>5} {'length':>7} {'ratio':>6} "
        f"{'turn sum':>8} {'jitter':>6} {'clear':>6} {'traps':>5} {'ms':>7}"
    )
    lines = [head, "-" * len(head)]
    for name, r in rows:
        m = r.metrics
        lines.append(
            f"{name:16} {PLANNERS[r.method].label:11} {r.status.value:15} "
            f"{m.steps:5d} {m.path_length:7.2f} {m.length_ratio:6.3f} {m.smoothness_sum:8.2f} "
            f"{m.jitter:6d} {m.min_clearance:6.2f} {m.trap_count:5d} {1e3 * m.planning_time:7.1f}"
        )
    return "\n".join(lines)


def _demo(args: argparse.Namespace) -> int:
    from ..plots import case_figure, comparison_figure

    out = Path(args.out)
    rows: list[tuple[str, PlanResult]] = []
    figures: list[str] = []
    names = ("indoor", *CASES)
    for name in _progress(names, len(names), "demo"):
        sc = builtin(name)
        results = {m: plan(sc, m) for m in ("apf", "iapf")}
        rows += [(name, r) for r in results.values()]
        if name == "indoor":
            figures.append(str(comparison_figure(sc, results, out / "fig5_indoor.png")))
        figures.append(str(case_figure(sc, results, out / f"case_{name}.png")))
    if args.json:
        runs = [{"scenario": n, **_summary(r)} for n, r in rows]
        print(json.dumps({"figures": figures, "runs": runs}))
    else:
        print(_table(rows))
        print("\nfigures:\n  " + "\n  ".join(figures))
    return EXIT_OK


def _summary(r: PlanResult) -> dict[str, Any]:
    d = r.as_dict()
    d.pop("path")
    d.pop("targets")
    return d


def _figure_done(args: argparse.Namespace, path: Path, sc: Scenario, **extra: Any) -> int:
    if args.json:
        print(json.dumps({"figure": str(path), "scenario": sc.name, **extra}))
    else:
        print(f"wrote {path}")
    return EXIT_OK


def _show(args: argparse.Namespace) -> int:
    from ..plots import show_figure

    sc = _scenario(args)
    return _figure_done(args, show_figure(sc, args.out), sc)


def _field(args: argparse.Namespace) -> int:
    from ..plots import field_figure

    sc = _scenario(args)
    target = _xy("target", args.target) if args.target else None
    return _figure_done(args, field_figure(sc, args.out, target=target), sc)


def _animate(args: argparse.Namespace) -> int:
    from ..plots import animate

    if args.fps < 1:
        raise ParameterError(f"--fps must be >= 1, got {args.fps}")
    sc = _scenario(args)
    res = _checked_plan(sc, args.method)
    path = animate(sc, res, args.out, fps=args.fps)
    _figure_done(args, path, sc, status=res.status.value, steps=res.metrics.steps)
    return EXIT_OK


def _export(args: argparse.Namespace) -> int:
    from .. import load_scenario
    from ..gridworld import GridWorld
    from ..io.ros import write_ros_map

    if not (math.isfinite(args.resolution) and args.resolution > 0):
        raise ParameterError(f"--resolution must be > 0, got {args.resolution}")
    sc = load_scenario(args.scenario)
    world = sc.world
    grid = world.grid if isinstance(world, GridWorld) else world.occupancy(args.resolution, 0.0)
    path = write_ros_map(grid, args.out, image_format=args.image)
    if args.json:
        print(
            json.dumps(
                {
                    "map": str(path),
                    "scenario": sc.name,
                    "shape": list(grid.shape),
                    "resolution": grid.resolution,
                    "origin": list(grid.origin),
                }
            )
        )
    else:
        print(f"wrote {path} ({grid.shape[1]} x {grid.shape[0]} cells of {grid.resolution} m)")
    return EXIT_OK


def _scen(args: argparse.Namespace) -> int:
    import time

    from ..astar import astar
    from ..io.movingai import read_map, read_scen
    from ..jps import jps

    grid = read_map(args.map)
    entries = read_scen(args.scen)
    if args.limit is not None:
        if args.limit < 1:
            raise ParameterError(f"--limit must be >= 1, got {args.limit}")
        entries = entries[: args.limit]
    search = jps if args.search == "jps" else astar
    rows = []
    t0 = time.perf_counter()
    for e in _progress(entries, len(entries), "scenarios"):
        if (e.width, e.height) != (grid.shape[1], grid.shape[0]):
            raise ScenarioError(
                f"{args.scen}:{e.line}: map size {e.width}x{e.height} does not match "
                f"{args.map} ({grid.shape[1]}x{grid.shape[0]})"
            )
        for label, rc in (("start", e.start), ("goal", e.goal)):
            if not grid.contains_rc(rc):
                raise ScenarioError(
                    f"{args.scen}:{e.line}: {label} {rc[::-1]} lies outside the map"
                )
        res = search(grid.occupied, e.start, e.goal, heuristic=args.heuristic)
        ok = bool(res) and abs(res.cost - e.optimal) <= e.tolerance()
        rows.append(
            {
                "line": e.line,
                "bucket": e.bucket,
                "start": list(e.start),
                "goal": list(e.goal),
                "optimal": e.optimal,
                "length": res.cost if res else None,
                "status": res.status.value,
                "match": ok,
            }
        )
    elapsed = time.perf_counter() - t0
    matched = sum(bool(r["match"]) for r in rows)
    if args.json:
        print(
            json.dumps(
                {
                    "map": args.map,
                    "scen": args.scen,
                    "problems": len(rows),
                    "matched": matched,
                    "seconds": elapsed,
                    "results": rows,
                }
            )
        )
    else:
        for r in rows:
            if not r["match"]:
                print(f"MISMATCH line {r['line']}: length {r['length']} optimal {r['optimal']}")
        print(
            f"{matched}/{len(rows)} lengths match the optimal lengths of {Path(args.scen).name} "
            f"({elapsed:.2f} s, {1e3 * elapsed / max(len(rows), 1):.2f} ms per problem)"
        )
    return EXIT_OK if matched == len(rows) else EXIT_FAILED
