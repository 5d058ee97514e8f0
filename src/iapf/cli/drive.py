"""``iapf drive``: drive a simulated robot online (see docs/guide/online.md).

Exit 0 when the goal was reached, 1 when not, 2 for bad input.

``--start -2.25,3`` works (ROS map origins are usually negative): like every parser of the
command line, the drive parser takes an argument that looks like a negative number as a
value, not an option (:mod:`iapf.cli.parser`).
"""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from ..field.config import parse_value
from ..io.files import atomic_write
from ..io.reading import check_not_input
from ..online import CONTROLLERS, KNOWN, PERCEPTION, online_names
from ..online.drive import drive, resolve_scenario
from ..online.result import DriveResult
from ..scenarios import builtin_names
from .problem import finite_number

__all__ = ["add_drive_parser", "drive_command", "EXAMPLES"]

EXAMPLES = [
    "iapf drive --scenario indoor-box",
    "iapf drive --scenario lab-crowd --controller dwa --json",
    "iapf drive --scenario corridor-people --animate run.gif --plot run.png --bag run.mcap",
    "iapf drive --map world.yaml --start -2.25,3,1.57 --goal -2.25,13 --known none",
    "iapf drive --scenario indoor --pedestrians 10 --seed 3 --set robot.v_max=0.8 --set eta=4",
]
SUFFIXES = {"out": (".csv",), "animate": (".gif", ".mp4"), "plot": (".png",), "bag": None}
TABLES = ("robot", "laser", "planning", "drive", "safety")


def add_drive_parser(sub: Any, command: Any) -> None:
    """Register ``drive`` on the subparsers ``sub`` (``command`` makes a subcommand)."""
    d = command(sub, "drive", "drive a simulated robot online: laser, limits, people, replanning")
    src = d.add_mutually_exclusive_group(required=True)
    src.add_argument(
        "--scenario",
        help=f"online ({', '.join(online_names())}), offline ({', '.join(builtin_names())}) "
        "or a TOML file",
    )
    src.add_argument("--map", help="ROS map_server .yaml, MovingAI .map, or an image")
    d.add_argument("--start", help="X,Y[,YAW] in metres and radians (with --map)")
    d.add_argument("--goal", help="X,Y in metres (with --map)")
    d.add_argument("--resolution", type=finite_number, help="metres per cell of an image map")
    d.add_argument("--origin", help="X,Y of an image map's lower-left corner")
    d.add_argument("--controller", default="iapf", choices=tuple(CONTROLLERS))
    d.add_argument(
        "--known", choices=KNOWN, help="what the robot knows at the start (default: the scenario's)"
    )
    d.add_argument(
        "--pedestrians", type=int, help="N seeded random people instead of the scenario's"
    )
    d.add_argument(
        "--perception",
        choices=PERCEPTION,
        help="how the controller learns of the people: the laser tracker (the scenario's "
        "default) or oracle, the true people (for reference only)",
    )
    d.add_argument(
        "--seed", type=int, default=0, help="seeds the laser noise and random people (0)"
    )
    d.add_argument("--robot-radius", type=finite_number, help="robot radius, metres")
    d.add_argument(
        "--robot",
        help="a named robot with its laser instead of the scenario's: jackal (the Clearpath "
        "Jackal as BARN runs it: footprint box, 2 m/s, Hokuyo UST-10)",
    )
    d.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="controller parameter (eta=4), robot.KEY, laser.KEY, planning.KEY, "
        "safety.KEY or drive.KEY (time_limit, goal_tolerance, rate); repeatable",
    )
    d.add_argument(
        "--safety",
        choices=("on", "off"),
        default="on",
        help="the safety layer after the controller (a collision monitor on time to "
        "collision; default on)",
    )
    d.add_argument("--out", help="the trajectory as CSV (run.csv)")
    d.add_argument("--animate", help="an animation: run.gif, or run.mp4 with ffmpeg")
    d.add_argument("--plot", help="a figure of the run and of v and omega: run.png")
    d.add_argument("--bag", help="a ROS 2 bag: run.mcap (one MCAP file) or a folder")


def _numbers(name: str, text: str | None, counts: tuple[int, ...]) -> tuple[float, ...]:
    if text is None:
        raise ParameterError(f"--{name} is required with --map")
    try:
        vals = tuple(float(v) for v in text.split(","))
    except ValueError:
        vals = ()
    if len(vals) not in counts or not all(math.isfinite(v) for v in vals):
        shape = "X,Y[,YAW]" if 3 in counts else "X,Y"
        raise ParameterError(f"--{name} must be {shape} (finite numbers), got {text!r}")
    return vals


def _sets(items: list[str]) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {t: {} for t in (*TABLES, "controller")}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ParameterError(f"--set needs KEY=VALUE, got {item!r}")
        table, dot, name = key.rpartition(".")
        if dot and table not in TABLES:
            raise ParameterError(f"--set {key}: the table must be one of {', '.join(TABLES)}")
        out[table if dot else "controller"][name] = parse_value(text)
    return out


def _scenario(args: argparse.Namespace, robot: Any) -> Any:
    """The scenario, driven by its own robot with ``robot``'s fields (``--robot-radius``,
    ``--set robot.KEY``) replaced: its start and goal are checked against that robot."""
    from ..online import OnlineScenario, RobotModel
    from ..online.core_world import GridWorld, read_any_map
    from ..online.robot import robot_with

    if args.scenario is not None and not args.scenario.strip():
        raise ParameterError(
            f"--scenario needs a TOML file or a built-in name, got {args.scenario!r}"
        )
    if args.scenario:
        if args.start or args.goal:
            raise ParameterError("--start and --goal go with --map; a scenario has its own")
        return resolve_scenario(args.scenario, robot or None)
    start = _numbers("start", args.start, (2, 3))
    goal = _numbers("goal", args.goal, (2,))
    origin = _numbers("origin", args.origin, (2,)) if args.origin else None
    grid = read_any_map(args.map, resolution=args.resolution, origin=origin, unknown="occupied")
    world = GridWorld(grid)
    yaw = start[2] if len(start) == 3 else math.atan2(goal[1] - start[1], goal[0] - start[0])
    return OnlineScenario(
        Path(args.map).stem,
        world,
        world,
        (start[0], start[1], yaw),
        (goal[0], goal[1]),
        robot=robot_with(RobotModel(), robot),
    )


def _check_suffixes(args: argparse.Namespace) -> None:
    for name, allowed in SUFFIXES.items():
        value = getattr(args, name)
        if value is not None and not value.strip():
            raise ParameterError(f"--{name} needs a file name, got an empty one")
        if value and allowed and Path(value).suffix.lower() not in allowed:
            raise ParameterError(f"--{name} must end in {' or '.join(allowed)}, got {value}")
    if args.bag and Path(args.bag).suffix and Path(args.bag).suffix.lower() != ".mcap":
        raise ParameterError(
            f"--bag must be a .mcap file or a folder (a name without a suffix), got {args.bag}"
        )
    if args.animate and Path(args.animate).suffix.lower() == ".mp4":
        from matplotlib import animation

        if not animation.writers.is_available("ffmpeg"):
            raise ParameterError(f"--animate {args.animate}: an .mp4 needs ffmpeg; use a .gif")


def _check_outputs(args: argparse.Namespace) -> None:
    """Before the drive: no output is an input (the scenario or map just read), a folder or
    another output; a folder given to --bag is checked only against the inputs."""
    from .output import check_outputs

    files = [("--out", args.out), ("--plot", args.plot), ("--animate", args.animate)]
    if args.bag and Path(args.bag).suffix.lower() == ".mcap":
        files.append(("--bag", args.bag))
    elif args.bag:
        check_not_input(args.bag, "--bag")
        _check_bag_folder(args.bag, files)
    check_outputs(*files)


def _check_bag_folder(bag: str, files: list[tuple[str, str | None]]) -> None:
    """A bag folder replaces only a bag (never a folder of inputs or outputs), and holds
    no other output of the run."""
    from ..online.bag import check_bag_target

    check_bag_target(bag, "--bag")
    folder = Path(os.path.realpath(bag))
    for option, path in files:
        if path and folder in Path(os.path.realpath(path)).parents:
            raise ParameterError(f"{option} {path} lies inside the --bag folder {bag}")


def _write_csv(path: str, res: DriveResult) -> None:
    tr = res.trajectory

    def body(fh: Any) -> None:
        fh.write("t,x,y,yaw,v,vy,omega,cmd_v,cmd_vy,cmd_omega,step_ms,robot_radius\n")
        for i in range(len(tr)):
            row = [tr.time[i], *tr.pose[i], *tr.velocity[i], *tr.command[i], tr.step_ms[i]]
            row.append(res.robot_radius)
            fh.write(",".join(repr(float(v)) for v in row) + "\n")

    atomic_write(path, body)


def drive_command(args: argparse.Namespace) -> int:
    """Run ``iapf drive``; returns the exit status."""
    from ..online.laser import Laser
    from ..online.planning import PlanningConfig
    from ..online.robot import RobotModel

    _check_suffixes(args)
    sets = _sets(args.set)
    if args.robot_radius is not None:
        sets["robot"]["radius"] = args.robot_radius
    _replace(RobotModel, RobotModel(), sets["robot"], "robot")  # names and ranges, first
    robot: Any = sets["robot"]
    if args.robot is not None:  # a named robot, its laser, the --set values over them
        from ..online.presets import preset
        from ..online.robot import robot_with

        named = preset(args.robot)
        robot = robot_with(named.robot, sets["robot"])
    sc = _scenario(args, robot)
    if args.robot is not None:
        from dataclasses import replace

        sc = replace(sc, laser=named.laser)
    _check_outputs(args)  # the inputs are known (and recorded) once the scenario is read
    laser = _replace(Laser, sc.laser, sets["laser"], "laser") if sets["laser"] else sc.laser
    planning = _replace(PlanningConfig, PlanningConfig(), sets["planning"], "planning")
    if args.pedestrians is not None and args.pedestrians < 0:
        raise ParameterError(f"--pedestrians must be >= 0, got {args.pedestrians}")
    extra = sets["drive"]
    unknown = set(extra) - {"time_limit", "goal_tolerance", "rate"}
    if unknown:
        raise ParameterError(
            f"--set drive.{sorted(unknown)[0]}: known are time_limit, goal_tolerance, rate"
        )
    record = bool(args.animate or args.bag)
    from ..online.safety import SafetyParams

    safety = _replace(SafetyParams, SafetyParams(), sets["safety"], "safety")
    if args.safety == "off":
        from dataclasses import replace

        safety = replace(safety, enabled=False)
    res = drive(
        sc,
        args.controller,
        known=args.known,
        perception=args.perception,
        pedestrians=args.pedestrians,
        seed=args.seed,
        laser=laser,
        params=sets["controller"],
        planning=planning,
        record=record,
        safety=safety,
        **extra,
    )
    _outputs(args, sc, res)
    if args.json:
        print(json.dumps(res.as_dict()))
    else:
        m = res.measures
        what = f" ({res.collided_with})" if res.collided_with else ""
        print(
            f"{sc.name}: {res.controller} {res.status.value}{what} in {m.time_s:.1f} s, "
            f"{m.length_m:.1f} m, clearance {m.min_clearance_m:.2f} m, {m.replans} replans, "
            f"radius {res.robot_radius:g} m, "
            f"step {m.step_ms_mean:.2f} ms mean, {m.step_ms_p99:.2f} ms p99"
        )
    return 0 if res else 1


def _replace(cls: Any, current: Any, values: dict[str, Any], table: str) -> Any:
    from dataclasses import fields, replace

    names = [f.name for f in fields(cls)]
    for key in values:
        if key not in names:
            raise ParameterError(f"--set {table}.{key}: unknown (known: {', '.join(names)})")
    fixed = {
        k: float(v)
        if isinstance(getattr(current, k), float) and isinstance(v, int) and not isinstance(v, bool)
        else v
        for k, v in values.items()
    }
    return replace(current, **fixed)


def _outputs(args: argparse.Namespace, sc: Any, res: DriveResult) -> None:
    """Every output, or none: the files wait for the bag (written last, in one rename)."""
    from ..io.files import naming, outputs_together
    from ..online.drive import belief_geometry

    with outputs_together():
        if args.out:
            _write_csv(args.out, res)
        if args.plot:
            from ..plots.online import drive_figure

            drive_figure(sc, res, args.plot)
        if args.animate:
            from ..plots.online import drive_animation

            with naming(args.animate):
                drive_animation(sc, res, args.animate)
        if args.bag:
            from ..online.bag import write_bag

            resolution, origin = belief_geometry(sc)
            with naming(args.bag):
                write_bag(res, args.bag, resolution=resolution, origin=origin)
