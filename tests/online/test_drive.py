"""Driving closed loop: the built-in scenarios, replanning, statuses (iapf.online.drive)."""

import json

import numpy as np
import pytest

import iapf
from iapf.errors import ParameterError, ScenarioError
from iapf.online import DriveStatus, Laser, OnlineScenario, Pedestrian, online_names
from iapf.online.drive import drive
from iapf.online.scenarios import online_builtin, with_obstacles
from iapf.world.shapes import ShapeWorld


@pytest.mark.parametrize("name", online_names())
def test_iapf_reaches_every_online_scenario_without_collision(name):
    res = drive(name, "iapf")
    assert res.status is DriveStatus.REACHED and bool(res)
    assert res.measures.min_clearance_static_m > 0 and res.measures.min_clearance_moving_m > 0
    if name in ("indoor-box", "indoor-door"):  # the map was wrong: the plan had to change
        assert res.measures.replans >= 1 and any(e.reason == "blocked" for e in res.events)


def test_a_box_off_the_map_blocks_the_plan_and_forces_a_replan():
    room = ShapeWorld((10.0, 4.0))
    truth = with_obstacles(room, [(4.5, 0.0, 5.5, 2.6)])
    sc = OnlineScenario("box", truth, room, (1.0, 1.0, 0.0), (9.0, 1.0), laser=Laser(range_max=3.0))
    res = drive(sc, "iapf", time_limit=40.0)  # the box is out of the laser's reach at first
    assert res.status is DriveStatus.REACHED
    first, last = res.plans[0][1], res.plans[-1][1]
    assert first[:, 1].max() < 1.5 and last[:, 1].max() > 2.6  # straight, then over the box
    replans = [e for e in res.events if e.kind == "replan"]
    assert replans and replans[0].reason == "blocked" and replans[0].ms > 0
    assert res.measures.replans == len(replans)


def test_statuses_no_path_timeout_and_moving_collision():
    room = ShapeWorld((10.0, 4.0))
    closed = with_obstacles(room, [(4.5, 0.0, 5.5, 4.0)])
    sc = OnlineScenario("closed", closed, closed, (1.0, 2.0, 0.0), (9.0, 2.0))
    assert drive(sc, "iapf").status is DriveStatus.NO_PATH
    assert drive("corridor-people", "iapf", time_limit=1.0).status is DriveStatus.TIMEOUT
    lane = ShapeWorld((10.0, 1.0))  # too narrow to let a blind runner pass
    runner = (Pedestrian("bounce", (9.0, 0.5), velocity=(-2.0, 0.0)),)
    hit = drive(
        OnlineScenario("hit", lane, lane, (1.0, 0.5, 0.0), (9.5, 0.5), people=runner), "iapf"
    )
    assert hit.status is DriveStatus.COLLIDED and hit.collided_with == "moving" and not hit


def test_a_drive_replays_bit_for_bit_and_reports_its_measures():
    a = drive("corridor-people", "iapf", time_limit=4.0, seed=3)
    b = drive("corridor-people", "iapf", time_limit=4.0, seed=3)
    assert np.array_equal(a.trajectory.pose, b.trajectory.pose)
    d = json.loads(json.dumps(a.as_dict()))
    for key in (
        "status",
        "time_s",
        "length_m",
        "min_clearance_m",
        "replans",
        "step_ms_mean",
        "step_ms_p99",
    ):
        assert key in d
    assert a.measures.time_s == pytest.approx(4.0)
    assert a.measures.length_m == pytest.approx(
        float(np.sum(np.hypot(*np.diff(a.trajectory.pose[:, :2], axis=0).T)))
    )


def test_known_none_and_random_pedestrians():
    res = drive("indoor-box", "iapf", known="none", pedestrians=3, seed=1, time_limit=5.0)
    assert res.trajectory.people.shape[1] == 3
    assert res.status in (DriveStatus.TIMEOUT, DriveStatus.REACHED, DriveStatus.COLLIDED)


def test_iapf_drive_is_the_package_entry_point():
    assert iapf.drive("corridor-people", time_limit=0.5).controller == "iapf"


def test_bad_input_is_refused():
    with pytest.raises(ParameterError, match="controller must be one of"):
        drive("corridor-people", "teb")
    with pytest.raises(ParameterError, match="known must be one of"):
        drive("corridor-people", known="some")
    with pytest.raises(ScenarioError, match="unknown online scenario|no such scenario"):
        online_builtin("nowhere")
    room = ShapeWorld((4.0, 4.0), rectangles=[(0.0, 0.0, 1.2, 1.2)])
    with pytest.raises(ScenarioError, match=r"start \(1.0, 1.0\) lies inside an obstacle"):
        OnlineScenario("bad", room, room, (1.0, 1.0, 0.0), (3.0, 3.0))


# -- grid maps: the robot's own map admits what the offline planner admits ----------------


def _grid_world(occ: np.ndarray, resolution: float):
    from iapf.world.grid import OccupancyGrid
    from iapf.world.gridworld import GridWorld

    return GridWorld(OccupancyGrid(occ, resolution))


@pytest.mark.parametrize("known", ["none", "map"])
def test_a_0_8_m_corridor_is_driven_by_a_0_3_m_robot(known):
    from iapf.online.robot import RobotModel

    # two rooms of 1.5 x 2 m joined by a corridor 2.5 m long and 0.8 m wide, 0.1 m cells:
    # inflated by radius + margin (0.4 m) it closes, by the radius alone it is open
    occ = np.ones((22, 57), bool)
    occ[1:21, 1:16] = occ[1:21, 41:56] = False
    occ[7:15, 16:41] = False
    world = _grid_world(occ, 0.1)
    offline = iapf.Scenario("c", world, (0.8, 1.1), (4.9, 1.1), robot=iapf.Robot(radius=0.3))
    assert iapf.plan(offline, "astar").status is iapf.Status.REACHED
    sc = OnlineScenario(
        "corridor",
        world,
        world,
        (0.8, 1.1, 0.0),
        (4.9, 1.1),
        known=known,
        robot=RobotModel(radius=0.3),
    )
    res = drive(sc, "iapf", time_limit=40.0)
    assert res.status is DriveStatus.REACHED, [(e.time, e.kind, e.reason) for e in res.events]
    assert not any(e.kind == "clear_map" for e in res.events)  # the walls never closed it


def test_a_walled_movingai_map_is_driven_where_it_plans(tmp_path, capsys):
    from iapf.cli import main

    rows = ["@" * 30] + ["@" + "." * 28 + "@" for _ in range(28)] + ["@" * 30]
    path = tmp_path / "w.map"
    path.write_text("type octile\nheight 30\nwidth 30\nmap\n" + "\n".join(rows) + "\n")
    task = ["--map", str(path), "--start", "1.5,1.5", "--goal", "28.5,28.5", "--json"]
    assert main(["plan", *task]) == 0
    capsys.readouterr()
    assert main(["drive", *task]) == 0  # was no_path after 15 replans
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "reached" and d["replans"] == 0


@pytest.mark.parametrize("line", [2, 3, 5, 6])
def test_movingai_problems_that_plan_offline_are_driven_online(line):
    from pathlib import Path

    from iapf.experiments.driving import online_problem
    from iapf.experiments.suites import parse_suite

    scen = Path(__file__).parents[1] / "data" / "movingai" / "8room_000.sample.scen"
    (problem,) = [p for p in parse_suite(str(scen)) if p.name == f"8room_000:{line}"]
    assert iapf.plan(problem.scenario(), "iapf").status is iapf.Status.REACHED
    sc, protocol = online_problem(problem, {}, {})
    res = drive(sc, "iapf", goal_tolerance=protocol.goal_tolerance)
    assert res.status is DriveStatus.REACHED  # lines 5 and 6 ended no_path (doors marked shut)


def test_a_wide_robot_drives_in_a_fresh_process_and_drive_runs_no_other_drive(monkeypatch):
    # drive() once warmed the kernels up with a second, hidden drive of the user's robot in
    # a 4 x 3 m room: a robot wider than 0.5 m failed there, on the first drive of a process
    import importlib

    from iapf.online.robot import RobotModel

    module = importlib.import_module("iapf.online.drive")

    calls = []
    real = module.initial_state
    monkeypatch.setattr(module, "initial_state", lambda *a: calls.append(a) or real(*a))
    room = ShapeWorld((8.0, 5.0))
    sc = OnlineScenario("room", room, room, (1.5, 2.5, 0.0), (6.5, 2.5))
    res = drive(sc, "dwa", robot=RobotModel(radius=0.6))
    assert res.status is DriveStatus.REACHED and len(calls) == 1
