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
