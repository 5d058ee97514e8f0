"""Frozen, self-validating parameter sets: the robot, and one config per method.

Paper values (xi = 25, eta = 8, n = 2) are the defaults; the paper gives no value for the
influence distance, the step, the trap test or the target handling, so those are our
documented choices (see docs/method.md, "What the paper left open").
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, fields, replace
from typing import Any, Self

from ..checks import is_boolean, is_integer, is_real, plain_fields
from ..errors import ArgumentTypeError, ParameterError, did_you_mean
from ..search.registry import SEARCHES

__all__ = ["Robot", "APFConfig", "IAPFConfig", "TARGET_MODES", "RHO_G_REFERENCES", "RANGES"]

TARGET_MODES = ("global", "on-trap", "none")
RHO_G_REFERENCES = ("target", "goal")


def parse_value(text: str) -> Any:
    """A parameter value written on the command line: TOML (``4``, ``0.2``, ``true``,
    ``"jps"``), or else the bare word as a string (``targets=on-trap``).

    Examples
    --------
    >>> parse_value("4"), parse_value("0.25"), parse_value("on-trap")
    (4, 0.25, 'on-trap')
    """
    text = text.strip()
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


RANGES: dict[str, tuple[float, float]] = {
    # the robot
    "radius": (0.0, 10.0),
    "step": (1e-4, 100.0),
    # both methods
    "xi": (1e-6, 1e12),
    "eta": (0.0, 1e15),
    "rho0": (1e-3, 20.0),
    "max_iterations": (1, 100_000),
    "trap_interval": (1, 100_000),
    "trap_radius": (1e-6, 1e3),
    "goal_tolerance": (1e-6, 1e3),
    # the improved method
    "n": (0.0, 10.0),
    "lookahead": (1e-3, 1e3),
    "substep": (1e-4, 100.0),
    "redirect_ramp": (0.0, 1.0),
    "grid_resolution": (1e-3, 100.0),
    "clearance_margin": (0.0, 10.0),
    "max_replans": (0, 100),
}
"""The closed range ``(low, high)`` of every numeric parameter (metres for lengths).

The bounds keep the arithmetic finite and the work bounded: forces stay below about 1e200
(``eta / rho**3 * rho_g**n`` with ``rho`` down to a picometre and ``rho_g`` up to the 1e15 m a
map may span), a run holds at most 100,000 steps (5 MB of path, forces and targets) and 100
new searches, a step of 0.1 mm still moves a robot (near the origin: see
:func:`iapf.planners.plan`), and the neighbour queries and the target centring look no further
than 30 m (``rho0 + radius``)."""


def _number(name: str, value: Any) -> float:
    if not is_real(value):  # a Python or NumPy number, not a bool
        raise ArgumentTypeError(f"{name} must be a number, got {_shown(value)}")
    try:
        v = float(value)
    except OverflowError:  # an int past float range (its digits may be too many to print)
        raise ParameterError(
            f"{name} must be finite, got an integer of {int(value).bit_length()} bits"
        ) from None
    if not math.isfinite(v):
        raise ParameterError(f"{name} must be finite, got {value!r}")
    return v


def _shown(value: Any) -> str:
    """``repr(value)``, cut short: an error message is one readable line.

    Examples
    --------
    >>> _shown("off"), _shown(2**63), _shown(10**400)
    ("'off'", '9223372036854775808', 'an integer of 1329 bits')
    """
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 192:
        return f"an integer of {value.bit_length()} bits"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _bound(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) <= 1e7 else f"{x:g}"


def _in_range(name: str, v: float, value: Any) -> None:
    low, high = RANGES[name]
    if not low <= v <= high:
        raise ParameterError(
            f"{name} must lie in [{_bound(low)}, {_bound(high)}], got {_shown(value)}"
        )


def _positive(name: str, value: Any) -> None:
    v = _number(name, value)
    if v <= 0:
        raise ParameterError(f"{name} must be > 0, got {_shown(value)}")
    _in_range(name, v, value)


def _non_negative(name: str, value: Any) -> None:
    v = _number(name, value)
    if v < 0:
        raise ParameterError(f"{name} must be >= 0, got {_shown(value)}")
    _in_range(name, v, value)


def _integer(name: str, value: Any, minimum: int) -> None:
    if not is_integer(value):  # a Python or NumPy integer, not a bool
        raise ArgumentTypeError(f"{name} must be an integer, got {_shown(value)}")
    if value < minimum:
        raise ParameterError(f"{name} must be >= {minimum}, got {_shown(value)}")
    low, high = RANGES[name]
    if value > high:
        raise ParameterError(
            f"{name} must lie in [{_bound(low)}, {_bound(high)}], got {_shown(value)}"
        )


def _boolean(name: str, value: Any) -> None:
    # TOML's true and false (and Python's); "off", "no", "false" or 0 would be silent traps
    if not is_boolean(value):
        raise ArgumentTypeError(f"{name} must be true or false, got {_shown(value)}")


def _choice(name: str, value: Any, choices: tuple[str, ...]) -> None:
    if not isinstance(value, str) or value not in choices:
        hint = did_you_mean(value, choices) if isinstance(value, str) else ""
        raise ParameterError(f"{name} must be one of {choices}, got {_shown(value)}{hint}")


class _Overridable:
    """``with_overrides`` for frozen dataclasses: unknown keys suggest the right name."""

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))  # type: ignore[arg-type]

    def with_overrides(self, overrides: dict[str, Any], *, where: str = "") -> Self:
        """A copy with ``overrides`` applied; unknown keys raise :class:`ParameterError`.

        Examples
        --------
        >>> IAPFConfig().with_overrides({"eta": 4.0}).eta
        4.0
        >>> IAPFConfig().with_overrides({"etta": 4.0})
        Traceback (most recent call last):
        ...
        iapf.errors.ParameterError: unknown parameter 'etta' (did you mean 'eta'?)
        """
        names = self.field_names()
        for key in overrides:
            if key not in names:
                prefix = f"{where}: " if where else ""
                raise ParameterError(f"{prefix}unknown parameter {key!r}{did_you_mean(key, names)}")
        values = dict(overrides)
        for f in fields(self):  # type: ignore[arg-type]
            if f.name in values and isinstance(getattr(self, f.name), float):
                if isinstance(values[f.name], int) and not isinstance(values[f.name], bool):
                    values[f.name] = float(values[f.name])
        return replace(self, **values)  # type: ignore[type-var]


@dataclass(frozen=True)
class Robot(_Overridable):
    """A disc robot moving with a fixed step.

    Attributes
    ----------
    radius : float
        Metres; obstacles are effectively inflated by it (distances are measured from
        the robot's boundary).
    step : float
        Metres moved per iteration, along the resultant force [paper].

    Examples
    --------
    >>> Robot(radius=0.25).with_overrides({"step": 0.2})
    Robot(radius=0.25, step=0.2)
    """

    radius: float = 0.0
    step: float = 0.3

    def __post_init__(self) -> None:
        plain_fields(self)  # np.float32(0.2) is kept as the Python float it holds
        _non_negative("radius", self.radius)
        _positive("step", self.step)


@dataclass(frozen=True)
class APFConfig(_Overridable):
    """Classic artificial potential field (Khatib): attraction plus repulsion.

    Attributes
    ----------
    xi : float
        Attraction gain, ``U_att = xi * rho_g**2 / 2`` [paper: 25].
    eta : float
        Repulsion gain [paper: 8].
    rho0 : float
        Influence distance of an obstacle, metres (paper: not given; 1.5).
    max_iterations : int
        Steps before the run stops with status ``iteration_limit``.
    trap_interval : int or None
        ``t`` of the trap test: every ``t`` steps the position is compared with the one
        ``t`` steps earlier. None: ``3 * ceil(R / step)``.
    trap_radius : float or None
        ``R`` of the trap test, metres. None: ``min(2 * step, rho0 / 2)``.
    goal_tolerance : float or None
        The goal is reached when a step passes within this distance of it, metres.
        None: ``step / 2``.

    Examples
    --------
    >>> cfg = APFConfig(eta=4.0)
    >>> cfg.eta, cfg.tolerance(0.3)
    (4.0, 0.15)
    >>> APFConfig().with_overrides({"etta": 4})
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: unknown parameter 'etta' (did you mean 'eta'?)
    """

    xi: float = 25.0
    eta: float = 8.0
    rho0: float = 1.5
    max_iterations: int = 500
    trap_interval: int | None = None
    trap_radius: float | None = None
    goal_tolerance: float | None = None

    def __post_init__(self) -> None:
        plain_fields(self)
        _positive("xi", self.xi)
        _non_negative("eta", self.eta)
        _positive("rho0", self.rho0)
        _integer("max_iterations", self.max_iterations, 1)
        if self.trap_interval is not None:
            _integer("trap_interval", self.trap_interval, 1)
        if self.trap_radius is not None:
            _positive("trap_radius", self.trap_radius)
        if self.goal_tolerance is not None:
            _positive("goal_tolerance", self.goal_tolerance)

    def tolerance(self, step: float) -> float:
        """Goal tolerance for a robot moving ``step`` metres per iteration."""
        return self.goal_tolerance if self.goal_tolerance is not None else 0.5 * step

    def trap_test(self, step: float) -> tuple[int, float]:
        """``(t, R)`` for a robot moving ``step`` metres per iteration.

        Examples
        --------
        >>> APFConfig().trap_test(0.3)
        (6, 0.6)
        """
        radius = self.trap_radius if self.trap_radius is not None else min(2 * step, self.rho0 / 2)
        interval = (
            self.trap_interval
            if self.trap_interval is not None
            else 3 * max(1, math.ceil(radius / step - 1e-9))  # at least one step to leave R
        )
        return interval, radius


@dataclass(frozen=True)
class IAPFConfig(APFConfig):
    """Improved APF: eq. 1-3, tangential redirection, and A* intermediate targets.

    Attributes
    ----------
    n : float
        Exponent of ``rho_g`` in the improved repulsion (eq. 1) [paper: 2].
    targets : {"global", "on-trap", "none"}
        ``global``: A* turning points from the start [paper §4]; ``on-trap``: A* only
        when a trap is detected [paper §2.3]; ``none``: the improved field alone.
    rho_g_reference : {"target", "goal"}
        What ``rho_g`` in ``rho_g**n`` is measured to once targets are used. ``target``
        (default) keeps the factor bounded by the target spacing; ``goal`` lets it grow to
        ``|X - Xg|**n``, which keeps the robot out of doors and passages far from the goal.
    lookahead : float
        Metres ahead of the robot's progress along the chain of targets at which it is
        attracted: the attraction point slides along the chain (the paper's targets, with
        the switching made continuous), so ``rho_g`` stays at about this distance until the
        last stretch, where it falls to 0 at the goal.
    grid_resolution : float
        Cell size of the A* grid of a shape world, metres.
    clearance_margin : float
        Extra inflation of obstacles for A*, beyond the robot radius, metres.
    heuristic : {"euclidean", "octile"}
        A* heuristic [paper: Euclidean].
    global_planner : {"astar", "jps"}
        The search that yields the targets: A* [paper], or Jump Point Search, which finds a
        path of the same optimal length much faster and whose jump points are the turning
        points.
    max_replans : int
        Trap detections answered by a new A* search before the run gives up (trapped).
    settle_lateral : bool
        Cut the sideways part of a step where it would overshoot the line on which the
        sideways force vanishes (keeps the robot straight in narrow corridors).
    safe_steps : bool
        Shorten a step whose segment, swept by the robot, would touch an obstacle, to the
        longest part of it that keeps clear: the improved method never collides.
    substep : float
        Longest sub-step, metres: a step of the robot follows the field in equal sub-steps
        no longer than this, so that the path does not depend on the step's length.
    redirect_ramp : float
        How an opposing ``F_rep1`` turns to the tangent (see
        :func:`iapf.field.forces.redirect_tangential`): 0 all at once past 90 degrees [paper];
        in (0, 1] by an angle that grows with how directly the obstacle lies ahead, so the
        force does not jump as an obstacle comes abreast.

    Examples
    --------
    >>> cfg = IAPFConfig().with_overrides({"global_planner": "jps", "n": 3})
    >>> cfg.global_planner, cfg.n, cfg.xi
    ('jps', 3.0, 25.0)
    """

    n: float = 2.0
    targets: str = "global"
    rho_g_reference: str = "target"
    lookahead: float = 0.3
    grid_resolution: float = 0.1
    clearance_margin: float = 0.2
    heuristic: str = "euclidean"
    global_planner: str = "astar"
    max_replans: int = 10
    settle_lateral: bool = True
    safe_steps: bool = True
    substep: float = 0.05
    redirect_ramp: float = 1.0

    def __post_init__(self) -> None:
        super().__post_init__()
        _non_negative("n", self.n)
        _choice("targets", self.targets, TARGET_MODES)
        _choice("rho_g_reference", self.rho_g_reference, RHO_G_REFERENCES)
        _positive("lookahead", self.lookahead)
        _positive("substep", self.substep)
        _non_negative("redirect_ramp", self.redirect_ramp)
        _positive("grid_resolution", self.grid_resolution)
        _non_negative("clearance_margin", self.clearance_margin)
        _choice("heuristic", self.heuristic, ("euclidean", "octile"))
        _choice("global_planner", self.global_planner, tuple(SEARCHES))
        _integer("max_replans", self.max_replans, 0)
        _boolean("settle_lateral", self.settle_lateral)
        _boolean("safe_steps", self.safe_steps)
