"""The config a plan is built with: kept by planner and overrides, never mixed up."""

import math

import pytest

from iapf.errors import ParameterError
from iapf.field.config import APFConfig, IAPFConfig
from iapf.planners import PLANNERS, Planner, default_config, register_planner, unregister_planner


def test_the_same_overrides_give_the_same_config_and_others_another():
    a = default_config("iapf", {"eta": 4.0, "max_iterations": 130})
    assert default_config("iapf", {"eta": 4.0, "max_iterations": 130}) is a
    assert a.eta == 4.0 and a.max_iterations == 130
    assert default_config("iapf", {"eta": 5.0, "max_iterations": 130}).eta == 5.0
    assert default_config("iapf") == IAPFConfig() and default_config("apf") == APFConfig()


def test_values_equal_as_numbers_but_of_another_type_or_sign_are_told_apart():
    assert isinstance(default_config("iapf", {"eta": 4}).eta, float)
    zero = default_config("iapf", {"clearance_margin": 0.0}).clearance_margin
    minus = default_config("iapf", {"clearance_margin": -0.0}).clearance_margin
    assert math.copysign(1.0, zero) == 1.0 and math.copysign(1.0, minus) == -1.0
    with pytest.raises(ParameterError, match="max_replans"):
        default_config("iapf", {"max_replans": True})
    assert default_config("iapf", {"max_replans": 1}).max_replans == 1
    with pytest.raises(ParameterError, match="max_replans"):
        default_config("iapf", {"max_replans": True})  # an error every time, never kept


def test_a_bad_override_is_refused_every_time():
    for _ in range(2):
        with pytest.raises(ParameterError, match="unknown parameter 'etta'"):
            default_config("iapf", {"etta": 4.0})
        with pytest.raises(ParameterError, match="global_planner"):
            default_config("apf", {"global_planner": "bogus"})


def test_a_planner_registered_again_under_its_name_gets_its_own_config():
    class Slow(IAPFConfig):
        pass

    register_planner(Planner("tmp", "Tmp", IAPFConfig, PLANNERS["iapf"].run, "a copy"))
    try:
        assert type(default_config("tmp", {"eta": 2.0})) is IAPFConfig
        unregister_planner("tmp")
        register_planner(Planner("tmp", "Tmp", Slow, PLANNERS["iapf"].run, "another"))
        assert type(default_config("tmp", {"eta": 2.0})) is Slow
    finally:
        unregister_planner("tmp")
