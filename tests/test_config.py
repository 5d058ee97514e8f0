"""Configs validate themselves and name the parameter that is wrong."""

from __future__ import annotations

import pytest

from iapf import APFConfig, IAPFConfig, ParameterError, Robot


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
