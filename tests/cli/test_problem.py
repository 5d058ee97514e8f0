"""The command line on real maps and the figure commands: show, field, animate; --set."""

from __future__ import annotations

import json

import numpy as np
import pytest

from iapf.cli import main
from iapf.cli.problem import parse_set
from iapf.errors import ParameterError
from iapf.io.ros import write_ros_map
from iapf.world.grid import OccupancyGrid


@pytest.fixture
def ros_map(tmp_path):
    """A ROS map (YAML + PGM) with a non-zero origin: a 10 x 6 m room with a wall."""
    occ = np.zeros((60, 100), bool)
    occ[[0, -1], :] = True
    occ[:, [0, -1]] = True
    occ[10:60, 48:52] = True  # a wall from the bottom, a gap at the top
    grid = OccupancyGrid(occ, resolution=0.1, origin=(-3.0, 2.0))
    return write_ros_map(grid, tmp_path / "room.yaml")


def test_set_parses_toml_values_and_tables():
    planner, robot = parse_set(
        ["eta=4", "robot.step=0.2", "targets=on-trap", 'global_planner="jps"', "planner.n=3"]
    )
    assert planner == {"eta": 4, "targets": "on-trap", "global_planner": "jps", "n": 3}
    assert robot == {"step": 0.2}
    with pytest.raises(ParameterError, match="--set needs KEY=VALUE"):
        parse_set(["eta"])
    with pytest.raises(ParameterError, match="the table must be planner or robot"):
        parse_set(["world.size=3"])


def test_set_overrides_reach_the_planner(capsys):
    assert main(["plan", "--scenario", "u-trap", "--set", "max_iterations=7", "--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "iteration_limit" and data["steps"] == 7


def test_set_unknown_key_is_bad_input(capsys):
    assert main(["plan", "--scenario", "u-trap", "--set", "etta=4"]) == 2
    assert "unknown parameter 'etta' (did you mean 'eta'?)" in capsys.readouterr().err


def test_plan_on_a_ros_map_in_world_coordinates(ros_map, tmp_path, capsys):
    # start left of the wall, goal right of it: the way is through the gap at the top
    out = tmp_path / "path.yaml"
    code = main(
        [
            "plan",
            "--map",
            str(ros_map),
            "--start=-1.5,3.0",
            "--goal",
            "4.0,3.0",
            "--robot-radius",
            "0.2",
            "--out",
            str(out),
            "--json",
        ]
    )
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["status"] == "reached"
    path = np.array(data["path"])
    assert path[0].tolist() == [-1.5, 3.0] and path[-1].tolist() == [4.0, 3.0]
    assert path[:, 1].max() > 7.0  # through the gap near the top (y from 2 to 8)
    assert out.exists()


def test_start_inside_an_obstacle_of_a_map_names_the_point(ros_map, capsys):
    code = main(["plan", "--map", str(ros_map), "--start", "1.95,4.0", "--goal", "4.0,3.0"])
    assert code == 2
    assert "start (1.95, 4.0) lies inside an obstacle" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["show", "field"])
def test_figure_commands(command, tmp_path, capsys):
    out = tmp_path / f"{command}.png"
    assert main([command, "--scenario", "gnron", "--out", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["figure"] == str(out)
    assert out.stat().st_size > 10_000


def test_animate_writes_a_gif(tmp_path, capsys):
    out = tmp_path / "run.gif"
    assert main(["animate", "--scenario", "gnron", "--out", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "reached" and out.stat().st_size > 10_000


def test_show_on_a_ros_map(ros_map, tmp_path, capsys):
    out = tmp_path / "map.png"
    assert (
        main(
            [
                "show",
                "--map",
                str(ros_map),
                "--start=-1.5,3.0",
                "--goal",
                "4.0,3.0",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert out.exists()


def test_export_a_scenario_to_ros_and_plan_on_it(tmp_path, capsys):
    out = tmp_path / "indoor.yaml"
    assert (
        main(["export", "--scenario", "indoor", "--resolution", "0.1", "--out", str(out), "--json"])
        == 0
    )
    meta = json.loads(capsys.readouterr().out)
    assert meta["shape"] == [300, 300] and meta["origin"] == [0.0, 0.0]
    assert (tmp_path / "indoor.pgm").exists()
    code = main(["plan", "--map", str(out), "--start", "1.5,28.3", "--goal", "19.5,6.5", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["status"] == "reached"


def test_progress_is_off_when_stderr_is_not_a_terminal():
    from iapf.cli.problem import progress_bar

    items = [1, 2, 3]
    assert progress_bar(items, 3, "x") is items  # pytest captures stderr: not a terminal


def test_unwritable_output_is_one_line_and_exit_2(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    code = main(["plan", "--scenario", "gnron", "--out", str(blocker / "sub" / "p.csv")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("iapf: error: ")
    assert "Traceback" not in err[0]


@pytest.mark.parametrize(("command", "out"), [("plan", []), ("animate", ["--out", "u.gif"])])
def test_a_goal_inside_an_obstacle_of_a_scenario_file_names_the_file(
    command, out, tmp_path, capsys
):
    path = tmp_path / "room.toml"
    path.write_text(
        "[world]\nsize = [10.0, 8.0]\nrectangles = [[4.0, 3.5, 5.5, 5.0]]\n"
        "[task]\nstart = [1.5, 2.0]\ngoal = [4.5, 4.0]\n"
    )
    code = main([command, "--scenario", str(path), *out])
    assert code == 2
    assert capsys.readouterr().err == (
        f"iapf: error: {path}: goal (4.5, 4.0) lies inside an obstacle or within the robot "
        "radius 0.0 of one\n"
    )
    # a point of --goal is the option's: no file is named
    code = main([command, "--scenario", str(path), "--goal", "5,4", *out])
    assert code == 2
    assert capsys.readouterr().err == (
        "iapf: error: goal (5.0, 4.0) lies inside an obstacle or within the robot radius 0.0 "
        "of one\n"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["room.toml"]
