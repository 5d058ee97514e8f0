"""Scenario files (SPEC §5): loading, round trips, and errors that name the key."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

import iapf
from iapf.io.scenario_toml import read_scenario, scenario_to_toml

SPEC_EXAMPLE = """
name = "u-trap"
[world]
size = [20.0, 20.0]
rectangles = [[8.0, 6.0, 9.0, 14.0]]
polygons = [[[1.0, 1.0], [2.0, 1.0], [1.5, 2.0]]]
[task]
start = [3.0, 10.0]
goal = [17.0, 10.0]
[robot]
radius = 0.0
step = 0.3
[planner]
xi = 25.0
eta = 8.0
rho0 = 1.5
n = 2
max_iterations = 400
"""


def _write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def test_spec_example_loads_and_plans(tmp_path):
    sc = iapf.load_scenario(_write(tmp_path, SPEC_EXAMPLE))
    assert sc.name == "u-trap" and sc.goal == (17.0, 10.0)
    assert sc.world.rectangles == ((8.0, 6.0, 9.0, 14.0),)
    assert sc.world.polygons[0].tolist() == [[1.0, 1.0], [2.0, 1.0], [1.5, 2.0]]
    assert sc.planner["max_iterations"] == 400
    res = iapf.plan(sc, "iapf")
    assert res.config.max_iterations == 400 and res.config.n == 2.0
    assert res.status is iapf.Status.REACHED


def test_builtin_round_trip(tmp_path):
    for name in iapf.builtin_names():
        sc = iapf.builtin(name)
        back = read_scenario(_write(tmp_path, scenario_to_toml(sc), f"{name}.toml"))
        assert back.world.rectangles == sc.world.rectangles
        assert (back.start, back.goal, back.robot) == (sc.start, sc.goal, sc.robot)
        assert dict(back.planner) == dict(sc.planner)
        assert np.array_equal(iapf.plan(back, "iapf").path, iapf.plan(sc, "iapf").path)


def test_movingai_map_world(tmp_path):
    (tmp_path / "m.map").write_text("type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n")
    sc = iapf.load_scenario(
        _write(
            tmp_path,
            """
        [world]
        map = "m.map"
        resolution = 0.5
        [task]
        start = [0.25, 0.25]
        goal = [1.75, 1.25]
    """,
        )
    )
    assert isinstance(sc.world, iapf.GridWorld)
    assert sc.world.bounds == (0.0, 0.0, 2.0, 1.5)


@pytest.mark.parametrize(
    "text,message",
    [
        ("[world]\nsize = [10, 10]\n[task]\nstart = [1, 1]\n", r"\[task\] lacks goal"),
        ("[task]\nstart = [1, 1]\ngoal = [2, 2]\n", r"missing the \[world\] table"),
        (
            "[world]\nsize = [10, 10]\nrectangle = []\n[task]\nstart = [1, 1]\ngoal = [2, 2]\n",
            r"unknown key \[world\] 'rectangle' \(did you mean 'rectangles'\?\)",
        ),
        (
            "[world]\nsize = [10, 10]\n[task]\nstart = [1, 1]\ngoal = [2, 2]\n"
            "[planner]\netaa = 1\n",
            r"unknown key \[planner\] 'etaa' \(did you mean 'eta'\?\)",
        ),
        (
            "[world]\nsize = [10, 10]\n[task]\nstart = [1, 1]\ngoal = [2, 2]\n"
            "[planner]\nrho0 = -1\n",
            "rho0 must be > 0, got -1",
        ),
        (
            "[world]\nsize = [10, 10]\n[task]\nstart = [11, 1]\ngoal = [2, 2]\n",
            r"start \(11.0, 1.0\) lies outside the map",
        ),
        (
            "[world]\nsize = [10, -1]\n[task]\nstart = [1, 1]\ngoal = [2, 2]\n",
            "size must be two numbers > 0",
        ),
        (
            "[world]\nsize = [10, 10]\nrectangles = [[3, 3, 2, 4]]\n[task]\nstart = [1, 1]\n"
            "goal = [2, 2]\n",
            "rectangle 0 must have xmax > xmin",
        ),
        (
            "[world]\nsize = [10, 10]\n[task]\nstart = [1, nan]\ngoal = [2, 2]\n",
            "start must be two finite numbers",
        ),
        ("[world\nsize = [10, 10]\n", "not valid TOML"),
        (
            '[world]\nmap = "floor.png"\n[task]\nstart = [1, 1]\ngoal = [2, 2]\n',
            "unsupported map format '.png'",
        ),
    ],
)
def test_bad_files_name_the_file_and_the_key(tmp_path, text, message):
    path = _write(tmp_path, text)
    with pytest.raises(iapf.IapfError, match=message) as err:
        read_scenario(path)
    assert str(path) in str(err.value)


def test_missing_file_and_unknown_builtin():
    with pytest.raises(iapf.ScenarioError, match="cannot read"):
        iapf.load_scenario("/nonexistent/x.toml")
    with pytest.raises(iapf.ScenarioError, match="not a built-in scenario"):
        iapf.load_scenario("u-trapp")
