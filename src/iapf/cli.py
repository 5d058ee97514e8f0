"""The ``iapf`` command line (SPEC §6). Exit status: 0 done, 1 planning failed, 2 bad input.

Every command takes ``--json`` (one JSON object on stdout, for scripts); the commands that
plan take the problem from ``--scenario`` (a TOML file or a built-in name) or from
``--map`` (ROS map_server YAML, MovingAI ``.map`` or an image) with ``--start``/``--goal``,
parameters from ``--config FILE.toml`` and ``--set key=value``, in that order.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tomllib
from collections.abc import Iterable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, TypeVar

from . import __version__
from .errors import IapfError, ParameterError, ScenarioError
from .planners import PLANNERS, plan
from .result import PlanResult
from .scenarios import Scenario, builtin, builtin_names

__all__ = ["main"]

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2
CASES = ("gnron", "single-obstacle", "wall", "u-trap", "corridor")
T = TypeVar("T")

_EXAMPLES = {
    "demo": ["iapf demo", "iapf demo --out figures --json > measures.json"],
    "plan": [
        "iapf plan --scenario u-trap",
        "iapf plan --scenario my_room.toml --method apf --json",
        "iapf plan --map floor.yaml --start 1.5,2.0 --goal 8.0,6.5 --robot-radius 0.25",
        "iapf plan --map arena2.map --start 20.5,30.5 --goal 40.5,12.5 --out path.csv",
        "iapf plan --scenario indoor --set eta=4 --set robot.step=0.2 --plot indoor.png",
    ],
    "scen": [
        "iapf scen arena2.map arena2.map.scen",
        "iapf scen 8room_000.map 8room_000.map.scen --limit 100 --heuristic octile --json",
    ],
    "show": ["iapf show --scenario indoor", "iapf show --map floor.yaml --out floor.png"],
    "field": [
        "iapf field --scenario gnron --out gnron_field.png",
        "iapf field --scenario u-trap --set rho0=2 --target 12,15",
    ],
    "animate": [
        "iapf animate --scenario u-trap --out u.gif",
        "iapf animate --scenario indoor --method apf --out classic.mp4 --fps 20",
    ],
}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _command(sub: Any, name: str, text: str) -> argparse.ArgumentParser:
    epilog = "examples:\n" + "\n".join(f"  {e}" for e in _EXAMPLES[name])
    cmd: argparse.ArgumentParser = sub.add_parser(
        name,
        help=text,
        description=text,
        epilog=epilog,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    cmd.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    return cmd


def _problem_arguments(cmd: argparse.ArgumentParser) -> None:
    src = cmd.add_mutually_exclusive_group(required=True)
    src.add_argument("--scenario", help=f"TOML file or built-in ({', '.join(builtin_names())})")
    src.add_argument("--map", help="ROS map_server .yaml, MovingAI .map, or an image")
    cmd.add_argument("--start", help="X,Y in metres (with --map)")
    cmd.add_argument("--goal", help="X,Y in metres (with --map)")
    cmd.add_argument("--resolution", type=float, help="metres per cell (.map: 1, images: needed)")
    cmd.add_argument("--origin", help="X,Y of an image map's lower-left corner (default 0,0)")
    cmd.add_argument(
        "--unknown",
        choices=("occupied", "free"),
        default="occupied",
        help="what unknown cells of a ROS map are (default occupied)",
    )
    cmd.add_argument("--robot-radius", type=float, help="robot radius, metres")
    cmd.add_argument("--config", help="TOML file with [planner] and [robot] tables")
    cmd.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a parameter (eta=4, robot.step=0.2); repeatable",
    )


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="iapf", description="Improved Artificial Potential Field path planning.")
    p.add_argument("--version", action="version", version=f"iapf {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    d = _command(sub, "demo", "the paper's experiment and the five problem cases")
    d.add_argument("--out", default="out/demo", help="folder for the figures (default out/demo)")

    q = _command(sub, "plan", "plan one problem")
    _problem_arguments(q)
    q.add_argument("--method", default="iapf", choices=tuple(PLANNERS))
    q.add_argument(
        "--out", help="write the path: PATH.csv (x,y), PATH.json or PATH.yaml (nav_msgs/Path)"
    )
    q.add_argument("--plot", help="write a figure of the run to FIG.png")

    s = _command(sub, "scen", "A* (or JPS) on a MovingAI scenario file")
    s.add_argument("map", help="MovingAI .map file")
    s.add_argument("scen", help="MovingAI .scen file")
    s.add_argument("--limit", type=int, default=None, help="only the first N problems")
    s.add_argument("--heuristic", default="euclidean", choices=("euclidean", "octile"))
    s.add_argument("--search", default="astar", choices=("astar", "jps"))

    w = _command(sub, "show", "the map, the obstacles inflated by the robot, start and goal")
    _problem_arguments(w)
    w.add_argument("--out", default="show.png", help="figure file (default show.png)")

    f = _command(sub, "field", "the potential and the force field, classic beside improved")
    _problem_arguments(f)
    f.add_argument("--target", help="X,Y the improved field attracts to (default the goal)")
    f.add_argument("--out", default="field.png", help="figure file (default field.png)")

    a = _command(sub, "animate", "an animation of a run: the robot, its target, its force")
    _problem_arguments(a)
    a.add_argument("--method", default="iapf", choices=("iapf", "apf"))
    a.add_argument("--fps", type=int, default=15, help="frames per second (default 15)")
    a.add_argument("--out", default="run.gif", help="run.gif, or run.mp4 with ffmpeg")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    args = _parser().parse_args(argv)
    commands = {
        "demo": _demo,
        "plan": _plan,
        "scen": _scen,
        "show": _show,
        "field": _field,
        "animate": _animate,
    }
    try:
        return commands[args.command](args)
    except IapfError as exc:
        print(f"iapf: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("iapf: interrupted", file=sys.stderr)
        return 130


def _progress(items: Iterable[T], total: int, what: str) -> Iterable[T]:
    """A progress bar on stderr when it is a terminal; the items unchanged otherwise."""
    if not sys.stderr.isatty():
        return items
    from tqdm import tqdm

    return tqdm(items, total=total, desc=what, unit="", leave=False)


# -- the problem: scenario or map, config, overrides ----------------------------------
def _xy(name: str, text: str | None, need: str = "with --map") -> tuple[float, float]:
    if text is None:
        raise ParameterError(f"--{name} X,Y is required {need}")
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


def _parse_set(items: list[str]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``--set`` items as planner and robot overrides; values are TOML (4, 0.2, "jps")."""
    planner: dict[str, Any] = {}
    robot: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ParameterError(f"--set needs KEY=VALUE, got {item!r}")
        try:
            value = tomllib.loads(f"v = {text.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            value = text.strip()  # a bare word: a string (targets=on-trap)
        table, dot, name = key.rpartition(".")
        if dot and table not in ("planner", "robot"):
            raise ParameterError(f"--set {key}: the table must be planner or robot")
        (robot if table == "robot" else planner)[name] = value
    return planner, robot


def _map_scenario(args: argparse.Namespace) -> Scenario:
    from .gridworld import GridWorld
    from .io.maps import read_any_map

    origin = _xy("origin", args.origin) if args.origin else None
    if args.resolution is not None and not (math.isfinite(args.resolution) and args.resolution > 0):
        raise ParameterError(f"--resolution must be > 0, got {args.resolution}")
    grid = read_any_map(args.map, resolution=args.resolution, origin=origin, unknown=args.unknown)
    return Scenario(
        Path(args.map).stem, GridWorld(grid), _xy("start", args.start), _xy("goal", args.goal)
    )


def _scenario(args: argparse.Namespace) -> Scenario:
    from . import load_scenario

    sc = load_scenario(args.scenario) if args.scenario else _map_scenario(args)
    planner: dict[str, Any] = dict(sc.planner)
    robot = sc.robot
    if args.config:
        extra_planner, extra_robot = _read_config(args.config)
        planner.update(extra_planner)
        robot = robot.with_overrides(extra_robot, where=args.config)
    set_planner, set_robot = _parse_set(args.set)
    planner.update(set_planner)
    robot = robot.with_overrides(set_robot, where="--set")
    if args.robot_radius is not None:
        robot = robot.with_overrides({"radius": args.robot_radius}, where="--robot-radius")
    return replace(sc, robot=robot, planner=planner)


def _checked_plan(sc: Scenario, method: str) -> PlanResult:
    """``plan``, with an invalid start or goal reported as bad input (exit 2)."""
    res = plan(sc, method)
    if res.status.value.startswith("invalid"):
        what = "start" if res.status.value == "invalid start" else "goal"
        p = sc.start if what == "start" else sc.goal
        raise ScenarioError(
            f"{what} ({p[0]}, {p[1]}) lies inside an obstacle or within the robot radius "
            f"{sc.robot.radius} of one"
        )
    return res


# -- commands ------------------------------------------------------------------------------
def _plan(args: argparse.Namespace) -> int:
    from .io.files import write_json, write_path_csv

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
        from .io.paths import write_path_yaml

        write_path_yaml(args.out, res.path)
    if args.plot:
        from .plots import case_figure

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
    from .plots import case_figure, comparison_figure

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
    from .plots import show_figure

    sc = _scenario(args)
    return _figure_done(args, show_figure(sc, args.out), sc)


def _field(args: argparse.Namespace) -> int:
    from .plots import field_figure

    sc = _scenario(args)
    target = _xy("target", args.target) if args.target else None
    return _figure_done(args, field_figure(sc, args.out, target=target), sc)


def _animate(args: argparse.Namespace) -> int:
    from .plots import animate

    if args.fps < 1:
        raise ParameterError(f"--fps must be >= 1, got {args.fps}")
    sc = _scenario(args)
    res = _checked_plan(sc, args.method)
    path = animate(sc, res, args.out, fps=args.fps)
    _figure_done(args, path, sc, status=res.status.value, steps=res.metrics.steps)
    return EXIT_OK


def _scen(args: argparse.Namespace) -> int:
    import time

    from .astar import astar
    from .io.movingai import read_map, read_scen
    from .jps import jps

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


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
