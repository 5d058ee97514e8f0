"""The offline Python API and argument types: a wrong type is an IapfError naming the argument
(never an AttributeError from deep inside), and a NumPy scalar is as good as a Python number.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import iapf
from iapf.checks import as_boolean, as_integer, as_path, as_real, shown
from iapf.errors import ArgumentTypeError, IapfError
from iapf.io.maps import read_any_map
from iapf.io.movingai import read_map
from iapf.io.ros import read_ros_map, write_ros_map
from iapf.world.grid import OccupancyGrid

FREE = np.zeros((6, 6), dtype=bool)
GRID = OccupancyGrid(FREE, 1.0, (0.0, 0.0))
WORLD = iapf.GridWorld(GRID)

WRONG: list[tuple[str, Callable[[], Any], str]] = [
    ("plan(None)", lambda: iapf.plan(None), r"scenario must be a Scenario .*, got None"),
    ("plan(42)", lambda: iapf.plan(42), r"scenario must be a Scenario .*, got 42"),
    (
        "plan(method=list)",
        lambda: iapf.plan(iapf.load_scenario("wall"), ["iapf"]),
        r"method must be one of \('apf', 'iapf', 'astar'\), got \['iapf'\]",
    ),
    ("GridWorld(array)", lambda: iapf.GridWorld(FREE), r"grid must be an OccupancyGrid .*array"),
    ("GridWorld(None)", lambda: iapf.GridWorld(None), r"grid must be an OccupancyGrid .*None"),
    ("Robot(radius=str)", lambda: iapf.Robot(radius="0.2"), r"radius must be a number, got '0.2'"),
    ("Robot(step=True)", lambda: iapf.Robot(step=True), r"step must be a number, got True"),
    (
        "IAPFConfig(max_iterations=50.0)",
        lambda: iapf.IAPFConfig(max_iterations=50.0),
        r"max_iterations must be an integer, got 50.0",
    ),
    (
        "IAPFConfig(safe_steps=1)",
        lambda: iapf.IAPFConfig(safe_steps=1),
        r"safe_steps must be true or false, got 1",
    ),
    (
        "OccupancyGrid(resolution=str)",
        lambda: OccupancyGrid(FREE, "0.5", (0.0, 0.0)),
        r"resolution must be a number, got '0.5'",
    ),
    (
        "OccupancyGrid(origin=None)",
        lambda: OccupancyGrid(FREE, 0.5, None),
        r"origin must be \(x, y\), two numbers, got None",
    ),
    (
        "Scenario(world=None)",
        lambda: iapf.Scenario("s", None, (1.5, 1.5), (4.5, 4.5)),
        r"world must be a World \(iapf.ShapeWorld or iapf.GridWorld\), got None",
    ),
    (
        "Scenario(robot=0.2)",
        lambda: iapf.Scenario("s", WORLD, (1.5, 1.5), (4.5, 4.5), robot=0.2),
        r"robot must be a Robot .*, got 0.2",
    ),
    (
        "Scenario(planner=3)",
        lambda: iapf.Scenario("s", WORLD, (1.5, 1.5), (4.5, 4.5), planner=3),
        r"planner must be a mapping of parameter overrides, got 3",
    ),
    ("load_scenario(3)", lambda: iapf.load_scenario(3), r"source must be a file path .*got 3"),
    ("load_scenario(None)", lambda: iapf.load_scenario(None), r"source must be a file path"),
    (
        "load_scenario('')",
        lambda: iapf.load_scenario(""),
        r"^source must be a file path or a built-in scenario's name, got an empty one$",
    ),
    (
        "drive('')",
        lambda: iapf.drive(""),
        r"^scenario must be a built-in name or a TOML file, got an empty one$",
    ),
    ("read_any_map('')", lambda: read_any_map(""), r"^path must be a file path, got ''$"),
    ("read_ros_map('')", lambda: read_ros_map(""), r"^yaml_path must be a file path, got ''$"),
    ("read_any_map(3)", lambda: read_any_map(3), r"path must be a file path .*got 3"),
    ("read_ros_map(None)", lambda: read_ros_map(None), r"yaml_path must be a file path"),
    ("read_map(b'x')", lambda: read_map(b"x.map"), r"path must be a file path .*b'x.map'"),
    (
        "write_ros_map(array)",
        lambda: write_ros_map(FREE, "m.yaml"),
        r"grid must be an OccupancyGrid, got an array of shape \(6, 6\)",
    ),
    (
        "rc_to_xy(None)",
        lambda: iapf.rc_to_xy(None, 1.0, (0, 0), 6),
        r"rc must be pairs of numbers",
    ),
    ("xy_to_rc(rows=2.0)", lambda: iapf.xy_to_rc((1, 1), 1.0, (0, 0), 2.0), r"rows must be an int"),
    ("astar(None)", lambda: iapf.astar(None, (0, 0), (5, 5)), r"occupied must be a 2-D bool array"),
    (
        "GridSearch(grid)",
        lambda: iapf.GridSearch(GRID),
        r"occupied must be a 2-D bool array, got OccupancyGrid",
    ),
    (
        "OccupancyGrid(None)",
        lambda: OccupancyGrid(None, 1.0, (0, 0)),
        r"occupied must be a 2-D bool array, got None",
    ),
    (
        "ShapeWorld.occupancy(str)",
        lambda: iapf.builtin("wall").world.occupancy("0.1", 0.0),
        r"resolution must be a number, got '0.1'",
    ),
    ("path_cost(None)", lambda: iapf.path_cost(None), r"cells must be \(row, col\) pairs"),
    ("turning_points(floats)", lambda: iapf.turning_points([[0.5, 1]]), r"cells must be \(row"),
    ("astar(start=None)", lambda: iapf.astar(FREE, None, (5, 5)), r"start must be a \(row, col\)"),
    ("jps(goal=str)", lambda: iapf.jps(FREE, (0, 0), "ab"), r"goal must be a \(row, col\) pair"),
]


@pytest.mark.parametrize(("label", "call", "message"), WRONG, ids=[w[0] for w in WRONG])
def test_a_wrong_type_is_an_iapf_error_naming_the_argument(label, call, message):
    with pytest.raises(IapfError, match=message):
        call()


def test_type_errors_are_also_type_errors():
    for call in (
        lambda: iapf.plan(None),
        lambda: iapf.GridWorld(FREE),
        lambda: iapf.Robot(radius="a"),
    ):
        with pytest.raises(TypeError):
            call()
        with pytest.raises(ValueError):  # every IapfError is one
            call()


def test_numpy_scalars_are_taken_wherever_python_numbers_are():
    scenario = iapf.load_scenario("wall")
    plain = iapf.plan(scenario, "iapf", eta=4.0, max_iterations=50)
    numpy = iapf.plan(scenario, "iapf", eta=np.float32(4), max_iterations=np.int64(50))
    np.testing.assert_array_equal(numpy.path, plain.path)
    assert numpy.status is plain.status
    config = iapf.IAPFConfig(eta=np.float32(4), max_iterations=np.int64(50), safe_steps=np.True_)
    assert (type(config.eta), type(config.max_iterations), type(config.safe_steps)) == (
        float,
        int,
        bool,
    )
    assert iapf.Robot(radius=np.float32(0.25)) == iapf.Robot(radius=0.25)
    grid = OccupancyGrid(FREE, np.float32(0.5), (np.int64(1), np.float64(2)))
    assert (grid.resolution, grid.origin) == (0.5, (1.0, 2.0))
    s = iapf.Scenario("s", WORLD, (np.float32(1.5), np.int32(1)), np.array([4.5, 4.5]))
    assert s.start == (1.5, 1.0)
    shapes = iapf.ShapeWorld((np.float32(5), np.int64(5)), [(np.float32(1), 1, 2, 2)])
    assert shapes.bounds == (0.0, 0.0, 5.0, 5.0)
    raster = shapes.occupancy(np.float32(0.5), np.int64(0))
    assert raster.resolution == 0.5 and int(raster.occupied.sum()) == 4
    path = iapf.astar(FREE, (np.int64(0), np.int8(0)), np.array([5, 5]))
    assert path.cost == pytest.approx(5 * np.sqrt(2))
    assert iapf.rc_to_xy(np.array([5, 0]), np.float32(1), (0, 0), np.int64(6)).tolist() == [
        0.5,
        0.5,
    ]


def test_the_shared_checks():
    assert as_real("x", np.float16(0.5)) == 0.5 and type(as_real("x", np.int8(3))) is float
    assert as_integer("n", np.uint16(7)) == 7 and as_boolean("b", np.False_) is False
    assert as_path("p", "a/b.yaml").name == "b.yaml"
    for call, message in (
        (lambda: as_real("x", np.True_), "x must be a number, got True"),
        (lambda: as_integer("n", np.float64(2)), "n must be an integer, got 2.0"),
        (lambda: as_boolean("b", 0), "b must be true or false, got 0"),
        (lambda: as_path("p", "a\x00b"), "p must be a file path, got one holding a NUL byte"),
    ):
        with pytest.raises(ArgumentTypeError, match=re.escape(message)):
            call()
    with pytest.raises(IapfError, match="x must be finite, got nan") as err:
        as_real("x", float("nan"))  # a number, of no use: a ParameterError, no TypeError
    assert not isinstance(err.value, TypeError)
    assert shown(b"x") == "b'x' (bytes)"
    assert shown(np.arange(3)).startswith("an array of shape (3,)")
