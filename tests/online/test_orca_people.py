"""People who walk by ORCA, as CrowdNav's do (the ``orca`` kind of iapf.online.pedestrians)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from iapf.errors import ParameterError, ScenarioError
from iapf.online.drive import drive
from iapf.online.pedestrians import SOCIAL, Crowd, Pedestrian, step_people
from iapf.online.scenario_toml import online_from_dict
from iapf.online.scenarios import OnlineScenario
from iapf.world.shapes import ShapeWorld

FAR = np.array([1e6, 1e6, 0.0, 0.0, 0.3])  # a robot out of the way


def _run(world, crowd, seconds, dt=0.01, robot=FAR):
    pos, vel, tgt = crowd.initial()
    track, targets = [pos], [tgt]
    for _ in range(round(seconds / dt)):
        pos, vel, tgt = step_people(
            world.arrays,
            crowd.kind,
            crowd.radius,
            crowd.speed,
            crowd.waypoints,
            crowd.first,
            pos,
            vel,
            tgt,
            robot,
            crowd.sees_robot,
            dt,
            SOCIAL,
        )
        track.append(pos)
        targets.append(tgt)
    return np.array(track), vel, np.array(targets)


def _person(start, *waypoints, **kw):
    return Pedestrian("orca", start, waypoints=waypoints, speed=1.0, radius=0.3, **kw)


def test_two_orca_people_pass_each_other_and_stand_at_their_goals():
    w = ShapeWorld((16.0, 4.0))
    crowd = Crowd((_person((1.0, 2.0), (15.0, 2.0)), _person((15.0, 2.05), (1.0, 2.05))))
    track, vel, targets = _run(w, crowd, 22.0)
    a, b = track[:, 0], track[:, 1]
    gap = np.hypot(*(a - b).T) - 0.6
    assert 0.0 < gap.min() < 0.05  # ORCA's margin of 0.01 m a disc, no wider detour
    assert np.abs((a + b) - (a[0] + b[0])).max() < 1e-9  # reciprocal: point-symmetric
    assert np.abs(a[:, 1] - 2.0).max() > 0.2
    # CrowdNav's people stand at their goals: arrived, still, and they stay
    assert a[-1] == pytest.approx([15.0, 2.0], abs=1e-3)
    assert b[-1] == pytest.approx([1.0, 2.05], abs=1e-3)
    assert np.hypot(*vel.T).max() < 1e-3
    assert targets[-1].tolist() == [0, 0]


def test_an_orca_person_visits_its_waypoints_in_turn_then_stands():
    w = ShapeWorld((20.0, 20.0))  # walls more than 5 s away: no obstacle slows it
    crowd = Crowd((_person((8.0, 8.0), (12.0, 8.0), (12.0, 12.0)),))
    track, _, targets = _run(w, crowd, 14.0)
    turn = int(np.argmax(targets[:, 0] == 1))
    assert 0 < turn and math.hypot(*(track[turn, 0] - (12.0, 8.0))) <= 0.3
    # at full speed up to the first waypoint: 3.7 m at 1 m/s
    assert turn * 0.01 == pytest.approx(3.7, abs=0.015)
    assert targets[-1, 0] == 1 and track[-1, 0] == pytest.approx([12.0, 12.0], abs=1e-3)


def test_the_robot_is_avoided_only_when_visible():
    w = ShapeWorld((24.0, 12.0))
    robot = np.array([12.0, 6.1, 0.0, 0.0, 0.3])  # standing near the person's way
    seen = Crowd((_person((6.0, 6.0), (18.0, 6.0)),))
    blind = Crowd((_person((6.0, 6.0), (18.0, 6.0), sees_robot=False),))
    for crowd, touches in ((seen, False), (blind, True)):
        track, _, _ = _run(w, crowd, 18.0, robot=robot)
        gap = np.hypot(track[:, 0, 0] - 12.0, track[:, 0, 1] - 6.1) - 0.6
        assert bool(gap.min() < 0.0) is touches
        assert track[-1, 0] == pytest.approx([18.0, 6.0], abs=0.01)  # round it, or through


def test_an_orca_person_keeps_off_the_walls():
    w = ShapeWorld((10.0, 6.0), rectangles=[(4.0, 2.5, 5.0, 3.5)])  # a post on the way
    crowd = Crowd((_person((1.0, 3.0), (9.0, 3.05)),))
    track, _, _ = _run(w, crowd, 14.0)
    clear = min(w.clearance(p) for p in track[::5, 0])
    assert clear >= 0.3  # never touching the post (or the walls)
    assert track[-1, 0] == pytest.approx([9.0, 3.05], abs=0.01)


def test_sees_robot_is_checked_and_read_from_a_scenario_file():
    with pytest.raises(ParameterError, match="pedestrian sees_robot must be true or false"):
        Pedestrian("orca", (1.0, 1.0), waypoints=((2.0, 2.0),), sees_robot="no")
    data = {
        "world": {"size": [10, 5]},
        "task": {"start": [1, 1, 0], "goal": [9, 4]},
        "pedestrians": [
            {"kind": "orca", "start": [5, 2], "waypoints": [[1, 2]], "sees_robot": False}
        ],
    }
    sc = online_from_dict(data)
    assert sc.people[0].kind == "orca" and sc.people[0].sees_robot is False
    data["pedestrians"][0]["kind"] = "crowd"
    with pytest.raises(
        ScenarioError,
        match=r"kind must be one of \('bounce', 'loop', 'social', 'orca', 'scripted'\)",
    ):
        online_from_dict(data)


def test_a_drive_among_orca_people():
    room = ShapeWorld((12.0, 6.0))
    people = (
        _person((10.0, 3.2), (2.0, 3.2)),  # towards the robot
        _person((6.0, 0.8), (6.0, 5.2)),  # across its way
    )
    sc = OnlineScenario("orca", room, room, (1.0, 3.0, 0.0), (11.0, 3.0), people=people)
    res = drive(sc, "iapf", time_limit=30.0)
    assert res.status.value == "reached" and res.measures.min_clearance_moving_m > 0.0
    # the people walked on, ORCA round the robot: each ends at its goal
    end = res.trajectory.people[-1]
    assert end == pytest.approx(np.array([[2.0, 3.2], [6.0, 5.2]]), abs=0.05)


def test_orca_people_walk_as_rvo2_walks_them():
    """RVO2's own walk of CrowdNav's circle crossing with six people, 20 s in steps of
    0.01 s (tools/rvo2_reference.py); walls more than 5 s away, so that none counts."""
    data = json.loads((Path(__file__).parents[1] / "data" / "rvo2" / "crossing.json").read_text())
    starts = np.array(data["starts"], dtype=np.float32).astype(np.float64)
    theirs = np.array(data["every_second"], dtype=np.float32).astype(np.float64)
    w = ShapeWorld((30.0, 30.0))
    crowd = Crowd(tuple(_person(tuple(s + 15.0), tuple(15.0 - s)) for s in starts))
    track, _, _ = _run(w, crowd, 19.0)
    ours = track[::100] - 15.0
    assert ours.shape == theirs.shape == (20, 6, 2)
    assert np.hypot(*(ours - theirs).transpose(2, 0, 1)).max() < 1e-4  # RVO2 is float32
    i, j = np.triu_indices(6, 1)
    gaps = np.hypot(*(track[:, i] - track[:, j]).transpose(2, 0, 1)) - 0.6
    assert 0.0 < gaps.min() < 0.05  # they come within ORCA's margins, never into contact
