"""Online scenario files: a scenario TOML (docs/guide/maps.md) with the online tables.

On top of ``[world]``, ``[task]``, ``[robot]`` and ``[planner]``: ``task.start`` may be
``[x, y, yaw]``; ``[robot]`` also takes the online model's keys (``kind``, ``v_max``,
``v_min``, ``omega_max``, ``a_max``, ``alpha_max``; ``radius`` defaults to 0.3 m);
``[online]`` takes ``known`` (``map`` or ``none``), ``time_limit`` (s), ``truth_only``
and ``map_only`` (rectangles only in the truth, or only on the robot's map),
``perception`` (``laser``, or ``oracle``: the true people, for reference only); ``[laser]``
takes the :class:`~iapf.online.laser.Laser` fields; and people come as ``[[pedestrians]]``
tables (the :class:`~iapf.online.pedestrians.Pedestrian` fields; a ``scripted`` one's
``start`` may be left out: its first key frame) or as
``pedestrians = N``, N seeded random social pedestrians. ``robot = "jackal"`` (instead of
a ``[robot]`` table) drives a named robot with its laser (:mod:`iapf.online.presets`);
``[laser]`` keys still change that laser. ``[robot]`` takes ``footprint`` (a polygon
``[[x, y], ...]`` in the robot's frame) and ``footprint_padding`` as Nav2 does.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import fields, replace
from pathlib import Path
from typing import Any

from .core_world import Scenario, ScenarioError, did_you_mean, load_toml, scenario_from_dict
from .laser import Laser
from .pedestrians import PEDESTRIAN_KINDS, Pedestrian, scripted_position
from .presets import preset
from .robot import RobotModel, RobotOverride, robot_with
from .scenarios import OnlineScenario, with_obstacles

__all__ = ["read_online_scenario", "online_from_dict", "offline_from_dict", "read_scenario_file"]

_ROBOT_KEYS = tuple(f.name for f in fields(RobotModel) if f.name != "radius")
_ONLINE_KEYS = ("known", "time_limit", "truth_only", "map_only", "perception")
# the top-level keys of an online scenario file: the offline ones and the online tables
_TABLES = (
    "name",
    "description",
    "world",
    "task",
    "robot",
    "planner",
    "pedestrians",
    "online",
    "laser",
)


def _table(where: str, data: dict[str, Any], key: str) -> dict[str, Any]:
    value = data.pop(key, {})
    if not isinstance(value, dict):
        raise ScenarioError(f"{where}: {key} must be a table, got {type(value).__name__}")
    return value


def _rects(where: str, key: str, value: Any) -> list[tuple[float, float, float, float]]:
    if not isinstance(value, list):
        raise ScenarioError(f"{where}: [online] {key} must be a list of rectangles")
    out = []
    for i, r in enumerate(value):
        ok = (
            isinstance(r, list)
            and len(r) == 4
            and all(
                isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
                for v in r
            )
        )
        if not ok or not (r[2] > r[0] and r[3] > r[1]):
            raise ScenarioError(
                f"{where}: [online] {key}[{i}] must be [xmin, ymin, xmax, ymax] with "
                f"xmax > xmin and ymax > ymin, got {r!r}"
            )
        out.append((float(r[0]), float(r[1]), float(r[2]), float(r[3])))
    return out


def _people(where: str, value: Any) -> tuple[tuple[Pedestrian, ...], int]:
    if isinstance(value, int) and not isinstance(value, bool):
        if value < 0:
            raise ScenarioError(f"{where}: pedestrians must be >= 0, got {value}")
        return (), value
    if not isinstance(value, list) or not all(isinstance(p, dict) for p in value):
        raise ScenarioError(f"{where}: pedestrians must be N or [[pedestrians]] tables")
    allowed = [f.name for f in fields(Pedestrian)]
    people = []
    for i, p in enumerate(value):
        for key in p:
            if key not in allowed:
                raise ScenarioError(
                    f"{where}: [[pedestrians]] {i}: unknown key {key!r}{_hint(key, allowed)}"
                )
        if "kind" not in p:
            raise ScenarioError(
                f"{where}: [[pedestrians]] {i}: needs a kind (one of {', '.join(PEDESTRIAN_KINDS)})"
            )
        w = p.get("waypoints")
        if w is not None and not (
            isinstance(w, list) and all(isinstance(q, list) and len(q) == 2 for q in w)
        ):
            raise ScenarioError(
                f"{where}: [[pedestrians]] {i}: waypoints must be a list of [x, y] points, "
                f"got {w!r}"[:200]
            )
        try:
            args: dict[str, Any] = {
                k: tuple(map(tuple, v)) if k == "waypoints" and isinstance(v, list) else v
                for k, v in p.items()
            }
            if args["kind"] == "scripted" and "start" not in args:  # where its script starts
                args["start"] = _script_start(args)
            people.append(Pedestrian(**args))
        except (TypeError, ValueError) as exc:
            raise ScenarioError(f"{where}: [[pedestrians]] {i}: {exc}") from None
    return tuple(people), 0


def _hint(key: str, allowed: Sequence[str]) -> str:
    """`` (did you mean 'x'?; known: ...)``, or `` (known: ...)`` with no close match."""
    close = did_you_mean(key, allowed).removeprefix(" (").removesuffix(")")
    return (
        f" ({close}; known: {', '.join(allowed)})" if close else f" (known: {', '.join(allowed)})"
    )


def _script_start(args: dict[str, Any]) -> tuple[float, float]:
    """A scripted person's position at t = 0, its ``start`` when the table leaves it out."""
    try:
        return scripted_position(args.get("times", ()), args.get("waypoints", ()), 0.0, 0.0)
    except Exception:  # malformed key frames: the Pedestrian's own checks name the problem
        return (0.0, 0.0)


def _split(data: dict[str, Any], where: str) -> tuple[dict[str, Any], dict[str, Any]]:
    """The offline tables of ``data`` (what :func:`scenario_from_dict` reads) and the online
    ones, each checked for its keys and types."""
    data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in data.items()}
    for key in data:  # here, where the online tables are known too
        if key not in _TABLES:
            raise ScenarioError(f"{where}: unknown key {key!r}{did_you_mean(key, _TABLES)}")
    name = data.pop("robot") if isinstance(data.get("robot"), str) else None
    chosen = None
    if name is not None:  # robot = "jackal": a named robot and its laser
        try:
            chosen = preset(name)
        except ValueError as exc:
            raise ScenarioError(f"{where}: {exc}") from None
    people, random_people = _people(where, data.pop("pedestrians", []))
    online = _table(where, data, "online")
    laser_t = _table(where, data, "laser")
    robot_t = data.get("robot", {}) if isinstance(data.get("robot"), dict) else {}
    model_t = {k: robot_t.pop(k) for k in list(robot_t) if k in _ROBOT_KEYS}
    task = data.get("task")
    yaw = None
    if isinstance(task, dict) and isinstance(task.get("start"), list) and len(task["start"]) == 3:
        yaw = task["start"][2]
        task["start"] = task["start"][:2]
        if isinstance(yaw, bool) or not isinstance(yaw, int | float) or not math.isfinite(yaw):
            raise ScenarioError(f"{where}: [task] start yaw must be a finite number, got {yaw!r}")
    laser_keys = [f.name for f in fields(Laser)]
    for key in laser_t:
        if key not in laser_keys:
            raise ScenarioError(f"{where}: unknown key [laser] {key!r}{_hint(key, laser_keys)}")
    limit = online.get("time_limit", 120.0)
    if isinstance(limit, bool) or not isinstance(limit, int | float):
        raise ScenarioError(f"{where}: [online] time_limit must be a number, got {limit!r}")
    for key in online:
        if key not in _ONLINE_KEYS:
            raise ScenarioError(f"{where}: unknown key [online] {key!r}{_hint(key, _ONLINE_KEYS)}")
    parts = {
        "people": people,
        "random_people": random_people,
        "yaw": None if yaw is None else float(yaw),
        "truth_only": _rects(where, "truth_only", online.get("truth_only", [])),
        "map_only": _rects(where, "map_only", online.get("map_only", [])),
        "known": online.get("known", "map"),
        "perception": online.get("perception", "laser"),
        "time_limit": float(limit),
        "model": model_t,
        "radius": robot_t.get("radius"),
        "preset": chosen,
    }
    try:
        parts["laser"] = replace(chosen.laser, **laser_t) if chosen else Laser(**laser_t)
        RobotModel(**model_t)  # checked now: planning a file reads these tables too
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{where}: {exc}") from None
    return data, parts


def online_from_dict(
    data: dict[str, Any],
    *,
    where: str = "<scenario>",
    base: Path | None = None,
    robot: RobotOverride = None,
) -> OnlineScenario:
    """An online scenario from parsed TOML tables; errors name ``where`` and the key.
    ``robot`` replaces the file's robot (or some of its fields) before the start and goal
    are checked against its radius."""
    offline, parts = _split(data, where)
    sc = scenario_from_dict(offline, where=where, base=base)
    try:
        radius = RobotModel.radius if parts["radius"] is None else parts["radius"]
        if parts["preset"] is not None:
            model = robot_with(parts["preset"].robot, robot)
        else:
            model = robot_with(RobotModel(radius=radius, **parts["model"]), robot)
        return OnlineScenario.from_scenario(
            sc,
            yaw=parts["yaw"],
            truth_only=parts["truth_only"],
            map_only=parts["map_only"],
            known=parts["known"],
            perception=parts["perception"],
            people=parts["people"],
            random_people=parts["random_people"],
            robot=model,
            laser=parts["laser"],
            time_limit=parts["time_limit"],
        )
    except TypeError as exc:
        raise ScenarioError(f"{where}: {exc}") from None
    except ValueError as exc:
        msg = str(exc)
        raise ScenarioError(msg if msg.startswith(where) else f"{where}: {msg}") from None


def offline_from_dict(
    data: dict[str, Any], *, where: str = "<scenario>", base: Path | None = None
) -> Scenario:
    """The planning problem of a scenario file, online tables and all: its true world
    (``[online] truth_only`` rectangles included), start, goal, ``[robot]`` and
    ``[planner]``; the online tables are checked as :func:`online_from_dict` checks them."""
    offline, parts = _split(data, where)
    sc = scenario_from_dict(offline, where=where, base=base)
    if not parts["truth_only"]:
        return sc
    return replace(sc, world=with_obstacles(sc.world, parts["truth_only"]))


def read_scenario_file(path: str | Path) -> Scenario:
    """Read any scenario TOML file as a planning problem (see :func:`offline_from_dict`):
    the one reader of scenario files for planning, as :func:`read_online_scenario` is for
    driving.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "s.toml")
    >>> text = ('[world]\\nsize = [10, 5]\\n[task]\\nstart = [1, 1, 0.5]\\ngoal = [9, 4]\\n'
    ...         '[online]\\nknown = "none"\\n')
    >>> sc = read_scenario_file(f) if open(f, "w").write(text) else None
    >>> sc.start, sc.goal
    ((1.0, 1.0), (9.0, 4.0))
    """
    path = Path(path)
    data = load_toml(path, "scenario TOML", ScenarioError)
    return offline_from_dict(data, where=str(path), base=path.parent)


def read_online_scenario(path: str | Path, *, robot: RobotOverride = None) -> OnlineScenario:
    """Read an online scenario TOML file (``robot``: see :func:`online_from_dict`).

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "s.toml")
    >>> text = ('[world]\\nsize = [10, 5]\\n[task]\\nstart = [1, 1, 0.5]\\ngoal = [9, 4]\\n'
    ...         '[[pedestrians]]\\nkind = "bounce"\\nstart = [5, 2]\\nvelocity = [0.5, 0]\\n')
    >>> sc = read_online_scenario(f) if open(f, "w").write(text) else None
    >>> sc.start, sc.people[0].kind
    ((1.0, 1.0, 0.5), 'bounce')
    """
    path = Path(path)
    if not path.exists():
        raise ScenarioError(f"{path}: no such scenario file")
    # the one capped reader: a regular file of at most 16 MiB, recorded as an input
    data = load_toml(path, "online scenario TOML", ScenarioError)
    return online_from_dict(data, where=str(path), base=path.parent, robot=robot)
