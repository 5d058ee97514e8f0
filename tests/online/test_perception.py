"""How the controller learns of the people: the loop hands it tracks, the tracker's or
(for reference) the truth's, and scores them against the truth."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from iapf.cli import main
from iapf.errors import ParameterError, ScenarioError
from iapf.experiments.driving import check_drive_params, drive_parameter_names
from iapf.online import OnlineScenario, Pedestrian, PeopleTracker, Tracks
from iapf.online.controllers import GoalChecker, ProgressChecker, make_controller
from iapf.online.drive import drive
from iapf.online.messages import Scan, Twist
from iapf.online.navigator import Navigator
from iapf.online.planning import PlanningConfig
from iapf.online.robot import RobotModel
from iapf.online.scenario_toml import online_from_dict
from iapf.online.track_quality import TrackTally, people_in_view
from iapf.world.shapes import ShapeWorld


def _crossing() -> OnlineScenario:
    room = ShapeWorld((8.0, 4.0))
    people = (
        Pedestrian("loop", (3.0, 0.6), waypoints=((3.0, 3.4),), radius=0.3),
        Pedestrian("loop", (4.5, 3.4), waypoints=((4.5, 0.6),), radius=0.2),
    )
    return OnlineScenario("cross", room, room, (1.0, 2.0, 0.0), (7.0, 2.0), people=people)


def test_the_oracle_hands_the_controller_the_true_people():
    res = drive(_crossing(), "iapf", time_limit=1.0, record=True, perception="oracle")
    tr = res.trajectory
    assert res.perception == "oracle" and res.as_dict()["perception"] == "oracle"
    for k in range(len(tr) - 1):  # the last row is the end state
        t = tr.tracks[k]
        assert t.ids.tolist() == [0, 1] and t.time == tr.time[k]
        np.testing.assert_array_equal(t.position, tr.people[k])
        np.testing.assert_array_equal(t.velocity, tr.people_velocity[k])
        assert t.radius.tolist() == [0.3, 0.2] and not t.covariance.any()
    m = res.measures
    assert (m.track_position_error_m, m.track_velocity_error_mps) == (0.0, 0.0)
    assert (m.track_recall, m.track_false_per_step) == (1.0, 0.0)


def test_the_laser_tracks_are_estimates_and_the_default():
    res = drive(_crossing(), "iapf", time_limit=1.5, record=True)
    m = res.measures
    assert res.perception == "laser" and len(res.trajectory.tracks[0]) == 0
    assert 0.0 < m.track_position_error_m < 0.1 and 0.0 < m.track_velocity_error_mps < 0.5
    assert 0.5 < m.track_recall < 1.0  # confirmed after a few scans, not at once
    assert any(t.covariance.any() for t in res.trajectory.tracks)


def test_a_run_without_people_has_no_tracking_measures():
    room = ShapeWorld((6.0, 4.0))
    res = drive(OnlineScenario("r", room, room, (1.0, 2.0, 0.0), (5.0, 2.0)), "rpp")
    assert math.isnan(res.measures.track_recall) and math.isnan(res.measures.track_position_error_m)


class _Listener:
    """A controller that stands still and keeps the tracks it is handed."""

    name = "listener"
    params = None
    target = None

    def __init__(self) -> None:
        self.seen: list[Tracks | None] = []

    def set_plan(self, path):
        pass

    def compute_velocity_commands(self, pose, velocity, scan, tracks=None):
        self.seen.append(tracks)
        return make_controller("rpp", RobotModel(), 0.05).compute_velocity_commands(
            pose, velocity, scan, tracks
        )

    def reset(self):
        pass


def _navigator(controller, tracker=None):
    from iapf.online.belief import BeliefMap

    return Navigator(
        BeliefMap((20, 40), 0.1, (0.0, 0.0)),
        controller,
        (3.5, 1.0),
        0.2,
        PlanningConfig(),
        GoalChecker(),
        ProgressChecker(),
        tracker,
    )


def test_the_navigator_hands_the_controller_the_given_tracks_or_its_trackers():
    c = _Listener()
    nav = _navigator(c)
    nothing = Scan(-1.0, 1.0, 1.0, 0.05, 8.0, np.full(3, np.inf), time=0.0)
    given = Tracks(
        np.array([5]), np.array([[2.0, 1.0]]), np.zeros((1, 2)), np.zeros((1, 4, 4)),
        np.array([0.3]), time=0.0,
    )  # fmt: skip
    nav.tick(np.array([0.5, 1.0, 0.0]), Twist(), nothing, 0.0, given)
    assert c.seen[-1] is given and nav.tracks is given
    nav.tick(np.array([0.5, 1.0, 0.0]), Twist(), nothing, 0.05)
    assert isinstance(c.seen[-1], Tracks) and len(c.seen[-1]) == 0 and nav.tracks is c.seen[-1]
    assert isinstance(nav.tracker, PeopleTracker)


def test_perception_is_checked_by_name_everywhere():
    with pytest.raises(ParameterError, match=r"perception must be one of \('laser', 'oracle'\)"):
        drive(_crossing(), "iapf", perception="sonar")
    with pytest.raises(ScenarioError, match="perception must be one of"):
        OnlineScenario("x", ShapeWorld((4.0, 4.0)), ShapeWorld((4.0, 4.0)), (1, 1, 0), (3, 3),
                       perception="truth")  # fmt: skip
    assert "drive.perception" in drive_parameter_names()
    check_drive_params("iapf", (("drive.perception", "oracle"),))
    with pytest.raises(ParameterError, match="drive.perception must be one of"):
        check_drive_params("iapf", (("drive.perception", "eyes"),))
    with pytest.raises(ParameterError, match=r"drive.speed: unknown \(known: perception\)"):
        check_drive_params("iapf", (("drive.speed", 1.0),))


def test_a_scenario_file_sets_the_perception():
    data = {
        "world": {"size": [6.0, 4.0]},
        "task": {"start": [1.0, 2.0, 0.0], "goal": [5.0, 2.0]},
        "online": {"perception": "oracle"},
    }
    assert online_from_dict(data).perception == "oracle"
    data["online"] = {"perception": "radar"}
    with pytest.raises(ScenarioError, match="perception must be one of"):
        online_from_dict(data)


def test_iapf_drive_takes_perception(capsys):
    code = main(["drive", "--scenario", "corridor-people", "--perception", "oracle", "--json",
                 "--set", "drive.time_limit=2"])  # fmt: skip
    d = json.loads(capsys.readouterr().out)
    assert code == 1 and d["perception"] == "oracle" and d["track_recall"] == 1.0


def test_people_in_view_and_the_tally_by_hand():
    scan = Scan(0.0, math.pi / 2, math.pi / 2, 0.05, 10.0, np.array([1.72, np.inf]))
    people = np.array([[2.0, 0.0], [0.0, 3.0], [9.0, 9.0]])
    seen = people_in_view(scan, np.zeros(3), people, np.full(3, 0.3))
    assert seen.tolist() == [True, False, False]  # the beam ends 0.02 short of the disc
    tally = TrackTally()
    tracks = Tracks(
        np.array([1, 2, 3]), np.array([[2.1, 0.0], [0.0, 3.3], [5.0, 5.0]]),
        np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 0.0]]), np.zeros((3, 4, 4)), np.full(3, 0.3),
    )  # fmt: skip
    vel = np.array([[1.0, 0.3], [0.0, 0.4], [0.0, 0.0]])
    tally.add(tracks, people, vel, seen)
    tally.add(Tracks.empty(), people, vel, seen)
    q = tally.quality()
    # matched: track 1 to person 0 (0.1 m, 0.3 m/s) and track 2 to the hidden person 1
    # (0.3 m, 0.4 m/s); track 3 is no one's; person 0 is in view at both steps
    assert q.track_position_error_m == pytest.approx(0.2)
    assert q.track_velocity_error_mps == pytest.approx(0.35)
    assert q.track_recall == 0.5 and q.track_false_per_step == 0.5
