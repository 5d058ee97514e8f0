"""The problem a command works on: a scenario or a map, then --config, then --set.

Nothing the user typed is ignored: ``--start``/``--goal`` with ``--scenario`` replace the
scenario's points (checked like its own), the map options (``--resolution``, ``--origin``,
``--unknown``) are refused with ``--scenario``, every value of ``--config`` and ``--set`` is
checked at once (naming the file or ``--set``), and a parameter the method does not use draws
a warning that names it.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Any, TypeVar

from ..errors import IapfError, IapfWarning, ParameterError, ScenarioError
from ..field.config import IAPFConfig, Robot, parse_value
from ..planners import PLANNERS, plan
from ..result import PlanResult
from ..scenarios import Scenario
from ..status import Status

T = TypeVar("T")

MAP_OPTIONS = ("resolution", "origin", "unknown")


def progress_bar(items: Iterable[T], total: int, what: str) -> Iterable[T]:
    """A progress bar on stderr when it is a terminal; the items unchanged otherwise.

    Examples
    --------
    >>> items = [1, 2, 3]
    >>> progress_bar(items, 3, "demo") is items  # stderr is not a terminal here
    True
    """
    if not sys.stderr.isatty():
        return items
    from tqdm import tqdm

    return tqdm(items, total=total, desc=what, unit="", leave=False)


def one_line(message: BaseException | str) -> str:
    r"""The message on one line: a line break or a control character (in a file name, say) is
    shown escaped, ``\n`` or ``\x1e``, as Python writes it in a string.

    Examples
    --------
    >>> print(one_line("a\nb.toml: x\x1ey"))
    a b.toml: x\x1ey
    """
    text = " ".join(str(message).split("\n"))
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in text)


def warn(message: str) -> None:
    r"""One line on stderr that does not stop the command.

    Examples
    --------
    >>> import contextlib, io
    >>> err = io.StringIO()
    >>> with contextlib.redirect_stderr(err):
    ...     warn("parameter 'n' is not used by apf")
    >>> err.getvalue()
    "iapf: warning: parameter 'n' is not used by apf\n"
    """
    print(f"iapf: warning: {one_line(message)}", file=sys.stderr)


@contextmanager
def warnings_as_lines() -> Iterator[None]:
    """Within the block, each :class:`~iapf.errors.IapfWarning` (keys of a map file that are
    ignored, say) is one ``iapf: warning:`` line, each distinct one once."""
    shown: set[str] = set()
    original = warnings.showwarning

    def show(message: Warning | str, category: type[Warning], *args: Any, **kw: Any) -> None:
        if not issubclass(category, IapfWarning):
            original(message, category, *args, **kw)
        elif str(message) not in shown:
            shown.add(str(message))
            warn(str(message))

    with warnings.catch_warnings():
        warnings.simplefilter("always", IapfWarning)  # once a message: counted here
        warnings.showwarning = show
        yield


def parse_xy(name: str, text: str | None, need: str = "with --map") -> tuple[float, float]:
    """The point ``X,Y`` that option ``--name`` gave; an error names the option.

    Examples
    --------
    >>> parse_xy("start", "-1.5,3")
    (-1.5, 3.0)
    >>> parse_xy("start", "1,2,3")
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: --start must be X,Y in metres, got '1,2,3'
    """
    from ..experiments.suites import parse_real

    if text is None:
        raise ParameterError(f"--{name} X,Y is required {need}")
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ParameterError("two numbers")
        x, y = (parse_real(v, f"--{name}") for v in parts)
    except ParameterError as exc:
        finite = "finite" in str(exc)
        raise ParameterError(
            f"--{name} must be {'finite' if finite else 'X,Y in metres'}, got {text[:60]!r}"
        ) from None
    return x, y


def _check_table(where: str, value: Any, name: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        kind = "an array of tables" if isinstance(value, list) and value else type(value).__name__
        raise ScenarioError(f"{where}: {name} must be a table [{name}], got {kind}")
    return dict(value)


def _read_config(path: str) -> tuple[dict[str, Any], dict[str, Any]]:
    """``[planner]`` and ``[robot]`` of a config file, every key and value checked now."""
    from ..io.reading import load_toml

    data = load_toml(path, "config TOML", ScenarioError)
    unknown = set(data) - {"planner", "robot"}
    if unknown:
        raise ScenarioError(
            f"{path}: unknown table(s) {sorted(unknown)}; expected [planner], [robot]"
        )
    planner = _check_table(path, data.get("planner", {}), "planner")
    robot = _check_table(path, data.get("robot", {}), "robot")
    _validate(planner, robot, path)
    return planner, robot


def _validate(planner: dict[str, Any], robot: dict[str, Any], where: str) -> None:
    """Check overrides against every method's parameters (a value one method ignores must
    still be a valid value), naming ``where`` they came from."""
    for table, check in (("planner", IAPFConfig), ("robot", Robot)):
        values = planner if table == "planner" else robot
        try:
            check().with_overrides(values)
        except ParameterError as exc:
            raise ParameterError(f"{where}: [{table}] {exc}") from None


def finite_number(text: str) -> float:
    """An argparse type: a plain finite decimal number (not ``1_0``, ``nan`` or ``inf``).

    Examples
    --------
    >>> finite_number("-1.5e2")
    -150.0
    >>> finite_number("1_0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected a finite number, got '1_0'
    """
    from ..experiments.suites import parse_real

    try:
        return parse_real(text, "")
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text[:40]!r}") from None


def parse_set(items: list[str]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``--set`` items as planner and robot overrides; values are TOML (4, 0.2, "jps").

    Examples
    --------
    >>> parse_set(["eta=4", "robot.step=0.2", 'global_planner="jps"'])
    ({'eta': 4, 'global_planner': 'jps'}, {'step': 0.2})
    """
    planner: dict[str, Any] = {}
    robot: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ParameterError(f"--set needs KEY=VALUE, got {item[:60]!r}")
        value = parse_value(text)
        table, dot, name = key.rpartition(".")
        if dot and table not in ("planner", "robot"):
            raise ParameterError(f"--set {key[:60]}: the table must be planner or robot")
        (robot if table == "robot" else planner)[name] = value
    return planner, robot


def _map_scenario(args: argparse.Namespace) -> Scenario:
    from ..io.maps import read_any_map
    from ..world.gridworld import GridWorld

    origin = parse_xy("origin", args.origin) if args.origin else None
    if args.resolution is not None and not args.resolution > 0:
        raise ParameterError(f"--resolution must be > 0, got {args.resolution}")
    grid = read_any_map(
        args.map, resolution=args.resolution, origin=origin, unknown=args.unknown or "occupied"
    )
    return Scenario(
        Path(args.map).stem,
        GridWorld(grid),
        parse_xy("start", args.start),
        parse_xy("goal", args.goal),
    )


def _named_scenario(args: argparse.Namespace) -> Scenario:
    from .. import load_scenario

    if not args.scenario.strip():
        raise ParameterError("--scenario needs a TOML file or a built-in name, got ''")
    for option in MAP_OPTIONS:
        if getattr(args, option, None) is not None:
            raise ParameterError(
                f"--{option} applies to --map only; the scenario {args.scenario} has its own map"
            )
    sc = load_scenario(args.scenario)
    if args.start is None and args.goal is None:
        return sc
    start = parse_xy("start", args.start) if args.start is not None else sc.start
    goal = parse_xy("goal", args.goal) if args.goal is not None else sc.goal
    try:  # checked as the scenario's own points are: on the map, apart
        return replace(sc, start=start, goal=goal)
    except ScenarioError as exc:
        raise ScenarioError(f"--start/--goal on {args.scenario}: {exc}") from None


def command_scenario(args: argparse.Namespace) -> Scenario:
    """The problem of a command, with ``args.user_keys`` set: the parameters the user gave.

    Examples
    --------
    >>> from iapf.cli.parser import build_parser
    >>> args = build_parser().parse_args(["plan", "--scenario", "gnron", "--set", "eta=4"])
    >>> sc = command_scenario(args)
    >>> sc.name, sc.planner["eta"], args.user_keys
    ('gnron', 4, [('eta', '--set')])
    """
    sc = _named_scenario(args) if args.scenario is not None else _map_scenario(args)
    planner: dict[str, Any] = dict(sc.planner)
    robot = sc.robot
    given: list[tuple[str, str]] = []  # (parameter, where), for the unused-parameter warning
    if args.config:
        extra_planner, extra_robot = _read_config(args.config)
        planner.update(extra_planner)
        robot = robot.with_overrides(extra_robot, where=args.config)
        given += [(k, args.config) for k in extra_planner]
        given += [(f"robot.{k}", args.config) for k in extra_robot]
    set_planner, set_robot = parse_set(args.set)
    _validate(set_planner, set_robot, "--set")
    planner.update(set_planner)
    robot = robot.with_overrides(set_robot, where="--set")
    given += [(k, "--set") for k in set_planner] + [(f"robot.{k}", "--set") for k in set_robot]
    if args.robot_radius is not None:
        try:
            robot = robot.with_overrides({"radius": args.robot_radius}, where="--robot-radius")
        except ParameterError as exc:
            raise ParameterError(f"--robot-radius: {exc}") from None
    args.user_keys = given
    try:  # the scenario's own values and the overrides together
        IAPFConfig().with_overrides(planner)
    except IapfError as exc:
        raise ParameterError(f"{sc.name}: {exc}") from None
    return replace(sc, robot=robot, planner=planner)


def warn_unused(args: argparse.Namespace, method: str) -> None:
    """Warn about each parameter the user gave that ``method`` does not use.

    A warning, not an error: one config file or ``--set`` list serves every method (a script
    runs ``--method apf`` and ``--method iapf`` with the same options), and the value was
    checked already.
    """
    unused = []
    for key, where in getattr(args, "user_keys", []):
        name = key.removeprefix("robot.")
        planner = PLANNERS[method]
        used = name in planner.robot_parameters if key.startswith("robot.") else planner.uses(key)
        if not used:
            unused.append(f"{key} ({where})")
    if unused:
        warn(
            f"--method {method} does not use {', '.join(dict.fromkeys(unused))}; "
            "it has no effect on this run"
        )


def checked_plan(sc: Scenario, method: str, args: argparse.Namespace | None = None) -> PlanResult:
    """``plan``, with an invalid start or goal reported as bad input (exit 2), naming the
    scenario file of ``args`` when the point is the file's (not ``--start``/``--goal``).

    Examples
    --------
    >>> from iapf import builtin
    >>> checked_plan(builtin("gnron"), "astar").status.value
    'reached'
    """
    res = plan(sc, method)
    if res.status in (Status.INVALID_START, Status.INVALID_GOAL):
        what = "start" if res.status is Status.INVALID_START else "goal"
        p = sc.start if what == "start" else sc.goal
        name = getattr(args, "scenario", None)
        given = getattr(args, what, None) is not None
        where = f"{name}: " if name and not given and Path(name).is_file() else ""
        raise ScenarioError(
            f"{where}{what} ({p[0]}, {p[1]}) lies inside an obstacle or within the robot radius "
            f"{sc.robot.radius} of one"
        )
    return res
