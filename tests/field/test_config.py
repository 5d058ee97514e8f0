"""Configs validate themselves and name the parameter that is wrong."""

from __future__ import annotations

import numpy as np
import pytest

from iapf import APFConfig, IAPFConfig, ParameterError, Robot, Status


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"xi": 0.0}, "xi must be > 0, got 0.0"),
        ({"eta": -1.0}, "eta must be >= 0, got -1.0"),
        ({"rho0": 0.0}, "rho0 must be > 0, got 0.0"),
        ({"n": -0.5}, "n must be >= 0, got -0.5"),
        ({"max_iterations": 0}, "max_iterations must be >= 1, got 0"),
        ({"trap_interval": 0}, "trap_interval must be >= 1, got 0"),
        ({"trap_radius": -1.0}, "trap_radius must be > 0, got -1.0"),
        ({"xi": float("nan")}, "xi must be finite"),
        ({"eta": "8"}, "eta must be a number, got '8'"),
        ({"targets": "always"}, "targets must be one of"),
        ({"rho_g_reference": "robot"}, "rho_g_reference must be one of"),
        ({"heuristic": "manhattan"}, "heuristic must be one of"),
        ({"grid_resolution": 0.0}, "grid_resolution must be > 0"),
    ],
)
def test_bad_parameters_are_named(kwargs, message):
    with pytest.raises(ParameterError, match=message.replace("(", r"\(")):
        IAPFConfig(**kwargs)


def test_robot_validation():
    with pytest.raises(ParameterError, match="step must be > 0, got 0"):
        Robot(step=0)
    with pytest.raises(ParameterError, match="radius must be >= 0, got -0.1"):
        Robot(radius=-0.1)


def test_paper_defaults():
    cfg = IAPFConfig()
    assert (cfg.xi, cfg.eta, cfg.n) == (25.0, 8.0, 2.0)
    assert cfg.heuristic == "euclidean" and cfg.targets == "global"
    assert cfg.rho_g_reference == "target"


def test_overrides_suggest_names_and_coerce_ints():
    cfg = APFConfig().with_overrides({"eta": 4})
    assert cfg.eta == 4.0 and isinstance(cfg.eta, float)
    hint = r"unknown parameter 'rho_0' \(did you mean 'rho0'\?\)"
    with pytest.raises(ParameterError, match=hint):
        APFConfig().with_overrides({"rho_0": 2.0})
    with pytest.raises(ParameterError, match="file.toml: unknown parameter 'stpe'"):
        Robot().with_overrides({"stpe": 0.2}, where="file.toml")


# -- hostile values: every numeric parameter has a range, checked by name -----------------
from iapf.field.config import RANGES  # noqa: E402


def _make(name: str, value):
    return Robot(**{name: value}) if name in ("radius", "step") else IAPFConfig(**{name: value})


@pytest.mark.parametrize("name", sorted(RANGES))
def test_every_parameter_takes_both_ends_of_its_range(name):
    low, high = RANGES[name]
    for value in (low, high):
        value = int(value) if isinstance(low, int) and isinstance(high, int) else float(value)
        if value == 0 and name not in ("radius", "eta", "n", "clearance_margin", "max_replans"):
            continue  # an open lower end ("> 0")
        _make(name, value)


@pytest.mark.parametrize("name", sorted(RANGES))
def test_every_parameter_refuses_values_past_its_range(name):
    low, high = RANGES[name]
    integral = isinstance(low, int) and isinstance(high, int)
    beyond = [high + 1, high * 10, 2**62] if integral else [high * 1.5, 1e308, high * 1e6]
    for value in beyond:
        with pytest.raises(ParameterError, match=rf"^{name} must lie in \["):
            _make(name, value)
    below = [low - 1, -(2**62)] if integral else [low / 2 if low > 0 else -1e-9, -1e308]
    for value in below:
        with pytest.raises(ParameterError, match=rf"^{name} must (be >|be >=|lie in \[) ?"):
            _make(name, value)
    for value in (float("nan"), float("inf"), -float("inf"), True, "1", None, [1], 10**400):
        if value is None and name in ("trap_interval", "trap_radius", "goal_tolerance"):
            continue  # None: the documented default rule
        with pytest.raises(ParameterError, match=rf"^{name} must (be|lie in)") as err:
            _make(name, value)
        assert len(str(err.value)) < 120  # no 400-digit echo


@pytest.mark.parametrize("value", ["off", "no", "false", "0", 0, 1, "true", None, 2.0, [True]])
def test_settle_lateral_takes_only_true_or_false(value):
    with pytest.raises(ParameterError, match="settle_lateral must be true or false"):
        IAPFConfig(settle_lateral=value)
    assert IAPFConfig(settle_lateral=False).settle_lateral is False


@pytest.mark.parametrize("name", ["targets", "rho_g_reference", "heuristic", "global_planner"])
@pytest.mark.parametrize("value", ["bogus", "", 1, None, ["astar"], True])
def test_choices_refuse_anything_else_by_name(name, value):
    with pytest.raises(ParameterError, match=rf"^{name} must be one of"):
        IAPFConfig(**{name: value})


def test_trap_interval_is_at_least_one_step_of_the_circle():
    # R far below the step (rho0 at its lowest) still gives t = 3, never 0
    assert APFConfig(rho0=1e-3).trap_test(100.0)[0] == 3
    assert APFConfig(trap_radius=1e-6).trap_test(100.0)[0] == 3
    assert APFConfig().trap_test(0.3) == (6, 0.6)  # the default is unchanged


def test_the_trap_test_looks_back_at_least_one_step_for_any_influence_distance():
    # issue 12: a tiny rho0 once made the trap interval 0 (a ZeroDivisionError in the walk);
    # rho0 has a range now, and t is at least 3 steps for every R and step
    from dataclasses import replace

    from iapf import builtin, plan

    for rho0, step in [(1e-3, 2.0), (20.0, 0.01), (1e-3, 1e-3)]:
        interval, radius = APFConfig(rho0=rho0).trap_test(step)
        assert interval >= 3 and radius > 0
    sc = replace(builtin("u-trap"), robot=Robot(step=2.0))
    with pytest.raises(ParameterError, match=r"rho0 must lie in \[0.001, 20\], got 1e-12"):
        plan(sc, "iapf", rho0=1e-12)
    res = plan(sc, "iapf", rho0=1e-3)  # the lowest rho0 plans, and the robot gets there
    assert res.status is Status.REACHED
    np.testing.assert_allclose(res.path[-1], sc.goal)
