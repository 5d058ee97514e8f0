"""Every online parameter has a range: a value outside is one ParameterError naming the
key (exit 2 on the command line), both ends of each range still drive."""

import math
import re
from dataclasses import fields

import pytest

from iapf.cli import main
from iapf.errors import ParameterError, ScenarioError
from iapf.experiments import Design
from iapf.experiments.suites import parse_suite
from iapf.online.controllers import CONTROLLERS, make_controller
from iapf.online.controllers.base import GoalChecker
from iapf.online.drive import drive
from iapf.online.laser import Laser
from iapf.online.pedestrians import random_pedestrians
from iapf.online.planning import PlanningConfig
from iapf.online.ranges import DRIVE_RANGES, Range
from iapf.online.robot import RobotModel
from iapf.online.scenarios import OnlineScenario
from iapf.world.shapes import ShapeWorld

HOSTILE = [
    (["--set", "robot.v_max=1e308"], "robot.v_max must lie in (0, 10] m/s"),
    (["--set", "drive.time_limit=1e308"], "drive.time_limit must lie in (0, 3600] s"),
    (["--set", "drive.rate=1e-9"], "drive.rate must lie in [1, 1000] Hz"),
    (["--seed", "99999999999999999999999"], "seed must lie in [0, 2^63)"),
    (["--seed", "-1"], "seed must lie in [0, 2^63)"),
    (["--set", "cluster_gap=0"], "cluster_gap must lie in [0.01, 10] m"),
    (["--set", "decel=1e-300"], "decel must lie in [0.001, 1]"),
    (["--controller", "rpp", "--set", "cost_scaling_dist=0"], "cost_scaling_dist must lie in"),
    (["--controller", "dwa", "--set", "sim_time=1e308"], "sim_time must lie in [0.001, 10] s"),
    (["--set", "laser.beams=1000000000"], "laser.beams must lie in [2, 10000]"),
    (["--pedestrians", "1000000000"], "pedestrians must lie in [0, 200]"),
    (["--set", "target_spacing=1e-300"], "target_spacing must lie in [0.01, 100] m"),
    (["--controller", "dwa", "--set", "sim_dt=1e-9"], "sim_dt must lie in [0.001, 1] s"),
    (["--controller", "dwa", "--set", "v_samples=100000"], "v_samples must lie in [2, 200]"),
    (
        ["--controller", "dwa", "--set", "v_samples=200", "--set", "sim_dt=1e-3"],
        "v_samples * w_samples * sim_time / sim_dt must be <= 1000000",
    ),
    (
        ["--controller", "dwa", "--set", "robot.v_max=10", "--set", "sim_time=10"],
        "sim_time * robot.v_max must be <= 20 m",
    ),
    (
        ["--set", "robot.v_max=0.1", "--set", "drive.time_limit=100000", "--animate", "x.gif"],
        "drive.time_limit must lie in (0, 3600] s",
    ),
    (
        ["--set", "drive.time_limit=3600", "--set", "drive.rate=1000"],
        "drive.time_limit * drive.rate must be <= 100000 control steps",
    ),
    (
        ["--set", "drive.time_limit=3600", "--animate", "x.gif"],
        "a recorded drive (animation, bag) keeps every scan",
    ),
    (["--set", "drive.goal_tolerance=0"], "drive.goal_tolerance must lie in (0, 10] m"),
    (["--set", "laser.fov=nan"], "laser.fov must lie in (0, 2 pi] rad, got nan"),
    (["--set", "laser.range_max=1e9"], "laser.range_max must lie in (0, 100] m"),
    (["--set", "planning.confirm_steps=10000000"], "planning.confirm_steps must lie in"),
    (["--set", "planning.horizon=inf"], "planning.horizon must lie in [0, 100] m"),
]


@pytest.mark.parametrize("args, message", HOSTILE)
def test_hostile_drive_values_are_one_error_line(capsys, tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    code = main(["drive", "--scenario", "indoor-box", *args])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert err[0].startswith("iapf: error: ") and message in err[0], err[0]


@pytest.mark.parametrize(
    "grid, message",
    [
        ({"robot.v_max": [1.0, 1e308]}, "--grid: robot.v_max must lie in (0, 10] m/s"),
        ({"laser.beams": [1000000000]}, "--grid: laser.beams must lie in [2, 10000]"),
        ({"cluster_gap": [0.3, 0]}, "--grid: cluster_gap must lie in [0.01, 10] m"),
        ({"laser.fov": [math.nan]}, "--grid: laser.fov must lie in (0, 2 pi] rad, got nan"),
        (
            {k: list(range(1, 101)) for k in ("eta", "xi", "rho0")},
            "1e+06 parameter sets, over the limit of 10000",
        ),
    ],
)
def test_drive_designs_refuse_every_bad_value_up_front(grid, message):
    with pytest.raises(ParameterError, match=re.escape(message)):
        Design(("builtin",), methods=("iapf",), grid=grid, drive=True)


def test_floors_refuse_more_people_than_they_hold():
    assert parse_suite("floors:seeds=0-1,people=50")[0].people == 50
    with pytest.raises(ParameterError, match=r"people is at most 50 on a 20 x 20 m floor"):
        parse_suite("floors:seeds=0-1,people=500")
    with pytest.raises(ParameterError, match=r"people is at most 200 on a 60 x 60 m floor"):
        parse_suite("floors:seeds=0,people=201,size=60x60")


def test_a_scenario_refuses_a_bool_time_limit_and_too_many_people():
    w = ShapeWorld((10.0, 10.0))
    with pytest.raises(ScenarioError, match=r"time_limit must be a number in \(0, 3600\] s"):
        OnlineScenario("s", w, w, (1.0, 1.0, 0.0), (9.0, 9.0), time_limit=True)
    with pytest.raises(ScenarioError, match=r"pedestrians must lie in \[0, 200\]"):
        OnlineScenario("s", w, w, (1.0, 1.0, 0.0), (9.0, 9.0), random_people=10**9)
    with pytest.raises(ParameterError, match=r"pedestrians must lie in \[0, 200\]"):
        random_pedestrians(w.arrays, (0, 0, 10, 10), 10**9, 0)


def test_every_number_has_a_range_and_the_defaults_lie_inside():
    tables = [RobotModel, Laser, PlanningConfig, GoalChecker]
    tables += [type(make_controller(c, RobotModel(), 0.05).params) for c in CONTROLLERS]  # type: ignore[attr-defined]
    for cls in tables:
        default = cls()
        for f in fields(cls):
            v = getattr(default, f.name)
            if isinstance(v, int | float) and not isinstance(v, bool):
                r = cls.RANGES[f.name]
                assert r.low <= v <= r.high, (cls.__name__, f.name)
    assert set(DRIVE_RANGES) == {
        "rate",
        "time_limit",
        "goal_tolerance",
        "seed",
        "pedestrians",
        "map_every",
    }


# --- both ends of every range drive -------------------------------------------------------

ROOM = OnlineScenario(
    "room", ShapeWorld((60.0, 40.0)), ShapeWorld((60.0, 40.0)), (20.0, 20.0, 0.0), (40.0, 20.0)
)
# values a range's end needs of the others (the cross checks: sim_dt <= sim_time, ...)
COMPANIONS = {
    ("robot", "v_min", "low"): {"v_max": 10.0},
    ("laser", "range_min", "high"): {"range_max": 100.0},
    ("laser", "range_max", "low"): {"range_min": 0.0},
    ("dwa", "sim_time", "low"): {"sim_dt": 1e-3},
    ("mppi", "batch_size", "high"): {"time_steps": 25},
    ("mppi", "time_steps", "high"): {"batch_size": 1250},
    ("robot", "footprint_padding", "low"): {"footprint": ((0.1, 0.1), (-0.1, 0.1), (0.0, -0.1))},
    ("robot", "footprint_padding", "high"): {
        "footprint": ((0.01, 0.01), (-0.01, 0.01), (-0.01, -0.01), (0.01, -0.01))
    },
}
# ... and of the drive (mppi's model_dt is at least the control period, as Nav2's)
DRIVE_COMPANIONS = {("mppi", "model_dt", "low"): {"rate": 1000.0}}


def _ends(r: Range) -> list[tuple[str, float]]:
    """The ends of ``r`` (an open end: a value just inside)."""
    span = r.high - r.low
    low = r.low + (1 if r.integer else 1e-6 * span) if r.low_open else r.low
    high = r.high - (1 if r.integer else 1e-6 * span) if r.high_open else r.high
    if r.integer:
        return [("low", int(low)), ("high", int(high))]
    return [("low", float(low)), ("high", float(high))]


def _cases():
    out = []
    for table, cls in (("robot", RobotModel), ("laser", Laser), ("planning", PlanningConfig)):
        for name, r in cls.RANGES.items():
            for end, v in _ends(r):
                if table == "laser" and name == "range_min" and end == "high":
                    v = 99.0  # below range_max's end
                out.append((table, name, end, v))
    for c in CONTROLLERS:
        for name, r in type(make_controller(c, RobotModel(), 0.05).params).RANGES.items():  # type: ignore[attr-defined]
            out.extend((c, name, end, v) for end, v in _ends(r))
    for name, r in DRIVE_RANGES.items():
        out.extend(("drive", name, end, v) for end, v in _ends(r))
    return out


@pytest.mark.parametrize("table, name, end, value", _cases())
def test_both_ends_of_each_range_drive(table, name, end, value):
    values = {name: value, **COMPANIONS.get((table, name, end), {})}
    kwargs = {"time_limit": 0.5, **DRIVE_COMPANIONS.get((table, name, end), {})}
    controller = table if table in CONTROLLERS else "iapf"
    if table == "robot":
        kwargs["robot"] = RobotModel(**values)
    elif table == "laser":
        kwargs["laser"] = Laser(**values)
    elif table == "planning":
        kwargs["planning"] = PlanningConfig(**values)
    elif table == "drive":
        kwargs.update(values)
    else:
        kwargs["params"] = values
    res = drive(ROOM, controller, **kwargs)
    assert res.status.value in ("reached", "timeout"), (res.status, res.collided_with)
