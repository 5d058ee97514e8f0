"""The problem a command works on: a scenario or a map, then --config, then --set."""

from __future__ import annotations

import argparse
import math
import sys
import tomllib
from collections.abc import Iterable
from dataclasses import replace
from pathlib import Path
from typing import Any, TypeVar

from ..config import parse_value
from ..errors import ParameterError, ScenarioError
from ..planners import plan
from ..result import PlanResult
from ..scenarios import Scenario

T = TypeVar("T")


def _progress(items: Iterable[T], total: int, what: str) -> Iterable[T]:
    """A progress bar on stderr when it is a terminal; the items unchanged otherwise."""
    if not sys.stderr.isatty():
        return items
    from tqdm import tqdm

    return tqdm(items, total=total, desc=what, unit="", leave=False)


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
        value = parse_value(text)
        table, dot, name = key.rpartition(".")
        if dot and table not in ("planner", "robot"):
            raise ParameterError(f"--set {key}: the table must be planner or robot")
        (robot if table == "robot" else planner)[name] = value
    return planner, robot


def _map_scenario(args: argparse.Namespace) -> Scenario:
    from ..gridworld import GridWorld
    from ..io.maps import read_any_map

    origin = _xy("origin", args.origin) if args.origin else None
    if args.resolution is not None and not (math.isfinite(args.resolution) and args.resolution > 0):
        raise ParameterError(f"--resolution must be > 0, got {args.resolution}")
    grid = read_any_map(args.map, resolution=args.resolution, origin=origin, unknown=args.unknown)
    return Scenario(
        Path(args.map).stem, GridWorld(grid), _xy("start", args.start), _xy("goal", args.goal)
    )


def _scenario(args: argparse.Namespace) -> Scenario:
    from .. import load_scenario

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
