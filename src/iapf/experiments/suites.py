"""Scenario suites: named lists of planning problems that a worker can rebuild anywhere.

A :class:`Problem` holds only what names it (its suite, its name and a small picklable
*source*); :meth:`Problem.scenario` builds the scenario where it runs, reading maps and
generating floors once per process. A suite is written as one string, as on the command
line:

- ``builtin`` or ``builtin:u-trap,wall`` — the built-in problem cases;
- ``floors:seeds=0-99,pairs=2,radius=0.25,size=20x20,furniture=3`` — seeded random indoor
  floors (:func:`iapf.scenarios.generate.random_floor`), every key optional but ``seeds``;
- ``PATH.map.scen`` (or ``PATH.map``, with its ``.scen`` beside it) — a MovingAI map with
  its start/goal pairs; cells become world points at their centres, 1 m per cell;
- ``DIR`` — every scenario TOML in the folder, and the map/start/goal rows of its
  ``pairs.csv`` (the layout :func:`iapf.experiments.generate.write_floors` writes);
- ``FILE.toml`` — one scenario file;
- ``barn`` (the folder named by the environment variable ``IAPF_BARN``), ``barn:DIR``, or a
  folder holding ``barn.csv`` beside its ``pairs.csv`` — BARN worlds (the Benchmark for
  Autonomous Robot Navigation): the folder's map rows, each with BARN's optimal time, which
  online episodes drive under BARN's protocol (:mod:`iapf.experiments.driving`);
- ``online`` or ``online:lab-crowd,indoor-box`` — the built-in online scenarios (for
  ``--drive``; planned offline, they are their true worlds);
- ``dynabarn`` or ``dynabarn:worlds=0-9,20,delay=10`` — the BARN challenge's 60 DynaBARN
  worlds of moving cylinders (:mod:`iapf.online.dynabarn`; online episodes only), all or
  some, the cylinders ``delay`` seconds into their motion when the robot starts (0).

Floors take ``people=N`` too: N seeded random people walk the floor in online episodes
(offline planning has no people, so it refuses ``people`` > 0).

- ``crowdnav:circle`` or ``crowdnav:square``, with options after a colon
  (``crowdnav:circle:people=5,visible=no,robot=holonomic``) — CrowdNav's circle and
  square crossing (:mod:`iapf.online.crowdnav`), one problem per case, online only:
  ``people`` (default 5), ``seeds`` (CrowdNav's cases; default its 500 test cases,
  1000-1499), ``visible`` (``yes``: the people see the robot; default ``no``, CrowdNav's
  invisible robot), ``robot`` (``holonomic``, as CrowdNav's main table, or ``unicycle``),
  ``laser`` (``270`` degrees, or ``360``).
"""

from __future__ import annotations

import csv
import functools
import io
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import IapfError, ParameterError, ScenarioError, did_you_mean
from ..scenario import Scenario
from ..scenarios.builtin import builtin, builtin_names

__all__ = [
    "Problem",
    "check_scen_entry",
    "parse_suite",
    "parse_int_list",
    "parse_real",
    "parse_size",
    "PAIRS_FILE",
    "PAIRS_HEADER",
    "BARN_FILE",
    "BARN_ENV",
]

MAX_EPISODES = 1_000_000  # a design is checked against it (episodes stream: a run holds a
# byte per episode, and a chunk at a time)


def check_count(
    count: int,
    what: str,
    noun: str = "episodes",
    limit: int = MAX_EPISODES,
    name: str = "MAX_EPISODES",
) -> None:
    """Refuse a design of more than :data:`MAX_EPISODES` (or ``limit``), before any list
    is built.

    Examples
    --------
    >>> check_count(10, "the design")
    >>> check_count(10**10, "the design")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: the design makes 1e+10 episodes, over the limit of 1000000 ...
    """
    if count > limit:
        raise ParameterError(
            f"{what} makes {count:.3g} {noun}, over the limit of {limit} "
            f"(iapf.experiments.design.{name}): split the experiment"
        )


PAIRS_FILE = "pairs.csv"
PAIRS_HEADER = ("name", "map", "start_x", "start_y", "goal_x", "goal_y", "robot_radius")
BARN_FILE = "barn.csv"  # name,cylinders,ref_length_m,optimal_time_s
BARN_ENV = "IAPF_BARN"  # the BARN folder that the suite name ``barn`` alone stands for
FLOOR_KEYS = {
    "seeds": None,
    "pairs": 1,
    "radius": 0.25,
    "size": (20.0, 20.0),
    "furniture": 3,
    "people": 0,
}
MAX_PEOPLE = 200  # people per floor (iapf.online.ranges.MAX_PEDESTRIANS)
FLOOR_AREA_PER_PERSON = 8.0  # m^2: a 20 x 20 m floor holds 50 (of 100, seeds 0-3 found 82-100)
MAX_DRIVE_SETS = 10_000  # parameter sets of a --drive design, each checked before the first
MAX_SEEDS = 10_000_000


@dataclass(frozen=True)
class Problem:
    """One planning problem of a suite: ``suite`` and ``name`` name it, ``source`` builds it.

    Examples
    --------
    >>> p = parse_suite("builtin:u-trap")[0]
    >>> p.suite, p.name
    ('builtin:u-trap', 'u-trap')
    """

    suite: str
    name: str
    source: tuple[Any, ...]

    @property
    def people(self) -> int:
        """The random people of an online episode on this problem (floors' ``people``)."""
        if self.source[0] == "dynabarn":
            from ..online.dynabarn import dynabarn_data

            return len(dynabarn_data().worlds[self.source[1]])
        if self.source[0] == "floor":
            return int(self.source[7])
        return int(self.source[3]) if self.source[0] == "crowdnav" else 0

    def scenario(self) -> Scenario:
        """The scenario, built (or taken from this process's cache) where this runs."""
        kind = self.source[0]
        if kind == "builtin":
            return _builtin(self.source[1])
        if kind == "floor":
            _, seed, pair, pairs, radius, size, furniture = self.source[:7]
            return _floor(seed, pairs, radius, size, furniture)[pair]
        if kind == "movingai":
            _, map_path, start_rc, goal_rc = self.source
            return _cell_scenario(self.name, map_path, start_rc, goal_rc)
        if kind == "toml":
            return _toml(self.source[1])
        if kind in ("map", "barn"):
            _, map_path, start, goal, radius = self.source[:5]
            return _map_scenario(self.name, map_path, start, goal, radius)
        if kind == "online":
            return _online_as_offline(self.source[1])
        if kind == "dynabarn":
            return _dynabarn_as_offline(self.source[1], self.source[2])
        if kind == "crowdnav":
            return _crowdnav_as_offline(self.name)
        raise ScenarioError(f"unknown problem source {kind!r}")


# --- building, cached per process -------------------------------------------------------
# A worker builds each world once and plans many episodes on it: these bounded caches hold
# the last few (a floor is a few hundred kB). What they hold cannot be changed: scenarios and
# worlds are frozen, and a floor is a tuple.


@functools.lru_cache(maxsize=16)
def _builtin(name: str) -> Scenario:
    return builtin(name)


@functools.lru_cache(maxsize=8)
def _floor(
    seed: int, pairs: int, radius: float, size: tuple[float, float], furniture: int
) -> tuple[Scenario, ...]:
    from ..scenarios.generate import random_floor

    return tuple(
        random_floor(seed, size=size, robot_radius=radius, pairs=pairs, furniture=furniture)
    )


@functools.lru_cache(maxsize=8)
def _grid_world(map_path: str) -> Any:
    from ..io.maps import read_any_map
    from ..world.gridworld import GridWorld

    return GridWorld(read_any_map(map_path))


def _cell_scenario(
    name: str, map_path: str, start_rc: tuple[int, int], goal_rc: tuple[int, int]
) -> Scenario:
    import numpy as np

    world = _grid_world(map_path)
    start, goal = world.grid.rc_to_xy(np.array([start_rc, goal_rc]))
    return Scenario(name, world, (start[0], start[1]), (goal[0], goal[1]))


def _map_scenario(
    name: str, map_path: str, start: tuple[float, float], goal: tuple[float, float], radius: float
) -> Scenario:
    from ..field.config import Robot

    return Scenario(name, _grid_world(map_path), start, goal, robot=Robot(radius=radius))


def _online_as_offline(name: str) -> Scenario:
    from ..field.config import Robot
    from ..online import online_builtin

    sc = online_builtin(name)
    robot = Robot(radius=sc.robot.radius)
    return Scenario(sc.name, sc.truth, sc.start[:2], sc.goal, robot=robot)


def _dynabarn_as_offline(world: int, delay: float) -> Scenario:
    from ..field.config import Robot
    from ..online.dynabarn import dynabarn_scenario

    sc = dynabarn_scenario(world, delay=delay)
    return Scenario(sc.name, sc.truth, sc.start[:2], sc.goal, robot=Robot(radius=sc.robot.radius))


def _crowdnav_as_offline(name: str) -> Scenario:
    import numpy as np

    from ..field.config import Robot
    from ..online.crowdnav import ROBOT_RADIUS, crossing_world, robot_start_goal, to_world

    start, goal = to_world(np.array(robot_start_goal()))
    robot = Robot(radius=ROBOT_RADIUS)
    return Scenario(
        name,
        crossing_world(),
        (float(start[0]), float(start[1])),
        (float(goal[0]), float(goal[1])),
        robot=robot,
    )


@functools.lru_cache(maxsize=64)
def _toml(path: str) -> Scenario:
    from ..online.scenario_toml import read_scenario_file

    return read_scenario_file(path)  # the one reader: online tables too (--drive reads them)


# --- parsing suite strings --------------------------------------------------------------


_REAL = re.compile(r"[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?")
_NATURAL = re.compile(r"[0-9]{1,18}")


def parse_real(text: str, what: str) -> float:
    """A decimal number as written on a command line: ``-1.5``, ``2``, ``5e-2``, ``.5``.

    Stricter than ``float()``, which also takes ``1_0``, non-ASCII digits, ``nan`` and
    ``infinity``: a number of a size, resolution or point must be finite and plain.

    Examples
    --------
    >>> parse_real("-2.5e-1", "--origin"), parse_real(" 3 ", "--size")
    (-0.25, 3.0)
    >>> parse_real("1_0", "--size")
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: --size: expected a number, got '1_0'
    """
    t = text.strip()
    if not _REAL.fullmatch(t):
        raise ParameterError(f"{what}: expected a number, got {text[:40]!r}")
    value = float(t)
    if not math.isfinite(value):
        raise ParameterError(f"{what}: must be finite, got {text[:40]!r}")
    return value


def parse_int_list(text: str, what: str) -> list[int]:
    """``"0-4"``, ``"1,5,9"`` or ``"0-2,7"`` as a list of integers >= 0, in order, no repeats.

    Examples
    --------
    >>> parse_int_list("0-2,7", "--seeds")
    [0, 1, 2, 7]
    >>> parse_int_list("3-1", "--seeds")
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: --seeds: range '3-1' runs backwards
    """
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        lo, dash, hi = (p.strip() for p in part.partition("-"))
        if not _NATURAL.fullmatch(lo) or (dash and not _NATURAL.fullmatch(hi)):
            raise ParameterError(f"{what}: expected integers like 0-9 or 1,4,7, got {part[:40]!r}")
        a = int(lo)
        b = int(hi) if dash else a
        if a < 0:
            raise ParameterError(f"{what}: {a} is negative")
        if b < a:
            raise ParameterError(f"{what}: range {part!r} runs backwards")
        if b - a + len(out) >= MAX_SEEDS:
            raise ParameterError(f"{what}: more than {MAX_SEEDS} values in {text!r}")
        out.extend(range(a, b + 1))
    if len(set(out)) != len(out):
        raise ParameterError(f"{what}: {text!r} names a value twice")
    return out


def parse_suite(spec: str) -> list[Problem]:
    """The problems of one suite string (see the module docstring).

    Examples
    --------
    >>> [p.name for p in parse_suite("builtin:wall,u-trap")]
    ['wall', 'u-trap']
    >>> [p.name for p in parse_suite("floors:seeds=3-4,pairs=2")]
    ['floor-3-0', 'floor-3-1', 'floor-4-0', 'floor-4-1']
    """
    kind, colon, rest = spec.partition(":")
    if kind == "builtin":
        if colon and not rest:
            raise ParameterError(f"suite {spec!r}: name scenarios after the colon, or none")
        return _builtin_suite(spec, rest if colon else "")
    if kind == "online":
        return _online_suite(spec, rest if colon else "")
    if kind == "floors":
        return _floor_suite(spec, rest)
    if kind == "dynabarn":
        return _dynabarn_suite(spec, rest if colon else None)
    if kind == "crowdnav":
        return _crowdnav_suite(spec, rest)
    if kind == "barn":
        folder = rest if colon else os.environ.get(BARN_ENV, "")
        if not folder:
            raise ParameterError(
                f"suite {spec!r}: name the BARN folder (barn:DIR, or the folder itself), or "
                f"set {BARN_ENV} to it"
            )
        if not (Path(folder) / BARN_FILE).is_file():
            raise ParameterError(f"suite {spec!r}: {folder} holds no {BARN_FILE}")
        return _folder_suite(spec, Path(folder))
    path = Path(spec)
    if path.is_dir():
        return _folder_suite(spec, path)
    if path.suffix == ".toml":
        _exists(path)
        problem = Problem(spec, path.stem, ("toml", str(path)))
        problem.scenario()  # a broken file is bad input, found before the first episode
        return [problem]
    if path.suffix in (".scen", ".map"):
        return _movingai_suite(spec, path)
    raise ParameterError(
        f"suite {spec!r}: expected builtin[:NAMES], online[:NAMES], floors:seeds=A-B[,...], "
        "crowdnav:circle|square[:OPTIONS], barn[:DIR], dynabarn[:worlds=A-B,delay=S], a "
        "MovingAI .map/.scen file, a scenario .toml file or a folder of them"
        + ("" if path.exists() or kind in ("builtin", "floors", "crowdnav") else " (no such file)")
    )


def _exists(path: Path) -> None:
    if not (path.exists() or path.is_symlink()):  # a broken link is there, and an error
        raise ParameterError(f"suite {str(path)!r}: no such file or folder")


def _builtin_suite(spec: str, names: str) -> list[Problem]:
    chosen = [n.strip() for n in names.split(",")] if names else list(builtin_names())
    if not all(chosen):
        raise ParameterError(f"suite {spec!r}: an empty scenario name; builtin alone is all")
    if len(set(chosen)) != len(chosen):
        raise ParameterError(f"suite {spec!r}: a scenario is named twice")
    for n in chosen:
        if n not in builtin_names():
            raise ParameterError(
                f"suite {spec!r}: no built-in scenario {n!r}{did_you_mean(n, builtin_names())}; "
                f"there are {', '.join(builtin_names())}"
            )
    return [Problem(spec, n, ("builtin", n)) for n in chosen]


def _online_suite(spec: str, names: str) -> list[Problem]:
    from ..online import online_names

    known = online_names()
    chosen = [n.strip() for n in names.split(",")] if names else list(known)
    if len(set(chosen)) != len(chosen):
        raise ParameterError(f"suite {spec!r}: a scenario is named twice")
    for n in chosen:
        if n not in known:
            raise ParameterError(
                f"suite {spec!r}: no built-in online scenario {n!r}{did_you_mean(n, known)}; "
                f"there are {', '.join(known)}"
            )
    return [Problem(spec, n, ("online", n)) for n in chosen]


def _floor_suite(spec: str, options: str) -> list[Problem]:
    values: dict[str, Any] = dict(FLOOR_KEYS)
    given: set[str] = set()
    for item in filter(None, (s.strip() for s in _split_options(options))):
        key, eq, text = item.partition("=")
        if not eq:
            raise ParameterError(f"suite {spec!r}: expected KEY=VALUE, got {item!r}")
        if key in given:
            raise ParameterError(f"suite {spec!r}: {key} is given twice")
        given.add(key)
        if key not in FLOOR_KEYS:
            raise ParameterError(
                f"suite {spec!r}: unknown key {key!r}{did_you_mean(key, FLOOR_KEYS)}; "
                f"keys are {', '.join(FLOOR_KEYS)}"
            )
        values[key] = _floor_value(spec, key, text.strip())
    if values["seeds"] is None:
        raise ParameterError(f"suite {spec!r}: floors need seeds=A-B (for example seeds=0-99)")
    from ..scenarios.generate import check_floor_arguments

    seeds, people = values["seeds"], values["people"]
    pairs, radius, size, furniture = (values[k] for k in ("pairs", "radius", "size", "furniture"))
    try:  # the limits of pairs, furniture and size too
        check_floor_arguments(seeds[0], size, radius, pairs, furniture, 5.0)
        check_count(len(seeds) * pairs, "seeds times pairs", "problems")
    except ParameterError as exc:
        raise ParameterError(f"suite {spec!r}: {exc}") from None
    most = min(MAX_PEOPLE, int(size[0] * size[1] / FLOOR_AREA_PER_PERSON))
    if people > most:
        raise ParameterError(
            f"suite {spec!r}: people is at most {most} on a {size[0]:g} x {size[1]:g} m floor "
            f"(one per {FLOOR_AREA_PER_PERSON:g} m^2, at most {MAX_PEOPLE}), got {people}"
        )
    return [
        Problem(spec, f"floor-{s}-{k}", ("floor", s, k, pairs, radius, size, furniture, people))
        for s in seeds
        for k in range(pairs)
    ]


def _dynabarn_suite(spec: str, options: str | None) -> list[Problem]:
    """``dynabarn[:worlds=A-B,delay=S]``: the DynaBARN worlds named (all 60 by default),
    the cylinders ``delay`` seconds into their motion when the robot starts (0)."""
    from ..online.dynabarn import DYNABARN_WORLDS, check_delay

    values: dict[str, Any] = {"worlds": list(range(DYNABARN_WORLDS)), "delay": 0.0}
    items = [s.strip() for s in _split_options(options or "") if s.strip()]
    if options is not None and not items:
        raise ParameterError(f"suite {spec!r}: name worlds=A-B after the colon, or nothing")
    given: set[str] = set()
    for item in items:
        key, eq, text = (t.strip() for t in item.partition("="))
        if key not in values or not eq:
            raise ParameterError(
                f"suite {spec!r}: expected worlds=A-B or delay=SECONDS (for example "
                f"worlds=0-59,delay=10), got {item!r}"
            )
        if key in given:
            raise ParameterError(f"suite {spec!r}: {key} is given twice")
        given.add(key)
        if key == "worlds":
            values[key] = parse_int_list(text, f"suite {spec!r}: worlds")
        else:
            try:
                values[key] = check_delay(parse_real(text, "delay"))
            except (ParameterError, ScenarioError) as exc:
                raise ParameterError(f"suite {spec!r}: {exc}") from None
    bad = [w for w in values["worlds"] if w >= DYNABARN_WORLDS]
    if bad:
        raise ParameterError(
            f"suite {spec!r}: DynaBARN has worlds 0 to {DYNABARN_WORLDS - 1}, got {bad[0]}"
        )
    return [
        Problem(spec, f"dynabarn-{w}", ("dynabarn", w, values["delay"])) for w in values["worlds"]
    ]


CROWDNAV_KEYS = {
    "people": 5,
    "seeds": None,  # CrowdNav's test cases
    "visible": "no",
    "robot": "holonomic",
    "laser": "270",
}
CROWDNAV_CHOICES = {
    "visible": ("yes", "no"),
    "robot": ("holonomic", "unicycle"),
    "laser": ("270", "360"),
}


def _crowdnav_suite(spec: str, rest: str) -> list[Problem]:
    from ..online import crowdnav

    layout, _, options = rest.partition(":")
    if layout not in crowdnav.LAYOUTS:
        raise ParameterError(
            f"suite {spec!r}: expected crowdnav:circle or crowdnav:square (then options "
            f"after a colon), got {layout[:40]!r}{did_you_mean(layout, crowdnav.LAYOUTS)}"
        )
    values: dict[str, Any] = dict(CROWDNAV_KEYS)
    given: set[str] = set()
    for item in filter(None, (s.strip() for s in _split_options(options))):
        key, eq, text = (t.strip() for t in item.partition("="))
        if not eq:
            raise ParameterError(f"suite {spec!r}: expected KEY=VALUE, got {item!r}")
        if key not in CROWDNAV_KEYS:
            raise ParameterError(
                f"suite {spec!r}: unknown key {key!r}{did_you_mean(key, CROWDNAV_KEYS)}; "
                f"keys are {', '.join(CROWDNAV_KEYS)}"
            )
        if key in given:
            raise ParameterError(f"suite {spec!r}: {key} is given twice")
        given.add(key)
        values[key] = _crowdnav_value(spec, key, text, layout)
    seeds = values["seeds"]
    if seeds is None:
        first = crowdnav.TEST_SEED_OFFSET
        seeds = list(range(first, first + crowdnav.TEST_CASES))
    check_count(len(seeds), f"suite {spec!r}: seeds", "problems")
    people = values["people"]
    for seed in seeds:  # a case without room is bad input, found before the first episode
        try:
            _crowdnav_case(layout, seed, people)
        except ParameterError as exc:
            raise ParameterError(f"suite {spec!r}: {exc}") from None
    visible, robot, laser = values["visible"] == "yes", values["robot"], values["laser"]
    return [
        Problem(spec, f"{layout}-{s}", ("crowdnav", layout, s, people, visible, robot, laser))
        for s in seeds
    ]


@functools.lru_cache(maxsize=4096)
def _crowdnav_case(layout: str, seed: int, people: int) -> Any:
    from ..online.crowdnav import crossing_people

    return crossing_people(layout, seed, people)


def _crowdnav_value(spec: str, key: str, text: str, layout: str) -> Any:
    from ..online.crowdnav import MAX_PEOPLE

    if key == "seeds":
        return parse_int_list(text, f"suite {spec!r}: seeds")
    if key == "people":
        most = MAX_PEOPLE[layout]
        if not _NATURAL.fullmatch(text) or not 1 <= int(text) <= most:
            raise ParameterError(
                f"suite {spec!r}: people must be an integer in [1, {most}] for {layout} "
                f"crossing, got {text[:40]!r}"
            )
        return int(text)
    choices = CROWDNAV_CHOICES[key]
    if text not in choices:
        raise ParameterError(
            f"suite {spec!r}: {key} must be one of {', '.join(choices)}, got {text[:40]!r}"
        )
    return text


def _split_options(text: str) -> list[str]:
    """Split ``seeds=0-3,7,pairs=2`` at the commas that start a new ``key=``."""
    items: list[str] = []
    for part in text.split(","):
        more_seeds = re.fullmatch(r"\s*\d+(\s*-\s*\d+)?\s*", part) is not None
        if "=" in part or not items or not more_seeds:
            items.append(part)
        else:
            items[-1] += "," + part
    return items


def _floor_value(spec: str, key: str, text: str) -> Any:
    try:
        if key == "seeds":
            return parse_int_list(text, f"suite {spec!r}: seeds")
        if key in ("pairs", "furniture", "people"):
            if not _NATURAL.fullmatch(text):
                raise ValueError(text)
            return int(text)
        if key == "radius":
            return parse_real(text, key)
    except (ValueError, ParameterError):
        raise ParameterError(f"suite {spec!r}: bad value for {key}: {text[:40]!r}") from None
    return parse_size(text, f"suite {spec!r}: size")


def parse_size(text: str, what: str) -> tuple[float, float]:
    """``"20x12"`` (or ``"20"``, square) as ``(width, height)`` in metres.

    Examples
    --------
    >>> parse_size("16x12", "--size"), parse_size("20", "--size")
    ((16.0, 12.0), (20.0, 20.0))
    """
    w, _, h = text.lower().partition("x")
    try:
        return (parse_real(w, what), parse_real(h or w, what))
    except ParameterError:
        raise ParameterError(f"{what} must be WIDTHxHEIGHT in metres, got {text[:40]!r}") from None


def _movingai_suite(spec: str, path: Path) -> list[Problem]:
    from ..io.movingai import read_map, read_scen

    _exists(path)
    if path.suffix == ".map":
        map_path, scen_path = path, path.with_name(path.name + ".scen")
    else:
        scen_path = path
        map_path = path.with_name(path.name.removesuffix(".scen"))
        if map_path.suffix != ".map":
            map_path = map_path.with_suffix(".map")
    if not map_path.exists() or not scen_path.exists():
        missing = scen_path if map_path.exists() else map_path
        raise ParameterError(
            f"suite {str(path)!r}: a MovingAI suite needs MAP.map and MAP.map.scen side by "
            f"side; there is no {missing}"
        )
    grid = read_map(map_path)
    out = []
    for e in read_scen(scen_path):
        check_scen_entry(e, grid, scen_path, map_path)
        out.append(
            Problem(spec, f"{map_path.stem}:{e.line}", ("movingai", str(map_path), e.start, e.goal))
        )
    return out


def check_scen_entry(e: Any, grid: Any, scen_path: Path | str, map_path: Path | str) -> None:
    """A ``.scen`` line whose size differs from the map's, or whose start or goal lies off the
    map or on a blocked cell, is bad input (the file says where)."""
    if (e.width, e.height) != (grid.shape[1], grid.shape[0]):
        raise ScenarioError(
            f"{scen_path}:{e.line}: map size {e.width}x{e.height} does not match "
            f"{map_path} ({grid.shape[1]}x{grid.shape[0]})"
        )
    for label, rc in (("start", e.start), ("goal", e.goal)):
        x, y = rc[1], rc[0]
        if not grid.contains_rc(rc):
            raise ScenarioError(f"{scen_path}:{e.line}: {label} ({x}, {y}) lies outside the map")
        if grid.occupied[rc]:
            raise ScenarioError(
                f"{scen_path}:{e.line}: {label} ({x}, {y}) lies on a blocked cell of {map_path}"
            )


def _folder_suite(spec: str, folder: Path) -> list[Problem]:
    out = [
        Problem(spec, str(p.relative_to(folder).with_suffix("")), ("toml", str(p)))
        for p in sorted(folder.rglob("*.toml"))
    ]
    for p in out:  # a broken file is bad input, found before the first episode
        p.scenario()
    pairs = folder / PAIRS_FILE
    if pairs.exists() or pairs.is_symlink():  # a broken link is no reason to skip it
        barn = folder / BARN_FILE
        times = _barn_times(barn) if (barn.exists() or barn.is_symlink()) else None
        out.extend(_pairs_file(spec, folder, pairs, times))
    if not out:
        raise ParameterError(
            f"suite {spec!r}: the folder holds no scenario .toml files and no {PAIRS_FILE}"
        )
    names = [p.name for p in out]
    if len(set(names)) != len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        raise ScenarioError(f"{pairs}: problem names given twice: {', '.join(twice[:5])}")
    return out


def _barn_times(path: Path) -> dict[str, float]:
    """BARN's optimal time of each world in ``barn.csv`` (``name,...,optimal_time_s``)."""
    from .. import limits
    from ..io.reading import read_text

    text = read_text(path, limits.MAX_TEXT_BYTES, "BARN CSV", ScenarioError)
    try:
        rows = list(csv.DictReader(io.StringIO(text, newline="")))
    except csv.Error as exc:
        raise ScenarioError(f"{path}: not valid CSV: {exc}") from None
    out: dict[str, float] = {}
    for i, row in enumerate(rows, start=2):
        try:
            name, t = row["name"].strip(), float(row["optimal_time_s"])
        except (KeyError, AttributeError, TypeError, ValueError):
            raise ScenarioError(
                f"{path}:{i}: expected name,cylinders,ref_length_m,optimal_time_s with a "
                f"number of seconds, got {str(list(row.values()))[:80]}"
            ) from None
        if not (math.isfinite(t) and t > 0):
            raise ScenarioError(f"{path}:{i}: optimal_time_s must be > 0, got {t}")
        out[name] = t
    return out


def _pairs_file(
    spec: str, folder: Path, path: Path, times: dict[str, float] | None = None
) -> list[Problem]:
    """Rows ``name,map,start_x,start_y,goal_x,goal_y[,robot_radius]``; maps relative to it.
    With BARN's optimal ``times`` (by name), every row is a BARN world and needs one."""
    from .. import limits
    from ..io.reading import read_text

    text = read_text(path, limits.MAX_TEXT_BYTES, "pairs CSV", ScenarioError)
    try:
        rows = list(csv.reader(io.StringIO(text, newline="")))
    except csv.Error as exc:  # a NUL byte, a field over the csv module's limit
        raise ScenarioError(f"{path}: not valid CSV: {exc}") from None
    if not rows or tuple(c.strip() for c in rows[0][:6]) != PAIRS_HEADER[:6]:
        got = ",".join(rows[0])[:80] if rows else "an empty file"
        raise ScenarioError(
            f"{path}:1: the header must be {','.join(PAIRS_HEADER)} "
            f"(robot_radius optional), got {got!r}"
        )
    if not any(rows[1:]):
        raise ScenarioError(f"{path}: no problem below the header: a pairs file needs one a line")
    out = []
    for i, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) not in (6, 7):
            raise ScenarioError(f"{path}:{i}: expected 6 or 7 fields, got {len(row)}")
        try:
            nums = [float(v) for v in row[2:]]
        except ValueError:
            raise ScenarioError(f"{path}:{i}: coordinates must be numbers, got {row[2:]}") from None
        if not all(math.isfinite(v) for v in nums):
            raise ScenarioError(f"{path}:{i}: coordinates must be finite, got {row[2:]}")
        radius = nums[4] if len(nums) == 5 else 0.0
        if radius < 0:
            raise ScenarioError(f"{path}:{i}: robot_radius must be >= 0, got {radius}")
        map_path = folder / row[1].strip()
        if not (map_path.exists() or map_path.is_symlink()):
            raise ScenarioError(f"{path}:{i}: no such map {row[1].strip()[:60]!r}")
        name = row[0].strip()
        source: tuple[Any, ...] = ("map", str(map_path), (nums[0], nums[1]), (nums[2], nums[3]))
        if times is not None:
            if name not in times:
                raise ScenarioError(f"{path}:{i}: {name[:60]} has no optimal time in {BARN_FILE}")
            source = ("barn", *source[1:], radius, times[name])
        else:
            source = (*source, radius)
        problem = Problem(spec, name, source)
        try:  # the map reads, the points lie on it, the radius is one: checked now
            problem.scenario()
        except IapfError as exc:
            raise type(exc)(f"{path}:{i}: {exc}") from None
        out.append(problem)
    return out
