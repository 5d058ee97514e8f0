"""The ``iapf`` command line (SPEC §6). Exit status: 0 done, 1 planning failed, 2 bad input."""

from __future__ import annotations

import argparse
import json
import math
import sys
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from . import __version__
from .errors import IapfError, ParameterError, ScenarioError
from .planners import PLANNERS, plan
from .result import PlanResult
from .scenarios import Scenario, builtin, builtin_names

__all__ = ["main"]

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2
CASES = ("gnron", "single-obstacle", "wall", "u-trap", "corridor")

_EPILOG = {
    "demo": "examples:\n  iapf demo\n  iapf demo --out figures --json > measures.json",
    "plan": (
        "examples:\n  iapf plan --scenario u-trap\n"
        "  iapf plan --scenario my_room.toml --method apf --json\n"
        "  iapf plan --map arena2.map --start 20.5,30.5 --goal 40.5,12.5 --out path.csv\n"
        "  iapf plan --scenario indoor --plot indoor.png --config params.toml"
    ),
    "scen": (
        "examples:\n  iapf scen arena2.map arena2.map.scen\n"
        "  iapf scen 8room_000.map 8room_000.map.scen --limit 100 --json"
    ),
}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="iapf", description="Improved Artificial Potential Field path planning.")
    p.add_argument("--version", action="version", version=f"iapf {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    fmt = argparse.RawDescriptionHelpFormatter

    d = sub.add_parser(
        "demo",
        help="the paper's experiment and the five problem cases",
        epilog=_EPILOG["demo"],
        formatter_class=fmt,
    )
    d.add_argument("--out", default="out/demo", help="folder for the figures (default out/demo)")
    d.add_argument("--json", action="store_true", help="print the measures as JSON")

    q = sub.add_parser("plan", help="plan one problem", epilog=_EPILOG["plan"], formatter_class=fmt)
    src = q.add_mutually_exclusive_group(required=True)
    src.add_argument(
        "--scenario", help=f"TOML file or built-in name ({', '.join(builtin_names())})"
    )
    src.add_argument("--map", help="MovingAI .map file (cells of --resolution metres)")
    q.add_argument("--start", help="X,Y in metres (with --map)")
    q.add_argument("--goal", help="X,Y in metres (with --map)")
    q.add_argument("--resolution", type=float, default=1.0, help="metres per cell of --map")
    q.add_argument("--robot-radius", type=float, default=None, help="robot radius, metres")
    q.add_argument("--method", default="iapf", choices=tuple(PLANNERS))
    q.add_argument("--config", help="TOML file with [planner] and [robot] tables")
    q.add_argument("--out", help="write the path to PATH.csv (x,y) or PATH.json")
    q.add_argument("--plot", help="write a figure of the run to FIG.png")
    q.add_argument("--json", action="store_true", help="print one JSON object on stdout")

    s = sub.add_parser(
        "scen", help="A* on a MovingAI scenario file", epilog=_EPILOG["scen"], formatter_class=fmt
    )
    s.add_argument("map", help="MovingAI .map file")
    s.add_argument("scen", help="MovingAI .scen file")
    s.add_argument("--limit", type=int, default=None, help="only the first N problems")
    s.add_argument("--heuristic", default="euclidean", choices=("euclidean", "octile"))
    s.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        if args.command == "demo":
            return _demo(args)
        if args.command == "plan":
            return _plan(args)
        return _scen(args)
    except IapfError as exc:
        print(f"iapf: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("iapf: interrupted", file=sys.stderr)
        return 130


# -- plan ------------------------------------------------------------------------------
def _xy(name: str, text: str | None) -> tuple[float, float]:
    if text is None:
        raise ParameterError(f"--{name} X,Y is required with --map")
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise ParameterError(f"--{name} must be X,Y in metres, got {text!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ParameterError(f"--{name} must be finite, got {text!r}")
    return x, y


def _read_config(path: str) -> tuple[dict[str, Any], dict[str, Any]]:
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    unknown = set(data) - {"planner", "robot"}
    if unknown:
        raise ScenarioError(
            f"{path}: unknown table(s) {sorted(unknown)}; expected [planner], [robot]"
        )
    return dict(data.get("planner", {})), dict(data.get("robot", {}))


def _scenario(args: argparse.Namespace) -> Scenario:
    from dataclasses import replace

    from . import load_scenario

    if args.scenario:
        sc = load_scenario(args.scenario)
    else:
        from .gridworld import GridWorld
        from .io.movingai import read_map

        if args.resolution <= 0 or not math.isfinite(args.resolution):
            raise ParameterError(f"--resolution must be > 0, got {args.resolution}")
        world = GridWorld(read_map(args.map, resolution=args.resolution))
        sc = Scenario(Path(args.map).stem, world, _xy("start", args.start), _xy("goal", args.goal))
    planner: dict[str, Any] = dict(sc.planner)
    robot = sc.robot
    if args.config:
        extra_planner, extra_robot = _read_config(args.config)
        planner.update(extra_planner)
        robot = robot.with_overrides(extra_robot, where=args.config)
    if args.robot_radius is not None:
        robot = robot.with_overrides({"radius": args.robot_radius}, where="--robot-radius")
    return replace(sc, robot=robot, planner=planner)


def _plan(args: argparse.Namespace) -> int:
    from .io.files import write_json, write_path_csv

    sc = _scenario(args)
    if args.out and Path(args.out).suffix not in (".csv", ".json"):
        raise ParameterError(f"--out must end in .csv or .json, got {args.out}")
    res = plan(sc, args.method)
    if res.status.value.startswith("invalid"):
        what = "start" if res.status.value == "invalid start" else "goal"
        p = sc.start if what == "start" else sc.goal
        raise ScenarioError(
            f"{what} ({p[0]}, {p[1]}) lies inside an obstacle or within the robot radius "
            f"{sc.robot.radius} of one"
        )
    if args.out:
        if args.out.endswith(".csv"):
            write_path_csv(args.out, res.path)
        else:
            write_json(args.out, res.as_dict())
    if args.plot:
        from .plots import case_figure

        case_figure(sc, {args.method: res}, args.plot)
    if args.json:
        print(json.dumps({"scenario": sc.name, **res.as_dict()}))
    else:
        print(_table([(sc.name, res)]))
    return EXIT_OK if res else EXIT_FAILED


# -- demo ------------------------------------------------------------------------------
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
    from .plots import case_figure, comparison_figure

    out = Path(args.out)
    rows: list[tuple[str, PlanResult]] = []
    figures: list[str] = []
    for name in ("indoor", *CASES):
        sc = builtin(name)
        results = {m: plan(sc, m) for m in ("apf", "iapf")}
        rows += [(name, r) for r in results.values()]
        if name == "indoor":
            figures.append(str(comparison_figure(sc, results, out / "fig5_indoor.png")))
        figures.append(str(case_figure(sc, results, out / f"case_{name}.png")))
    if args.json:
        print(
            json.dumps(
                {
                    "figures": figures,
                    "runs": [{"scenario": n, **_summary(r)} for n, r in rows],
                }
            )
        )
    else:
        print(_table(rows))
        print("\nfigures:\n  " + "\n  ".join(figures))
    return EXIT_OK


def _summary(r: PlanResult) -> dict[str, Any]:
    d = r.as_dict()
    d.pop("path")
    d.pop("targets")
    return d


# -- scen ------------------------------------------------------------------------------
def _scen(args: argparse.Namespace) -> int:
    import time

    from .astar import astar
    from .io.movingai import read_map, read_scen

    grid = read_map(args.map)
    entries = read_scen(args.scen)
    if args.limit is not None:
        if args.limit < 1:
            raise ParameterError(f"--limit must be >= 1, got {args.limit}")
        entries = entries[: args.limit]
    rows = []
    t0 = time.perf_counter()
    for e in entries:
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
        res = astar(grid.occupied, e.start, e.goal, heuristic=args.heuristic)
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


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
