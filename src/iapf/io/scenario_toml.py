"""Scenario files (docs/guide/maps.md, "Scenario files"): one TOML file, one planning problem."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from .. import limits
from ..checks import as_path
from ..errors import IapfError, MapError, ScenarioError, did_you_mean
from ..field.config import APFConfig, IAPFConfig, Robot
from ..scenario import Scenario
from ..world.gridworld import GridWorld
from ..world.protocol import World
from ..world.shapes import BUCKET, ShapeWorld, index_entries
from .movingai import read_map
from .reading import load_toml

__all__ = ["read_scenario", "scenario_from_dict", "scenario_to_toml"]

_SECTIONS: dict[str, tuple[str, ...]] = {
    "": ("name", "description", "world", "task", "robot", "planner"),
    "world": ("size", "rectangles", "polygons", "map", "resolution"),
    "task": ("start", "goal"),
    "robot": Robot.field_names(),
    "planner": tuple(dict.fromkeys(IAPFConfig.field_names() + APFConfig.field_names())),
}


def _check_keys(where: str, table: dict[str, Any], section: str) -> None:
    allowed = _SECTIONS[section]
    for key in table:
        if key not in allowed:
            name = f"[{section}] " if section else ""
            raise ScenarioError(f"{where}: unknown key {name}{key!r}{did_you_mean(key, allowed)}")


def _table(where: str, data: dict[str, Any], key: str, required: bool) -> dict[str, Any]:
    value = data.get(key)
    if value is None:
        if required:
            raise ScenarioError(f"{where}: missing the [{key}] table")
        return {}
    if not isinstance(value, dict):
        raise ScenarioError(f"{where}: {key} must be a table, got {type(value).__name__}")
    return value


def _finite(value: Any) -> bool:
    return not isinstance(value, bool) and isinstance(value, int | float) and math.isfinite(value)


def _positive_number(value: Any) -> bool:
    return _finite(value) and value > 0


def _box(shape: Any) -> tuple[float, float, float, float] | None:
    """The bounding box of a rectangle or polygon as written, or None if it is malformed."""
    if not isinstance(shape, list) or not shape:
        return None
    if len(shape) == 4 and all(_finite(v) for v in shape):
        return (shape[0], shape[1], shape[2], shape[3])
    if all(isinstance(p, list) and len(p) == 2 and all(_finite(v) for v in p) for p in shape):
        xs, ys = [p[0] for p in shape], [p[1] for p in shape]
        return (min(xs), min(ys), max(xs), max(ys))
    return None


def _check_index_size(where: str, table: dict[str, Any]) -> None:
    """Refuse a shape world whose obstacle index would exhaust memory, before building it.

    The index has a bucket per ``BUCKET`` metres of the floor (plus a margin) and an entry per
    bucket each obstacle's bounding box covers; malformed shapes are left to ShapeWorld.
    """
    size = table["size"]
    if not (isinstance(size, list) and len(size) == 2 and all(_positive_number(v) for v in size)):
        return  # ShapeWorld says what is wrong with it
    w, h = float(size[0]), float(size[1])
    if max(w, h) > limits.MAX_WORLD_SIDE:
        raise ScenarioError(
            f"{where}: [world] size must be at most {limits.MAX_WORLD_SIDE:g} m a side, "
            f"got [{w:g}, {h:g}] (iapf.limits.MAX_WORLD_SIDE)"
        )
    cols, rows = math.ceil(w / BUCKET) + 2, math.ceil(h / BUCKET) + 2
    try:
        limits.check_cells(rows - 2, cols - 2, f"{where}: [world] size")
    except MapError as exc:
        raise ScenarioError(str(exc)) from None
    boxes = []
    for key in ("rectangles", "polygons"):
        shapes = table.get(key, [])
        for shape in shapes if isinstance(shapes, list) else []:
            box = _box(shape)
            if box is not None:
                boxes.append(box)
    entries = index_entries(w, h, np.array(boxes, dtype=np.float64).reshape(-1, 4))
    if entries > limits.MAX_SHAPE_INDEX:
        raise ScenarioError(
            f"{where}: [world] a floor of {w:g} x {h:g} m with these obstacles needs an index of "
            f"{entries:.0f} buckets, over the limit of {limits.MAX_SHAPE_INDEX} "
            "(iapf.limits.MAX_SHAPE_INDEX)"
        )


def _world(where: str, table: dict[str, Any], base: Path) -> World:
    if "map" in table:
        if "rectangles" in table or "polygons" in table:
            raise ScenarioError(f"{where}: [world] takes either map or shapes, not both")
        path = base / str(table["map"])
        if path.suffix != ".map":
            raise ScenarioError(
                f"{where}: unsupported map format {path.suffix!r} for {path.name} (supported: .map)"
            )
        res = table.get("resolution", 1.0)
        if not _positive_number(res):
            raise ScenarioError(
                f"{where}: [world] resolution must be a finite number > 0, got {res!r}"
            )
        return GridWorld(read_map(path, resolution=float(res)))
    if "size" not in table:
        raise ScenarioError(f"{where}: [world] needs size = [width, height] (or a map)")
    _check_index_size(where, table)
    for key in ("rectangles", "polygons"):
        if not isinstance(table.get(key, []), list):
            raise ScenarioError(
                f"{where}: [world] {key} must be a list, got {type(table[key]).__name__}"
            )
    return ShapeWorld(
        size=tuple(table["size"]) if isinstance(table["size"], list) else table["size"],
        rectangles=tuple(
            tuple(r) if isinstance(r, list) else r for r in table.get("rectangles", [])
        ),
        polygons=tuple(table.get("polygons", [])),
    )


def scenario_from_dict(
    data: dict[str, Any], *, where: str = "<scenario>", base: Path | None = None
) -> Scenario:
    """Build a :class:`Scenario` from the parsed TOML tables; ``where`` prefixes errors.

    Examples
    --------
    >>> data = {"world": {"size": [10.0, 5.0]}, "task": {"start": [1, 1], "goal": [9, 4]},
    ...         "planner": {"eta": 4.0}}
    >>> sc = scenario_from_dict(data, where="room.toml")
    >>> sc.world.size, sc.goal, dict(sc.planner)
    ((10.0, 5.0), (9.0, 4.0), {'eta': 4.0})
    >>> scenario_from_dict({**data, "planner": {"etta": 4}}, where="room.toml")
    Traceback (most recent call last):
    ...
    iapf.errors.ScenarioError: room.toml: unknown key [planner] 'etta' (did you mean 'eta'?)
    """
    _check_keys(where, data, "")
    world_t = _table(where, data, "world", True)
    task_t = _table(where, data, "task", True)
    robot_t = _table(where, data, "robot", False)
    planner_t = _table(where, data, "planner", False)
    for section, table in (
        ("world", world_t),
        ("task", task_t),
        ("robot", robot_t),
        ("planner", planner_t),
    ):
        _check_keys(where, table, section)
    for key in ("start", "goal"):
        if key not in task_t:
            raise ScenarioError(f"{where}: [task] lacks {key} = [x, y]")
    try:
        world = _world(where, world_t, base or Path("."))
        robot = Robot().with_overrides(robot_t)
        IAPFConfig().with_overrides(planner_t)  # validates every value now, naming the key
        return Scenario(
            name=str(data.get("name", "scenario")),
            world=world,
            start=task_t["start"],
            goal=task_t["goal"],
            robot=robot,
            planner=planner_t,
            description=str(data.get("description", "")),
        )
    except IapfError as exc:
        if str(exc).startswith(where):
            raise
        raise type(exc)(f"{where}: {exc}") from None


def read_scenario(path: str | Path) -> Scenario:
    """Read a scenario TOML file; a map it names is relative to the file.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "s.toml")
    >>> text = '[world]\\nsize = [10, 5]\\n[task]\\nstart = [1, 1]\\ngoal = [9, 4]\\n'
    >>> _ = open(f, "w").write(text)
    >>> read_scenario(f).goal
    (9.0, 4.0)
    """
    path = as_path("path", path)
    data = load_toml(path, "scenario TOML", ScenarioError)
    return scenario_from_dict(data, where=str(path), base=path.parent)


def _fmt(v: float) -> str:
    return repr(float(v))


def scenario_to_toml(sc: Scenario) -> str:
    """TOML text of a shape-world scenario (round-trips through :func:`read_scenario`).

    Examples
    --------
    >>> from iapf.scenarios.builtin import builtin
    >>> text = scenario_to_toml(builtin("u-trap"))
    >>> print(text.splitlines()[0])
    name = "u-trap"
    >>> import tomllib
    >>> scenario_from_dict(tomllib.loads(text)).goal
    (17.0, 10.0)
    """
    if not isinstance(sc.world, ShapeWorld):
        raise ScenarioError("only shape-world scenarios can be written as TOML")
    w = sc.world
    lines = [f"name = {sc.name!r}".replace("'", '"')]
    if sc.description:
        lines.append(f'description = "{sc.description}"')
    lines += ["", "[world]", f"size = [{_fmt(w.size[0])}, {_fmt(w.size[1])}]"]
    rects = ", ".join("[" + ", ".join(_fmt(v) for v in r) + "]" for r in w.rectangles)
    lines.append(f"rectangles = [{rects}]")
    if w.polygons:
        polys = ", ".join(
            "[" + ", ".join(f"[{_fmt(x)}, {_fmt(y)}]" for x, y in np.asarray(p)) + "]"
            for p in w.polygons
        )
        lines.append(f"polygons = [{polys}]")
    lines += [
        "",
        "[task]",
        f"start = [{_fmt(sc.start[0])}, {_fmt(sc.start[1])}]",
        f"goal = [{_fmt(sc.goal[0])}, {_fmt(sc.goal[1])}]",
        "",
        "[robot]",
        f"radius = {_fmt(sc.robot.radius)}",
        f"step = {_fmt(sc.robot.step)}",
    ]
    if sc.planner:
        lines += ["", "[planner]"]
        for k, v in sc.planner.items():
            lines.append(
                f"{k} = {v!r}".replace("'", '"')
                if not isinstance(v, bool)
                else f"{k} = {str(v).lower()}"
            )
    return "\n".join(lines) + "\n"
