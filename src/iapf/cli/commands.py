"""What each ``iapf`` command does (docs/guide/planning.md, "Command line").

Exit status: 0 done, 1 planning failed, 2 bad input.
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Sequence
from contextlib import nullcontext
from pathlib import Path
from typing import Any

from ..errors import (
    IapfError,
    ParameterError,
    PluginError,
    exit_status,
    interruption,
    sigterm_interrupts,
)
from ..io.files import json_text
from ..io.reading import recording_inputs
from ..planners import PLANNERS, plan
from ..result import PlanResult
from ..scenario import Scenario
from ..scenarios.builtin import builtin
from ..warmup import compile_notice
from .drive import drive_command
from .experiments import bench_run, bench_summarize, generate
from .output import check_outputs, drop_stdout, emit
from .parser import EXIT_BAD_INPUT, build_parser
from .problem import (
    checked_plan,
    command_scenario,
    one_line,
    parse_xy,
    progress_bar,
    warn_unused,
    warnings_as_lines,
)

EXIT_OK, EXIT_FAILED = 0, 1
MAX_FPS = 100  # a GIF counts frame times in hundredths of a second
CASES = ("gnron", "single-obstacle", "wall", "u-trap", "corridor")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["bench"] and argv[1:2] and argv[1] not in ("run", "summarize", "-h", "--help"):
        argv.insert(1, "run")  # iapf bench SUITE ... is iapf bench run SUITE ...
    for arg in argv:  # no file name or value can hold one (the OS passes none in argv)
        if "\x00" in arg:
            print(f"iapf: error: argument {one_line(repr(arg))} holds a NUL byte", file=sys.stderr)
            return EXIT_BAD_INPUT
    try:
        args = build_parser().parse_args(argv)
    except BrokenPipeError:  # --help into a closed pipe
        drop_stdout()
        return EXIT_OK
    except PluginError as exc:  # the choices of the options come from the registries
        print(f"iapf: error: {one_line(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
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
        "compile": _compile,
    }
    # a kill (timeout, a scheduler) unwinds like Ctrl-C, so no temporary file is left; a
    # handler of the program that calls main() is left alone, and restored after
    own = signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    try:
        # no command writes over a file it read; a first run says that it compiles (iapf
        # compile need not)
        notice = nullcontext() if args.command == "compile" else compile_notice()
        with sigterm_interrupts() if own else nullcontext(), recording_inputs():
            with notice, warnings_as_lines():
                return commands[args.command](args)
    except IapfError as exc:
        print(f"iapf: error: {one_line(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        drop_stdout()
        return EXIT_OK
    except OSError as exc:  # a file that cannot be written or read: the path is the input
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"iapf: error: {where}{one_line(exc.strerror or exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt as stop:
        print("iapf: interrupted", file=sys.stderr)
        return exit_status(stop)
    except Exception as exc:
        wrapped = interruption(exc)  # Ctrl-C inside compiled code comes back as a SystemError
        if wrapped is None:
            raise
        print("iapf: interrupted", file=sys.stderr)
        return exit_status(wrapped)


def _compile(args: argparse.Namespace) -> int:
    from .compiling import compile_everything

    seconds = compile_everything()
    if args.json:
        emit(json_text({"seconds": seconds}))
    else:
        emit(f"compiled every kernel in {seconds:.1f} s (cached for later runs)")
    return EXIT_OK


def _plan(args: argparse.Namespace) -> int:
    from ..io.files import outputs_together, write_json, write_path_csv

    suffix = Path(args.out).suffix if args.out else ""
    if args.out and suffix not in (".csv", ".json", ".yaml", ".yml"):
        raise ParameterError(f"--out must end in .csv, .json or .yaml, got {args.out}")
    if args.plot:
        from ..plots.style import figure_format

        figure_format(args.plot, "--plot")
    sc = command_scenario(args)
    warn_unused(args, args.method)
    check_outputs(("--out", args.out), ("--plot", args.plot))
    res = checked_plan(sc, args.method, args)
    with outputs_together():  # --out and --plot: both written, or neither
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
        emit(json_text({"scenario": sc.name, **res.as_dict()}))
    else:
        emit(_table([(sc.name, res)]))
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
    for name in progress_bar(names, len(names), "demo"):
        sc = builtin(name)
        results = {m: plan(sc, m) for m in ("apf", "iapf")}
        rows += [(name, r) for r in results.values()]
        if name == "indoor":
            figures.append(str(comparison_figure(sc, results, out / "fig5_indoor.png")))
        figures.append(str(case_figure(sc, results, out / f"case_{name}.png")))
    if args.json:
        runs = [{"scenario": n, **_summary(r)} for n, r in rows]
        emit(json_text({"figures": figures, "runs": runs}))
    else:
        emit(_table(rows))
        emit("\nfigures:\n  " + "\n  ".join(figures))
    return EXIT_OK


def _summary(r: PlanResult) -> dict[str, Any]:
    d = r.as_dict()
    d.pop("path")
    d.pop("targets")
    return d


def _figure_done(args: argparse.Namespace, path: Path, sc: Scenario, **extra: Any) -> int:
    if args.json:
        emit(json_text({"figure": str(path), "scenario": sc.name, **extra}))
    else:
        emit(f"wrote {path}")
    return EXIT_OK


def _figure(args: argparse.Namespace) -> Scenario:
    """The scenario of a figure command, its --out checked first."""
    from ..plots.style import figure_format

    figure_format(args.out, "--out")
    sc = command_scenario(args)
    check_outputs(("--out", args.out))
    return sc


def _show(args: argparse.Namespace) -> int:
    from ..plots import show_figure

    sc = _figure(args)
    return _figure_done(args, show_figure(sc, args.out), sc)


def _field(args: argparse.Namespace) -> int:
    from ..plots import field_figure

    sc = _figure(args)
    target = parse_xy("target", args.target) if args.target else None
    if target is not None:
        x0, y0, x1, y1 = sc.world.bounds
        if not (x0 <= target[0] <= x1 and y0 <= target[1] <= y1):
            raise ParameterError(
                f"--target ({target[0]:g}, {target[1]:g}) lies outside the map "
                f"[{x0:g}, {x1:g}] x [{y0:g}, {y1:g}]"
            )
    return _figure_done(args, field_figure(sc, args.out, target=target), sc)


def _animate(args: argparse.Namespace) -> int:
    from ..plots import animate

    if not 1 <= args.fps <= MAX_FPS:
        raise ParameterError(f"--fps must lie in [1, {MAX_FPS}], got {args.fps}")
    if Path(args.out).suffix.lower() not in (".gif", ".mp4"):
        raise ParameterError(f"--out must end in .gif or .mp4, got {args.out}")
    sc = command_scenario(args)
    warn_unused(args, args.method)
    check_outputs(("--out", args.out))
    res = checked_plan(sc, args.method, args)
    path = animate(sc, res, args.out, fps=args.fps)
    _figure_done(args, path, sc, status=res.status.value, steps=res.metrics.steps)
    return EXIT_OK


def _export(args: argparse.Namespace) -> int:
    from .. import load_scenario
    from ..io.maps import ROS_SUFFIXES
    from ..io.ros import write_ros_map
    from ..world.gridworld import GridWorld

    if not args.resolution > 0:
        raise ParameterError(f"--resolution must be > 0, got {args.resolution}")
    out = Path(args.out)
    if out.suffix.lower() not in ROS_SUFFIXES:  # what iapf plan --map reads as a ROS map
        raise ParameterError(f"--out must end in .yaml or .yml, got {args.out}")
    sc = load_scenario(args.scenario)
    world = sc.world
    image = out.with_name(f"{out.stem}.{args.image}")
    check_outputs(("--out", args.out), ("the image of --out", str(image)))
    if not args.force:
        _check_own_image(out, image)
    try:  # checked against the cell limit before a cell is allocated
        grid = world.grid if isinstance(world, GridWorld) else world.occupancy(args.resolution, 0.0)
    except ParameterError as exc:
        raise ParameterError(f"--resolution {args.resolution:g}: {exc}") from None
    path = write_ros_map(grid, args.out, image_format=args.image)
    if args.json:
        emit(
            json_text(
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
        emit(f"wrote {path} ({grid.shape[1]} x {grid.shape[0]} cells of {grid.resolution} m)")
    return EXIT_OK


def _check_own_image(out: Path, image: Path) -> None:
    """An image that exists beside the YAML is replaced only when the YAML being replaced is
    its map (a second export of the same map); another map's image (``u.pgm`` of a ``u.yaml``,
    when writing ``u.yml``) is refused without --force."""
    if not image.exists():
        return
    from ..io.ros import read_ros_meta_image

    if read_ros_meta_image(out) == image.resolve():
        return
    raise ParameterError(
        f"--out {out} would replace {image}, which {out} does not name as its image "
        "(another map's, perhaps); use --force to replace it"
    )


def _scen(args: argparse.Namespace) -> int:
    import time

    from ..experiments.suites import check_scen_entry
    from ..io.movingai import read_map, read_scen
    from ..search.registry import get_search

    grid = read_map(args.map)
    entries = read_scen(args.scen)
    if args.limit is not None:
        if args.limit < 1:
            raise ParameterError(f"--limit must be >= 1, got {args.limit}")
        entries = entries[: args.limit]
    for e in entries:  # every problem is checked before the first search
        check_scen_entry(e, grid, args.scen, args.map)
    search = get_search(args.search)
    rows = []
    t0 = time.perf_counter()
    for e in progress_bar(entries, len(entries), "scenarios"):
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
        emit(
            json_text(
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
                emit(f"MISMATCH line {r['line']}: length {r['length']} optimal {r['optimal']}")
        emit(
            f"{matched}/{len(rows)} lengths match the optimal lengths of {Path(args.scen).name} "
            f"({elapsed:.2f} s, {1e3 * elapsed / max(len(rows), 1):.2f} ms per problem)"
        )
    return EXIT_OK if matched == len(rows) else EXIT_FAILED
