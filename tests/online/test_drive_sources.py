"""Where a drive's scenario comes from and which robot drives it (iapf.online.sources):
every built-in name, one reader of scenario files everywhere, one rule for the radius."""

from __future__ import annotations

import json

import pytest

import iapf
from iapf.cli import main
from iapf.errors import ScenarioError
from iapf.experiments import Design
from iapf.experiments.driving import online_problem
from iapf.experiments.suites import parse_suite
from iapf.field.config import Robot
from iapf.online import OnlineScenario, RobotModel
from iapf.online.sources import resolve_scenario
from iapf.scenario import Scenario
from iapf.scenarios import builtin_names
from iapf.world.shapes import ShapeWorld

ONLINE_TOML = """
name = "hall"
[world]
size = [10, 4]
[task]
start = [1, 2, 0.0]
goal = [9, 2]
[robot]
radius = 0.4
v_max = 0.8
[online]
known = "none"
time_limit = 30
[laser]
beams = 90
[[pedestrians]]
kind = "bounce"
start = [5, 1]
velocity = [0.3, 0.2]
"""

# the start is 0.45 m from a wall: a 0.5 m robot does not fit there, a 0.2 m one does
TIGHT_TOML = """
[world]
size = [10, 4]
[task]
start = [0.45, 2]
goal = [9, 2]
[robot]
radius = 0.5
"""


def _cli(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("name", builtin_names())
def test_every_builtin_offline_name_drives(name):
    res = iapf.drive(name, time_limit=0.2)
    assert res.status.value == "timeout" and res.scenario == name
    assert res.robot_radius == 0.0  # the built-in cases' robot is a point


def test_an_unknown_name_lists_both_kinds_of_builtin():
    with pytest.raises(
        ScenarioError,
        match=r"nowhere: no such scenario file, and not a "
        r"built-in scenario \(online: indoor-box.*; offline: gnron",
    ):
        resolve_scenario("nowhere")


def test_the_cli_drives_a_builtin_offline_name(capsys):
    code, out, err = _cli(
        capsys, "drive", "--scenario", "u-trap", "--set", "drive.time_limit=1", "--json"
    )
    assert code == 1, err
    d = json.loads(out)
    assert d["status"] == "timeout" and d["scenario"] == "u-trap" and d["time_s"] == 1.0


# --- one reader of scenario files ----------------------------------------------------------


def test_bench_reads_a_folder_of_online_files_as_drive_does(tmp_path):
    (tmp_path / "hall.toml").write_text(ONLINE_TOML)
    (tmp_path / "n.toml").write_text("pedestrians = 2\n" + ONLINE_TOML.split("[[pedestrians]]")[0])
    problems = parse_suite(str(tmp_path))
    assert [p.name for p in problems] == ["hall", "n"]
    sc, protocol = online_problem(problems[0], {}, {})
    direct = resolve_scenario(tmp_path / "hall.toml")
    assert (sc.robot, sc.known, sc.time_limit, sc.laser.beams) == (direct.robot, "none", 30.0, 90)
    assert sc.robot.radius == 0.4 and sc.robot.v_max == 0.8 and len(sc.people) == 1
    assert sc.start == (1.0, 2.0, 0.0) and protocol.name == "scenario"
    sc_n, _ = online_problem(problems[1], {}, {})
    assert sc_n.random_people == 2
    # planned offline, a file is its true world with its start and goal
    offline = problems[0].scenario()
    assert (offline.start, offline.goal, offline.robot.radius) == ((1.0, 2.0), (9.0, 2.0), 0.4)


def test_bench_run_drive_over_online_files(tmp_path, capsys):
    (tmp_path / "hall.toml").write_text(ONLINE_TOML.replace("time_limit = 30", "time_limit = 0.5"))
    out = tmp_path / "r.parquet"
    code, text, err = _cli(
        capsys,
        "bench",
        "run",
        str(tmp_path / "hall.toml"),
        "--drive",
        "--methods",
        "iapf",
        "--out",
        str(out),
    )
    assert code == 0, err
    table = iapf.experiments.load_records(out)
    row = table.to_pylist()[0]
    assert (row["status"], row["robot_radius"], row["time_s"], row["people"]) == (
        "timeout",
        0.4,
        0.5,
        1,
    )


def test_a_drive_design_checks_each_files_online_tables_up_front(tmp_path):
    bad = ONLINE_TOML.replace("start = [5, 1]", "start = [50, 50]")
    (tmp_path / "bad.toml").write_text(bad)
    with pytest.raises(
        ScenarioError,
        match=r"bad.toml: pedestrians\[0\].start must lie inside the map "
        r"\[0, 10\] x \[0, 4\], got \(50, 50\)",
    ):
        Design(suites=(str(tmp_path),), methods=("iapf",), drive=True).problems()


def test_load_scenario_reads_online_files_as_planning_problems(tmp_path):
    f = tmp_path / "hall.toml"
    f.write_text(ONLINE_TOML)
    sc = iapf.load_scenario(f)
    assert (sc.start, sc.robot.radius) == ((1.0, 2.0), 0.4)
    f.write_text(ONLINE_TOML.replace("beams = 90", "beams = 1"))
    with pytest.raises(iapf.IapfError, match=r"hall.toml: laser.beams must lie in"):
        iapf.load_scenario(f)


# --- one rule for the radius ---------------------------------------------------------------


def test_an_offline_scenarios_robot_drives_at_its_radius():
    w = ShapeWorld((6.0, 4.0))
    # the goal is 0.25 m from the wall: fine for 0.22 m, refused for the default 0.3 m
    sc = Scenario("s", w, (1.0, 2.0), (5.75, 2.0), robot=Robot(radius=0.22))
    res = iapf.drive(sc, time_limit=0.2)
    assert res.robot_radius == 0.22 and res.as_dict()["robot_radius"] == 0.22
    assert OnlineScenario.from_scenario(sc).robot.radius == 0.22
    big = Scenario("s", w, (1.0, 2.0), (5.0, 2.0), robot=Robot(radius=0.6))
    assert iapf.drive(big, time_limit=0.2).robot_radius == 0.6
    # an explicit robot is the override, checked instead of the scenario's
    assert iapf.drive(big, robot=RobotModel(radius=0.1), time_limit=0.2).robot_radius == 0.1


def test_a_file_drives_at_its_radius_whichever_way_it_is_read(tmp_path):
    f = tmp_path / "r.toml"
    f.write_text(ONLINE_TOML.replace("radius = 0.4", "radius = 0.6"))
    assert iapf.drive(str(f), time_limit=0.2).robot_radius == 0.6
    assert iapf.drive(iapf.load_scenario(f), time_limit=0.2).robot_radius == 0.6


def test_the_override_radius_is_the_one_checked(tmp_path, capsys):
    f = tmp_path / "tight.toml"
    f.write_text(TIGHT_TOML)
    with pytest.raises(ScenarioError, match=r"start \(0.45, 2.0\) lies .* robot radius 0.5 "):
        resolve_scenario(f)
    assert resolve_scenario(f, {"radius": 0.2}).robot.radius == 0.2
    assert iapf.drive(str(f), robot=RobotModel(radius=0.2), time_limit=0.2).robot_radius == 0.2
    code, out, err = _cli(
        capsys,
        "drive",
        "--scenario",
        str(f),
        "--robot-radius",
        "0.2",
        "--set",
        "drive.time_limit=0.2",
        "--json",
    )
    assert code == 1 and json.loads(out)["robot_radius"] == 0.2, err
    code, _, err = _cli(capsys, "drive", "--scenario", str(f), "--set", "drive.time_limit=0.2")
    assert code == 2 and "robot radius 0.5 of one" in err


def test_robot_radius_on_a_map_is_checked_for_that_radius(tmp_path, capsys):
    import numpy as np

    from iapf.io.ros import write_ros_map
    from iapf.world.grid import OccupancyGrid

    occ = np.zeros((20, 40), bool)
    occ[:, 0] = True
    write_ros_map(OccupancyGrid(occ, 0.1), tmp_path / "m.yaml")
    # the start is 0.15 m from the wall's cells: 0.1 m fits, the default 0.3 m does not
    args = (
        "drive",
        "--map",
        str(tmp_path / "m.yaml"),
        "--start",
        "0.25,1",
        "--goal",
        "3,1",
        "--set",
        "drive.time_limit=0.2",
        "--out",
        str(tmp_path / "t.csv"),
    )
    code, out, err = _cli(capsys, *args, "--robot-radius", "0.1")
    assert code == 1, err
    rows = (tmp_path / "t.csv").read_text().splitlines()
    assert rows[0].endswith(",step_ms,robot_radius") and rows[1].endswith(",0.1")
    assert "radius 0.1 m" in out
    code, _, err = _cli(capsys, *args)
    assert code == 2 and "robot radius 0.3" in err


def test_the_static_clearance_is_exact_far_from_everything():
    import numpy as np

    w = ShapeWorld((20.0, 20.0))
    sc = OnlineScenario("open", w, w, (10.0, 8.0, np.pi / 2), (10.0, 12.0))
    res = iapf.drive(sc, time_limit=20.0)
    poses = res.trajectory.pose
    # straight up the middle: the walls' distance is linear along each chord, so the
    # smallest over the poses is the smallest over the sweep
    exact = min(float(w.clearance(p[:2])) for p in poses) - 0.3
    assert res.status.value == "reached" and exact > 5.0  # far beyond the robot's 2.3 m
    assert res.measures.min_clearance_static_m == pytest.approx(exact, abs=1e-9)
    assert np.all(np.isfinite(res.trajectory.clearance_static))
    assert res.as_dict()["min_clearance_static_m"] == pytest.approx(exact, abs=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"scenario": None}, r"scenario must be an OnlineScenario, .* got NoneType None"),
        ({"scenario": 42}, r"scenario must be an OnlineScenario, .* got int 42"),
        ({"scenario": {"a": 1}}, r"scenario must be an OnlineScenario, .* got dict"),
        ({"robot": "big"}, r"robot must be a RobotModel \(or a mapping of its fields\), got str"),
        ({"laser": {"beams": 3}}, r"drive: laser must be a Laser or None, got dict"),
        ({"planning": {}}, r"drive: planning must be a PlanningConfig or None, got dict"),
        ({"params": 3}, r"drive: params must be a mapping of parameter names to values"),
        ({"map_every": 0}, r"drive.map_every must lie in \[1, 100000\], got 0"),
        ({"map_every": -1}, r"drive.map_every must lie in \[1, 100000\], got -1"),
        ({"map_every": 1.5}, r"drive.map_every must be an integer in \[1, 100000\], got 1.5"),
        ({"record": "yes"}, r"drive: record must be True or False, got 'yes'"),
        ({"controller": 3}, r"controller must be one of \('iapf', .*\), got 3"),
    ],
)
def test_a_wrong_argument_is_an_iapf_error_naming_it(kwargs, message):
    kwargs = {"scenario": "corridor-people", **kwargs}
    with pytest.raises(iapf.IapfError, match=message):
        iapf.drive(kwargs.pop("scenario"), kwargs.pop("controller", "iapf"), **kwargs)


def test_numpy_scalars_are_numbers_online():
    import numpy as np

    from iapf.online import Laser

    laser = Laser(beams=np.int64(100), fov=np.float32(3.0))
    assert (laser.beams, type(laser.beams)) == (100, int)
    res = iapf.drive(
        "corridor-people",
        pedestrians=np.int64(2),
        seed=np.int64(3),
        laser=laser,
        time_limit=np.float64(0.5),
        rate=np.int32(20),
        map_every=np.int64(2),
        record=np.bool_(True),
    )
    assert res.trajectory.people.shape[1] == 2 and res.trajectory.scans.shape[1] == 100
    assert res.trajectory.map_every == 2
    assert RobotModel(radius=np.float32(0.25)).radius == 0.25
    with pytest.raises(iapf.IapfError, match=r"laser.beams must be an integer in .* got np.True_"):
        Laser(beams=np.bool_(True))


def test_online_builtin_names_a_wrong_name_of_any_type():
    from iapf.online import online_builtin

    for name in ("lab", ["lab-crowd"], 3):
        with pytest.raises(ScenarioError, match=r"unknown online scenario .*; choose one of"):
            online_builtin(name)


def test_a_grids_robot_radius_is_the_one_bench_checks(tmp_path):
    f = tmp_path / "tight.toml"
    f.write_text(TIGHT_TOML)
    (problem,) = parse_suite(str(f))  # planned offline, 0.5 m is its robot
    sc, _ = online_problem(problem, {"radius": 0.2, "v_max": 1}, {})
    assert (sc.robot.radius, sc.robot.v_max) == (0.2, 1.0)
    with pytest.raises(ScenarioError, match=r"robot radius 0.5 of one"):
        online_problem(problem, {}, {})
    (u,) = parse_suite("builtin:u-trap")
    assert online_problem(u, {"radius": 0.25}, {})[0].robot.radius == 0.25
    assert online_problem(u, {}, {})[0].robot.radius == 0.0
