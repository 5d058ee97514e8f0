"""The ``iapf`` argument parser: the commands, their options and their examples."""

from __future__ import annotations

import argparse
import re
from typing import Any

from .. import __version__
from ..online.controllers import CONTROLLERS, default_controllers
from ..planners import PLANNERS, default_methods
from ..scenarios import builtin_names
from ..search.registry import SEARCHES
from .drive import EXAMPLES as DRIVE_EXAMPLES
from .drive import add_drive_parser
from .problem import finite_number

EXIT_BAD_INPUT = 2


_EXAMPLES = {
    "iapf": [
        "iapf plan --scenario u-trap --plot u-trap.png",
        "iapf drive --scenario lab-crowd --controller dwa",
        "iapf bench run builtin --methods apf,iapf --out results",
    ],
    "demo": ["iapf demo"],
    "plan": [
        "iapf plan --scenario u-trap",
        "iapf plan --scenario my_room.toml --method apf --json",
        "iapf plan --map floor.yaml --start 1.5,2.0 --goal 8.0,6.5 --robot-radius 0.25",
        "iapf plan --map arena2.map --start 99.5,49.5 --goal 180.5,58.5 --out path.csv",
        "iapf plan --scenario indoor --set eta=4 --set robot.step=0.2 --set max_iterations=200 "
        "--plot indoor.png",
    ],
    "scen": [
        "iapf scen arena2.map arena2.map.scen",
        "iapf scen 8room_000.map 8room_000.map.scen --limit 100 --heuristic octile --json",
    ],
    "show": [
        "iapf show --scenario indoor",
        "iapf show --map floor.yaml --start 1.5,2.0 --goal 8.0,6.5 --out floor.png",
    ],
    "field": [
        "iapf field --scenario gnron --out gnron_field.png",
        "iapf field --scenario u-trap --set rho0=2 --target 12,15",
    ],
    "animate": [
        "iapf animate --scenario u-trap --out u.gif",
        "iapf animate --scenario indoor --method apf --out classic.mp4 --fps 20",
    ],
    "bench run": [
        "iapf bench run builtin --methods apf,iapf",
        "iapf bench run floors:seeds=0-9 --grid eta=4,16 rho0=1,2 --out results",
        "iapf bench run 8room_000.map.scen --limit 20 --workers 2 --out rooms",
        "iapf bench run builtin --seeds 0-4 --perturb 0.5 --scheduler tcp://10.0.0.5:8786",
        "iapf bench run barn:../data/barn --drive --methods iapf,apf,dwa,rpp --out barn",
        "iapf bench run dynabarn:worlds=5,delay=10 --drive --methods rpp --out dynabarn",
        "iapf bench run floors:seeds=0-1,people=5 --drive --methods dwa --grid robot.v_max=0.8,1",
        "iapf bench run crowdnav:circle:people=5,seeds=1000-1001,visible=no --drive "
        "--methods iapf,dwa --out crowd",
    ],
    "bench summarize": [
        "iapf bench summarize results",
        "iapf bench summarize results/records.csv --by-suite --no-report --json",
    ],
    "generate": [
        "iapf generate --out floors --seeds 0-99 --pairs 2",
        "iapf generate --out rosfloors --seeds 0-9 --format ros --robot-radius 0.3",
    ],
    "drive": DRIVE_EXAMPLES,
    "compile": ["iapf compile", "iapf compile --json"],
    "export": [
        "iapf export --scenario indoor --out indoor.yaml",
        "iapf export --scenario my_room.toml --resolution 0.05 --out room.yaml --image png",
    ],
}


def _bench_parser(sub: Any) -> None:
    b = _command(sub, "bench", "experiments: suites x methods x parameter grids x seeds")
    steps = b.add_subparsers(dest="bench_command", required=True, parser_class=_Parser)
    shown: dict[str, Any] = {"formatter_class": argparse.RawDescriptionHelpFormatter}
    r = steps.add_parser(
        "run",
        epilog=_epilog("bench run"),
        help="run a suite (resumes what --out already holds)",
        description="Run every episode of the design that --out has no record "
        "of; records are appended to records.csv and records.parquet/.",
        **shown,
    )
    r.add_argument(
        "suites",
        nargs="*",
        metavar="SUITE",
        help="builtin[:NAMES], online[:NAMES], floors:seeds=A-B[,pairs=P,radius=R,size=WxH,"
        "furniture=F,people=N], crowdnav:circle|square[:people=N,seeds=A-B,visible=yes|no,"
        "robot=holonomic|unicycle,laser=270|360] (online only), barn[:DIR], "
        "dynabarn[:worlds=A-B,delay=S], a MovingAI "
        ".map.scen, a scenario .toml or a folder of them (with pairs.csv for maps; with "
        "barn.csv: BARN worlds)",
    )
    r.add_argument(
        "--drive",
        action="store_true",
        help="online episodes: drive each problem closed loop with the controllers of "
        "--methods (BARN worlds under BARN's protocol)",
    )
    r.add_argument(
        "--methods",
        help=f"planning: of {','.join(PLANNERS)} ({','.join(default_methods())}); with "
        f"--drive: controllers, of {','.join(CONTROLLERS)} ({','.join(default_controllers())})",
    )
    r.add_argument(
        "--grid",
        nargs="+",
        action="extend",
        default=[],
        metavar="KEY=V1,V2",
        help="parameter values to cross: eta=4,8,16 rho0=1,2 robot.radius=0.2,0.3; with "
        "--drive: controller parameters, robot.KEY, laser.KEY, planning.KEY, "
        "drive.perception=laser,oracle; repeatable "
        "(the keys add up; a key given twice is an error)",
    )
    r.add_argument(
        "--robot",
        help="with --drive: a named robot with its laser for every problem (jackal), or disc "
        "(each problem's own disc robot); BARN worlds default to jackal (the grid key "
        "robot.preset)",
    )
    r.add_argument(
        "--seeds",
        default="0",
        help="seeds of the start/goal perturbation; with --drive: of the laser's noise and "
        "the people (0)",
    )
    r.add_argument(
        "--perturb",
        type=finite_number,
        default=0.0,
        help="move start and goal up to this many metres, per seed (default 0)",
    )
    r.add_argument("--limit", type=_natural, help="at most N problems from each suite")
    r.add_argument("--out", default="iapf-results", help="results folder (iapf-results)")
    r.add_argument(
        "--retry-errors",
        action="store_true",
        help="run again the episodes recorded with status error (after a fix)",
    )
    r.add_argument(
        "--workers",
        type=_natural,
        default=None,
        help="local worker processes (default: one per core; 0: in this process)",
    )
    r.add_argument("--scheduler", help="address of a Dask scheduler, tcp://HOST:PORT")
    r.add_argument(
        "--chunk",
        type=_natural,
        help="episodes per task (default: about 8 tasks per worker, 1 to 32 each)",
    )
    r.add_argument(
        "--progress",
        choices=("auto", "on", "off"),
        default="auto",
        help="progress bar with ETA on stderr (auto: when it is a terminal)",
    )
    r.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    s = steps.add_parser(
        "summarize",
        epilog=_epilog("bench summarize"),
        help="summarise records: rates and means with 95%% CIs",
        description="Print, per method and parameter set, the success and "
        "collision rates, length ratio, smoothness, jitter and time with 95% "
        "intervals; write figures and a self-contained HTML report.",
        **shown,
    )
    s.add_argument("results", help="a results folder, records.csv or a .parquet file")
    s.add_argument("--out", help="folder for the report (default RESULTS/summary)")
    s.add_argument("--by-suite", action="store_true", help="one row per suite as well")
    s.add_argument(
        "--baseline",
        help="the group the others are paired with, as its label is "
        "printed: 'Classic APF', 'IAPF eta=4' (default: the first)",
    )
    s.add_argument("--no-report", action="store_true", help="print the table only")
    s.add_argument(
        "--gallery",
        type=int,
        default=3,
        metavar="N",
        help="online records: replay the N worst episodes of each controller and draw their "
        "first and last frames (default 3; 0: none)",
    )
    s.add_argument("--json", action="store_true", help="print one JSON object on stdout")


NEGATIVE_NUMBER = re.compile(r"^-(?:[0-9]|\.[0-9]|inf|nan)", re.IGNORECASE)
"""What looks like a negative number (-1.5,3 or -2,-1 or -.5 or -1e-3, and -inf or -nan so
that the checks can name them): a value, never an option."""


LISTS = ("methods", "seeds", "suites")  # options whose one value is a comma-separated list


class _StoreOnce(argparse._StoreAction):
    """An option of one value that refuses to be given twice (argparse would keep the last
    silently: ``--seeds 0-1 --seeds 5`` ran seed 5 only). Lists take commas (``--seeds
    0-1,5``, ``--methods iapf,apf``); ``--grid`` and ``--set`` add up instead."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        given = namespace.__dict__.setdefault("_given_once", {})
        if option_string is not None and self.dest in given:
            raise argparse.ArgumentError(
                self,
                f"given twice ({given[self.dest]!r}, then {values!r}): give it once"
                + (
                    f" (a list takes commas: {given[self.dest]},{values})"
                    if self.dest in LISTS
                    else ""
                ),
            )
        given[self.dest] = values
        super().__call__(parser, namespace, values, option_string)


class _Parser(argparse.ArgumentParser):
    """The parser of ``iapf`` and of each of its commands (``parser_class`` of the
    subcommands): bad input exits 2 with one line, and negative numbers are values.

    Why the one private attribute of argparse here: argparse takes an argument for a value
    only when it matches its ``_negative_number_matcher``, by default just -1 and -1.5, so
    ``--start -1.5,3`` (a ROS origin, a point) would fail as an unknown option, and argparse
    has no public way to widen that test. The documented alternative, ``--start=-1.5,3``,
    works too, but rewriting the arguments that way cannot reach the further values of a
    ``nargs="+"`` option (``--grid eta=4 -1.5,3``). The attribute is set here and nowhere
    else; the tests of negative values (``tests/cli/test_hostile.py``) fail if argparse drops
    it.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_NUMBER
        self.register("action", None, _StoreOnce)
        self.register("action", "store", _StoreOnce)

    def parse_args(self, *args: Any, **kwargs: Any) -> Any:
        out = super().parse_args(*args, **kwargs)
        out.__dict__.pop("_given_once", None)
        return out

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _natural(text: str) -> int:
    """An argparse type: a plain decimal integer of at most 18 digits (its range is checked
    by the command, which names it: ``--workers must be >= 0, got -1``)."""
    if not re.fullmatch(r"-?[0-9]{1,18}", text.strip()):
        raise argparse.ArgumentTypeError(f"expected an integer, got {text[:40]!r}")
    return int(text)


def _epilog(*names: str) -> str:
    return "examples:\n" + "\n".join(f"  {e}" for n in names for e in _EXAMPLES[n])


def _command(sub: Any, name: str, text: str) -> argparse.ArgumentParser:
    epilog = _epilog(*(n for n in _EXAMPLES if n == name or n.startswith(f"{name} ")))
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
    cmd.add_argument(
        "--start", help="X,Y in metres (with --map; with --scenario: instead of its own)"
    )
    cmd.add_argument(
        "--goal", help="X,Y in metres (with --map; with --scenario: instead of its own)"
    )
    cmd.add_argument(
        "--resolution", type=finite_number, help="metres per cell (.map: 1, images: needed)"
    )
    cmd.add_argument("--origin", help="X,Y of an image map's lower-left corner (default 0,0)")
    cmd.add_argument(
        "--unknown",
        choices=("occupied", "free"),
        default=None,
        help="what unknown cells of a ROS map are (default occupied)",
    )
    cmd.add_argument("--robot-radius", type=finite_number, help="robot radius, metres")
    cmd.add_argument("--config", help="TOML file with [planner] and [robot] tables")
    cmd.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a parameter (eta=4, robot.step=0.2); repeatable",
    )


def build_parser() -> argparse.ArgumentParser:
    """The parser of the ``iapf`` command line, every command and option on it.

    Examples
    --------
    >>> args = build_parser().parse_args(["plan", "--map", "m.yaml", "--start", "-1.5,3"])
    >>> args.command, args.start, args.method
    ('plan', '-1.5,3', 'iapf')
    """
    p = _Parser(
        prog="iapf",
        description="Improved Artificial Potential Field path planning.",
        epilog=_epilog("iapf"),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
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
    q.add_argument("--plot", help="write a figure of the run: FIG.png, .pdf, .svg, .jpg, ...")

    s = _command(sub, "scen", "A* (or JPS) on a MovingAI scenario file")
    s.add_argument("map", help="MovingAI .map file")
    s.add_argument("scen", help="MovingAI .scen file")
    s.add_argument("--limit", type=_natural, default=None, help="only the first N problems")
    s.add_argument("--heuristic", default="euclidean", choices=("euclidean", "octile"))
    s.add_argument("--search", default="astar", choices=tuple(SEARCHES))

    w = _command(sub, "show", "the map, the obstacles inflated by the robot, start and goal")
    _problem_arguments(w)
    w.add_argument("--out", default="show.png", help="figure file (default show.png)")

    f = _command(sub, "field", "the potential and the force field, classic beside improved")
    _problem_arguments(f)
    f.add_argument("--target", help="X,Y the improved field attracts to (default the goal)")
    f.add_argument("--out", default="field.png", help="figure file (default field.png)")

    a = _command(sub, "animate", "an animation of a run: the robot, its target, its force")
    _problem_arguments(a)
    forces = tuple(n for n, m in PLANNERS.items() if not m.grid_path)  # a force to draw
    a.add_argument("--method", default="iapf", choices=forces)
    a.add_argument("--fps", type=_natural, default=15, help="frames per second, 1-100 (15)")
    a.add_argument("--out", default="run.gif", help="run.gif, or run.mp4 with ffmpeg")

    _bench_parser(sub)
    g = _command(sub, "generate", "write seeded random indoor floors as scenario files or ROS maps")
    g.add_argument("--out", required=True, help="folder to write the floors into")
    g.add_argument("--seeds", required=True, help="floor seeds: 0-99, 1,5,9 or 0-4,10")
    g.add_argument("--pairs", type=_natural, default=1, help="start/goal pairs per floor (1)")
    g.add_argument(
        "--robot-radius",
        type=finite_number,
        default=0.25,
        help="pairs are reachable for this radius, metres (default 0.25)",
    )
    g.add_argument("--size", default="20x20", help="WIDTHxHEIGHT of a floor, metres (20x20)")
    g.add_argument("--furniture", type=_natural, default=3, help="most pieces per room (3)")
    g.add_argument(
        "--format",
        choices=("toml", "ros"),
        default="toml",
        help="scenario TOML files, or ROS maps with pairs.csv (default toml)",
    )
    g.add_argument(
        "--resolution",
        type=finite_number,
        default=None,
        help="metres per cell of the ROS maps (--format ros; default 0.05)",
    )
    g.add_argument(
        "--force", action="store_true", help="replace floor files that the folder holds already"
    )

    _command(sub, "compile", "compile every kernel now (a fresh install does it on first use)")

    x = _command(sub, "export", "write a scenario's map as a ROS map_server map (YAML + image)")
    x.add_argument("--scenario", required=True, help="TOML file or built-in name")
    x.add_argument("--resolution", type=finite_number, default=0.05, help="metres per cell (0.05)")
    x.add_argument("--image", choices=("pgm", "png"), default="pgm", help="image format")
    x.add_argument("--out", required=True, help="the YAML file to write (MAP.yaml)")
    x.add_argument(
        "--force",
        action="store_true",
        help="replace an image beside the YAML that another map (not this one) uses",
    )
    add_drive_parser(sub, _command)
    return p
