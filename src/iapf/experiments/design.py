"""An experiment's design: suites x methods x parameter grid x seeds, as a list of episodes.

One episode is one planning run: a problem, a method, the parameter values it takes from
the grid, and a seed. Seeds perturb the start and the goal (uniformly within ``perturb``
metres, resampled until both lie on the free floor); the planners themselves are
deterministic, so with ``perturb = 0`` there is one seed. A grid parameter that a method
does not have (``global_planner`` for the classic APF) is not crossed with it: that method
runs once per combination of the parameters it does have.

With ``drive = True`` the episodes are online (:mod:`iapf.experiments.driving`): the
methods are controllers, the grid takes controller, ``robot.``, ``laser.`` and
``planning.`` keys, and every seed is a run of its own (the laser's noise and the people).
"""

from __future__ import annotations

import itertools
import math
import zlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import ParameterError, did_you_mean
from ..field.config import APFConfig, IAPFConfig, Robot, parse_value
from ..planners import PLANNERS, default_config, default_methods
from ..scenarios import Scenario
from .suites import MAX_DRIVE_SETS, MAX_EPISODES, Problem, check_count, parse_suite

__all__ = [
    "Design",
    "Episode",
    "MAX_DRIVE_SETS",
    "MAX_EPISODES",
    "check_count",
    "parse_grid",
    "perturbed",
]

ROBOT_PREFIX = "robot."
PERTURB_TRIES = 100


def params_text(params: tuple[tuple[str, Any], ...]) -> str:
    """Parameter values as ``key=value`` pairs joined by ``;`` (a record's ``params``)."""
    return ";".join(f"{k}={v}" for k, v in params)


@dataclass(frozen=True)
class Episode:
    """One run of the design; ``index`` is its place in :meth:`Design.episodes`.

    Examples
    --------
    >>> ep = Design(("builtin:wall",), methods=("iapf",), grid={"eta": [4]}).episodes()[0]
    >>> ep.index, ep.problem.name, ep.method, ep.params, ep.seed
    (0, 'wall', 'iapf', (('eta', 4),), 0)
    """

    index: int
    problem: Problem
    method: str
    params: tuple[tuple[str, Any], ...]
    seed: int
    perturb: float = 0.0
    drive: bool = False

    @property
    def params_text(self) -> str:
        """The parameters as ``key=value`` pairs joined by ``;`` (empty for the defaults)."""
        return params_text(self.params)

    @property
    def key(self) -> tuple[str, str, str, str, int]:
        """What identifies the episode's record: suite, scenario, method, params, seed."""
        return (self.problem.suite, self.problem.name, self.method, self.params_text, self.seed)

    def scenario(self) -> Scenario:
        """The problem's scenario with the robot parameters and the seed's perturbation."""
        sc = self.problem.scenario()
        robot = split_params(self.params)[1]
        if robot:
            sc = replace(sc, robot=sc.robot.with_overrides(robot))
        if self.perturb > 0:
            sc = perturbed(sc, self.seed, self.perturb, self.problem.name)
        return sc

    def planner_params(self) -> dict[str, Any]:
        return split_params(self.params)[0]


def split_params(
    params: tuple[tuple[str, Any], ...],
) -> tuple[dict[str, Any], dict[str, Any]]:
    """``params`` as planner overrides and robot overrides (``robot.`` taken off)."""
    planner = {k: v for k, v in params if not k.startswith(ROBOT_PREFIX)}
    robot = {k.removeprefix(ROBOT_PREFIX): v for k, v in params if k.startswith(ROBOT_PREFIX)}
    return planner, robot


def parse_grid(items: Sequence[str], *, drive: bool = False) -> dict[str, list[Any]]:
    """``["eta=4,8,16", "rho0=1,2"]`` as ``{"eta": [4, 8, 16], "rho0": [1, 2]}``.

    Keys are planner parameters of any method, or ``robot.radius`` / ``robot.step``
    (``drive``: controller parameters, ``robot.``, ``laser.`` and ``planning.`` keys);
    values are TOML (numbers, ``true``, bare words as strings).

    Examples
    --------
    >>> parse_grid(["eta=4,8", "targets=global,on-trap"])
    {'eta': [4, 8], 'targets': ['global', 'on-trap']}
    >>> parse_grid(["etta=4"])
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: --grid: unknown parameter 'etta' (did you mean 'eta'?)
    """
    if drive:
        from .driving import drive_parameter_names

        known = drive_parameter_names()
    else:
        known = set(IAPFConfig.field_names()) | set(APFConfig.field_names())
        known |= {ROBOT_PREFIX + k for k in Robot.field_names()}
    grid: dict[str, list[Any]] = {}
    for item in items:
        key, eq, text = item.partition("=")
        key = key.strip()
        if not eq or not key or not text.strip():
            raise ParameterError(f"--grid needs KEY=V1,V2,..., got {item!r}")
        if key not in known:
            raise ParameterError(f"--grid: unknown parameter {key!r}{did_you_mean(key, known)}")
        if key in grid:
            raise ParameterError(f"--grid: {key} is given twice")
        values = [parse_value(v) for v in text.split(",")]
        # true and 1 are equal in Python, but not the same value of a parameter
        keyed = [(isinstance(v, bool), v) for v in values]
        if any(a == b for i, a in enumerate(keyed) for b in keyed[i + 1 :]):
            raise ParameterError(f"--grid: {key} lists a value twice: {text}")
        grid[key] = values
    return grid


def _applies(method: str, key: str, drive: bool = False) -> bool:
    if drive:
        from .driving import drive_applies

        return drive_applies(method, key)
    return key.startswith(ROBOT_PREFIX) or PLANNERS[method].uses(key)


def _methods(drive: bool) -> tuple[str, ...]:
    if drive:
        from ..online import CONTROLLERS

        return tuple(CONTROLLERS)
    return tuple(PLANNERS)


def _default_methods(drive: bool) -> tuple[str, ...]:
    """The methods without ``--methods``: the registered planners (or, with ``drive``,
    controllers) marked ``by_default``."""
    if drive:
        from ..online.controllers import default_controllers

        return default_controllers()
    return default_methods()


@dataclass(frozen=True)
class Design:
    """What to run: suites x methods x grid x seeds. ``limit`` caps the problems per suite;
    ``drive`` makes the episodes online (the methods are controllers); ``methods`` None
    takes the registry's defaults (``apf``, ``iapf``; online every built-in controller).

    Examples
    --------
    >>> d = Design(("builtin:wall,u-trap",), methods=("apf", "iapf"), grid={"eta": [4, 8]})
    >>> len(d.episodes())  # 2 problems x 2 methods x 2 values of eta
    8
    """

    suites: tuple[str, ...]
    methods: tuple[str, ...] = None  # type: ignore[assignment]  # None: the defaults
    grid: dict[str, list[Any]] = field(default_factory=dict)
    seeds: tuple[int, ...] = (0,)
    perturb: float = 0.0
    limit: int | None = None
    drive: bool = False

    def __post_init__(self) -> None:
        if not self.suites:
            raise ParameterError("name at least one suite")
        if self.methods is None:
            object.__setattr__(self, "methods", _default_methods(self.drive))
        kinds = _methods(self.drive)
        what = "controller" if self.drive else "method"
        if not self.methods:
            raise ParameterError(f"--methods: name at least one of {', '.join(kinds)}")
        for m in self.methods:
            if m not in kinds:
                raise ParameterError(
                    f"--methods: unknown {what} {m!r}{did_you_mean(m, kinds)}; "
                    f"{what}s are {', '.join(kinds)}"
                    + ("" if self.drive or m not in _methods(True) else " (online: --drive)")
                )
        if len(set(self.methods)) != len(self.methods):
            raise ParameterError(f"--methods: a {what} is named twice in {','.join(self.methods)}")
        if not (math.isfinite(self.perturb) and self.perturb >= 0):
            raise ParameterError(f"--perturb must be a distance >= 0 in metres, got {self.perturb}")
        if self.drive and self.perturb:
            raise ParameterError(
                "--perturb moves the start and goal of planning episodes; online episodes "
                "vary with --seeds (the laser's noise and the people) on the suites' own points"
            )
        if len(self.seeds) > 1 and self.perturb == 0 and not self.drive:
            raise ParameterError(
                "several --seeds need --perturb > 0: the planners are deterministic, so "
                "without a perturbation every seed would repeat the same episode"
            )
        if self.limit is not None and self.limit < 1:
            raise ParameterError(f"--limit must be >= 1, got {self.limit}")
        for key in self.grid:
            if not any(_applies(m, key, self.drive) for m in self.methods):
                raise ParameterError(
                    f"--grid: no {what} of {','.join(self.methods)} has parameter {key!r}"
                )
        sets = sum(
            math.prod(len(self.grid[k]) for k in self.grid if _applies(m, k, self.drive))
            for m in self.methods
        )
        check_count(sets * len(self.seeds), "the parameter sets (--grid, --methods) times --seeds")
        if self.drive:  # each set is checked below: a controller is built for it
            check_count(
                sets, "--grid with --methods", "parameter sets", MAX_DRIVE_SETS, "MAX_DRIVE_SETS"
            )
        for m in self.methods:  # every value is checked before the first episode runs
            for params in self.param_sets(m):
                if self.drive:
                    from .driving import check_drive_params

                    try:
                        check_drive_params(m, params)
                    except ParameterError as exc:
                        raise ParameterError(f"--grid: {exc}") from None
                    continue
                planner, robot = split_params(params)
                try:
                    default_config(m, planner)
                except ParameterError as exc:
                    raise ParameterError(f"--grid: {exc}") from None
                try:
                    Robot().with_overrides(robot)
                except ParameterError as exc:
                    raise ParameterError(f"--grid: {ROBOT_PREFIX}{exc}") from None

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Design:
        """The design that :meth:`as_dict` wrote (a results folder's manifest)."""
        return cls(
            suites=tuple(d["suites"]),
            methods=tuple(d["methods"]),
            grid={k: list(v) for k, v in d.get("grid", {}).items()},
            seeds=tuple(d.get("seeds", (0,))),
            perturb=float(d.get("perturb", 0.0)),
            limit=d.get("limit"),
            drive=bool(d.get("drive", False)),
        )

    def param_sets(self, method: str) -> list[tuple[tuple[str, Any], ...]]:
        """The grid's combinations of the parameters ``method`` has, in grid order."""
        keys = [k for k in self.grid if _applies(method, k, self.drive)]
        return [
            tuple(zip(keys, values, strict=True))
            for values in itertools.product(*(self.grid[k] for k in keys))
        ]

    def problems(self) -> list[Problem]:
        out: list[Problem] = []
        for spec in self.suites:
            problems = parse_suite(spec)
            out.extend(problems[: self.limit] if self.limit else problems)
        keys = [(p.suite, p.name) for p in out]
        if len(set(keys)) != len(keys):
            raise ParameterError("a suite is named twice")
        if self.drive:
            from ..online.drive import resolve_scenario

            for p in out:  # a file's online tables, each checked before the first episode
                if p.source[0] == "toml":
                    resolve_scenario(p.source[1])
        if not self.drive:
            crowded = next((p for p in out if p.people), None)
            if crowded is not None:
                raise ParameterError(
                    f"suite {crowded.suite!r}: people walk only in online episodes (--drive)"
                )
        seen: dict[tuple[Any, ...], Problem] = {}
        for p in out:
            other = seen.setdefault(p.source, p)
            if other is not p:
                raise ParameterError(
                    f"suites {other.suite!r} and {p.suite!r} hold the same problem "
                    f"({other.name}): it would run twice"
                )
        return out

    def count(self, problems: Sequence[Problem] | None = None) -> int:
        """How many episodes the design holds (checked against :data:`MAX_EPISODES`),
        without listing them."""
        problems = self.problems() if problems is None else problems
        sets = sum(len(self.param_sets(m)) for m in self.methods)
        n = len(problems) * sets * len(self.seeds)
        check_count(n, f"{len(problems)} problems times the parameter sets and seeds")
        return n

    def iter_episodes(self, problems: Sequence[Problem] | None = None) -> Iterator[Episode]:
        """Every episode, problem by problem (so that a worker reuses a map or floor), one
        at a time: a run of a million episodes never holds them all."""
        problems = self.problems() if problems is None else problems
        self.count(problems)
        sets = {m: self.param_sets(m) for m in self.methods}
        index = 0
        for problem in problems:
            for m in self.methods:
                for params in sets[m]:
                    for seed in self.seeds:
                        yield Episode(index, problem, m, params, seed, self.perturb, self.drive)
                        index += 1

    def key_texts(self, problems: Sequence[Problem] | None = None) -> Iterator[str]:
        """``repr(ep.key)`` of every episode, in order, without building the episodes (a
        results folder's manifest holds a digest of them).

        Examples
        --------
        >>> d = Design(("builtin:wall",), methods=("iapf",), grid={"eta": [4]})
        >>> list(d.key_texts()) == [repr(e.key) for e in d.episodes()]
        True
        """
        problems = self.problems() if problems is None else problems
        self.count(problems)
        texts = {m: [params_text(params) for params in self.param_sets(m)] for m in self.methods}
        seeds = [repr(seed) for seed in self.seeds]
        for problem in problems:
            for m in self.methods:
                for text in texts[m]:
                    head = repr((problem.suite, problem.name, m, text))[:-1]
                    for seed in seeds:
                        yield f"{head}, {seed})"

    def episodes(self) -> list[Episode]:
        """Every episode as a list (:meth:`iter_episodes` one at a time)."""
        return list(self.iter_episodes())

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "suites": list(self.suites),
            "methods": list(self.methods),
            "grid": self.grid,
            "seeds": list(self.seeds),
            "perturb": self.perturb,
            "limit": self.limit,
        }
        if self.drive:  # absent for planning: the manifests written before it still match
            out["drive"] = True
        return out


def perturbed(sc: Scenario, seed: int, radius: float, name: str) -> Scenario:
    """``sc`` with start and goal moved uniformly within ``radius`` metres, on the free floor.

    The draw depends only on ``seed`` and ``name``. Each point is redrawn up to
    ``PERTURB_TRIES`` times until it lies inside the map and clear of obstacles by the robot
    radius; when no draw does, the point stays where it was.
    """
    rng = np.random.default_rng([seed, zlib.crc32(name.encode())])
    x0, y0, x1, y1 = sc.world.bounds
    points = []
    for p in (sc.start, sc.goal):
        chosen = p
        for _ in range(PERTURB_TRIES):
            r = radius * math.sqrt(rng.random())
            a = 2 * math.pi * rng.random()
            q = (p[0] + r * math.cos(a), p[1] + r * math.sin(a))
            inside = x0 <= q[0] <= x1 and y0 <= q[1] <= y1
            if inside and sc.world.clearance(np.array(q)) > sc.robot.radius:
                chosen = q
                break
        points.append(chosen)
    if points[0] == points[1]:
        return sc
    return replace(sc, start=points[0], goal=points[1])
