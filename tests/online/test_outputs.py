"""Outputs of a drive: the ROS 2 bag, the figures, online scenario files."""

import re
from pathlib import Path

import numpy as np
import pytest

from iapf.errors import ScenarioError
from iapf.online import OnlineScenario, Pedestrian, online_builtin
from iapf.online.bag import write_bag
from iapf.online.drive import drive
from iapf.online.scenario_toml import read_online_scenario
from iapf.world.shapes import ShapeWorld


@pytest.fixture(scope="module")
def recorded():
    sc = online_builtin("corridor-people")
    return sc, drive(sc, "iapf", time_limit=1.5, record=True, map_every=10)


def _read_bag(path):
    from rosbags.highlevel import AnyReader

    out = {}
    with AnyReader([path]) as reader:
        for conn, stamp, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            out.setdefault(conn.topic, []).append((stamp, conn.msgtype, msg))
    return out


def _sec(stamp):
    return stamp.sec + stamp.nanosec * 1e-9


def test_the_bag_reads_back_field_by_field(recorded, tmp_path):
    sc, res = recorded
    tr = res.trajectory
    path = write_bag(res, tmp_path / "run.mcap", resolution=0.1, origin=(0.0, 0.0))
    bag = _read_bag(path)
    n, laser = len(tr), sc.laser
    maps = [k for k in range(len(tr.maps)) if k == 0 or tr.maps.changes(k)]
    counts = {topic: len(msgs) for topic, msgs in bag.items()}
    assert counts == {
        "/odom": n,
        "/tf": n,
        "/cmd_vel": n,
        "/scan": n,
        "/plan": 1,
        "/map": len(maps),
        "/people/markers": n,
        "/people/tracks": n,
    }
    f32 = np.float32
    for i, (stamp, kind, msg) in enumerate(bag["/scan"]):
        assert kind == "sensor_msgs/msg/LaserScan" and stamp == round(tr.time[i] * 1e9)
        assert msg.header.frame_id == "base_link"
        assert _sec(msg.header.stamp) == pytest.approx(tr.time[i], abs=1e-9)
        assert (msg.range_min, msg.range_max) == (f32(laser.range_min), f32(laser.range_max))
        assert (msg.range_min, msg.range_max) == (f32(0.05), f32(10.0))  # not 0 and the largest
        assert msg.angle_min == f32(laser.angles()[0]) and msg.angle_max == f32(laser.angles()[-1])
        assert msg.angle_increment == f32(laser.increment)
        np.testing.assert_array_equal(msg.ranges, tr.scans[i].astype(np.float32))
    for i, (_, _, msg) in enumerate(bag["/odom"]):
        x, y, yaw = tr.pose[i]
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        assert (msg.header.frame_id, msg.child_frame_id) == ("map", "base_link")
        assert (p.x, p.y, p.z) == (x, y, 0.0)
        assert 2 * np.arctan2(q.z, q.w) == pytest.approx(yaw, abs=1e-12)
        assert msg.twist.twist.angular.z == tr.velocity[i, 2]
        tf = bag["/tf"][i][2].transforms[0]
        assert (tf.transform.translation.x, tf.transform.translation.y) == (x, y)
        assert bag["/cmd_vel"][i][2].linear.x == tr.command[i, 0]
    for i, (_, kind, msg) in enumerate(bag["/people/markers"]):
        assert kind == "visualization_msgs/msg/MarkerArray"
        assert [m.id for m in msg.markers] == list(range(tr.people.shape[1]))  # stable ids
        for k, m in enumerate(msg.markers):
            assert (m.ns, m.type, m.header.frame_id) == ("people", m.CYLINDER, "map")
            assert (m.pose.position.x, m.pose.position.y) == tuple(tr.people[i, k])
            assert m.scale.x == m.scale.y == 2 * tr.people_radius[k]
            assert _sec(m.header.stamp) == pytest.approx(tr.time[i], abs=1e-9)
    _check_tracks(bag, tr)
    for (stamp, _, msg), k in zip(bag["/map"], maps, strict=True):
        assert stamp == round(tr.time[k * tr.map_every] * 1e9)
        assert (msg.info.width, msg.info.height) == tr.maps[k].shape[::-1]
        assert msg.info.resolution == f32(0.1) and msg.header.frame_id == "map"
        np.testing.assert_array_equal(msg.data, np.flipud(tr.maps[k]).reshape(-1))
    (t, plan), (_, _, msg) = res.plans[0], bag["/plan"][0]
    assert _sec(msg.header.stamp) == pytest.approx(t, abs=1e-9)
    np.testing.assert_array_equal([[p.pose.position.x, p.pose.position.y] for p in msg.poses], plan)
    folder = write_bag(res, tmp_path / "runbag", resolution=0.1, origin=(0.0, 0.0))
    assert (folder / "metadata.yaml").exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def _check_tracks(bag, tr):
    assert len(bag["/people/tracks"]) == len(tr.tracks) == len(tr)
    for i, (_, kind, msg) in enumerate(bag["/people/tracks"]):
        t = tr.tracks[i]
        first, *cylinders = msg.markers  # lost tracks vanish: all deleted, then the tracks
        assert kind == "visualization_msgs/msg/MarkerArray"
        assert (first.action, first.ns) == (first.DELETEALL, "tracks")
        assert [m.id for m in cylinders] == t.ids.tolist()
        assert [(m.pose.position.x, m.pose.position.y) for m in cylinders] == [
            tuple(p) for p in t.position
        ]
        assert [m.scale.x for m in cylinders] == (2 * t.radius).tolist()


def test_the_controllers_tracks_of_people_keep_their_ids_in_the_bag(tmp_path):
    room = ShapeWorld((8.0, 4.0))
    people = (
        Pedestrian("social", (3.0, 0.6), waypoints=((3.0, 3.4),)),
        Pedestrian("social", (4.5, 3.4), waypoints=((4.5, 0.6),)),
    )
    sc = OnlineScenario("cross", room, room, (1.0, 2.0, 0.0), (7.0, 2.0), people=people)
    res = drive(sc, "dwa", time_limit=1.5, record=True)
    tr = res.trajectory
    assert len(tr.tracks) == len(tr) and len(tr.tracks[0]) == 0  # none is confirmed at once
    both = [k for k, t in enumerate(tr.tracks) if len(t) == 2]
    assert both and both[0] < 15 and both == list(range(both[0], len(tr)))
    ids = {tuple(tr.tracks[k].ids.tolist()) for k in both}
    assert len(ids) == 1  # each keeps its id
    for k in both[:-1]:  # each track on a person, from the laser alone (the last row: the
        # end state, with the tracks of the last step)
        d = np.hypot(*(tr.tracks[k].position[:, None] - tr.people[k][None]).transpose(2, 0, 1))
        assert d.min(axis=1).max() < 0.15 and tr.tracks[k].time == tr.time[k]
    assert res.measures.track_recall > 0.5 and res.measures.track_position_error_m < 0.1
    _check_tracks(_read_bag(write_bag(res, tmp_path / "x.mcap", resolution=0.1, origin=(0, 0))), tr)


def test_a_bag_of_a_run_without_people_has_no_people_topic(tmp_path):
    sc = online_builtin("indoor-box")
    res = drive(sc, "iapf", time_limit=0.3, record=True)
    assert res.trajectory.people.shape[1] == 0
    bag = _read_bag(write_bag(res, tmp_path / "run.mcap", resolution=0.1, origin=(0.0, 0.0)))
    assert "/people/markers" not in bag and len(bag["/scan"]) == len(res.trajectory)
    assert not any(len(t) for t in res.trajectory.tracks)  # no one tracked, no topic
    assert "/people/tracks" not in bag


def test_figure_and_animation(recorded, tmp_path):
    from iapf.plots.online import drive_animation, drive_figure

    sc, res = recorded
    assert drive_figure(sc, res, tmp_path / "run.png").stat().st_size > 10_000
    assert drive_animation(sc, res, tmp_path / "run.gif", max_frames=4).stat().st_size > 1_000


def test_importing_iapf_online_does_not_load_matplotlib():
    import subprocess
    import sys

    code = "import iapf, iapf.online, iapf.cli, sys; print('matplotlib' in sys.modules)"
    assert (
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip()
        == "False"
    )


TOML = """
name = "hall"
pedestrians = PEOPLE
[world]
size = [12.0, 4.0]
rectangles = [[5.0, 0.0, 6.0, 1.0]]
[task]
start = [1.0, 2.0, 0.5]
goal = [11.0, 2.0]
[robot]
kind = "holonomic"
radius = 0.25
v_max = 0.8
[online]
known = "none"
time_limit = 30
truth_only = [[8.0, 3.0, 9.0, 4.0]]
[laser]
beams = 360
"""


def test_an_online_scenario_file(tmp_path: Path):
    people = '[\n  {kind = "loop", start = [3.0, 3.0], waypoints = [[3.0, 1.0], [3.0, 3.0]]},\n]'
    (tmp_path / "hall.toml").write_text(TOML.replace("PEOPLE", people))
    sc = read_online_scenario(tmp_path / "hall.toml")
    assert sc.start == (1.0, 2.0, 0.5) and sc.known == "none" and sc.robot.kind == "holonomic"
    assert sc.laser.beams == 360 and sc.people[0].waypoints == ((3.0, 1.0), (3.0, 3.0))
    assert (
        sc.truth.clearance(np.array([8.5, 3.5])) == 0.0
        and sc.known_map.clearance(np.array([8.5, 3.5])) > 0
    )
    (tmp_path / "n.toml").write_text(TOML.replace("PEOPLE", "2"))
    assert read_online_scenario(tmp_path / "n.toml").random_people == 2


@pytest.mark.parametrize(
    "edit, message",
    [
        (("PEOPLE", "-1"), "pedestrians must be >= 0"),
        (("PEOPLE", '[{kind = "run", start = [1, 1]}]'), "pedestrian kind must be one of"),
        (('known = "none"', 'known = "all"'), "known must be one of"),
        (
            ("time_limit = 30", "time_limt = 30"),
            "unknown key [online] 'time_limt' (did you mean 'time_limit'?; known: known, ",
        ),
        (("pedestrians = 0", "pedestrian = 0"), "unknown key 'pedestrian' (did you mean "),
        (("[laser]", "[lasers]"), "unknown key 'lasers' (did you mean 'laser'?)"),
        (("beams = 360", "beam = 360"), "unknown key [laser] 'beam' (did you mean 'beams'?; "),
        (
            ("PEOPLE", '[{kind = "loop", start = [1, 1], waypoint = [[2, 2]]}]'),
            "[[pedestrians]] 0: unknown key 'waypoint' (did you mean 'waypoints'?; known: ",
        ),
        (("beams = 360", "beams = 1"), "laser.beams must lie in [2, 10000], got 1"),
        (("beams = 360", "beams = 1000000000"), "laser.beams must lie in [2, 10000]"),
        (("v_max = 0.8", "v_max = -1"), "robot.v_max must lie in (0, 10] m/s"),
        (("PEOPLE", "1000000000"), "pedestrians must lie in [0, 200]"),
        (("time_limit = 30", "time_limit = 1e308"), "time_limit must lie in (0, 3600] s"),
    ],
)
def test_bad_online_files_name_the_problem(tmp_path: Path, edit, message):
    text = (
        TOML.replace("PEOPLE", "0").replace(*edit) if edit[0] != "PEOPLE" else TOML.replace(*edit)
    )
    (tmp_path / "bad.toml").write_text(text)
    with pytest.raises(ScenarioError, match="bad.toml: .*" + re.escape(message)):
        read_online_scenario(tmp_path / "bad.toml")


def test_the_animation_lays_out_once_and_draws_each_frame_once(recorded, tmp_path, monkeypatch):
    """The constrained layout ran on every frame, and every frame was drawn once more than
    the writer needs (the animation's draw before the writer's grab): two thirds of an
    animation's time."""
    from matplotlib import layout_engine
    from matplotlib.figure import Figure
    from PIL import Image

    from iapf.plots.online import drive_animation

    layouts, draws = [], []
    layout, draw = layout_engine.do_constrained_layout, Figure.draw
    monkeypatch.setattr(
        layout_engine, "do_constrained_layout", lambda *a, **k: layouts.append(1) or layout(*a, **k)
    )
    monkeypatch.setattr(Figure, "draw", lambda *a, **k: draws.append(1) or draw(*a, **k))
    sc, res = recorded
    out = drive_animation(sc, res, tmp_path / "run.gif", max_frames=6)
    assert Image.open(out).n_frames == 6
    # the layout's draw, then per frame the writer's (its savefig first draws with the
    # rendering switched off); FuncAnimation.save drew each frame once more before that
    assert len(layouts) == 1 and len(draws) <= 1 + 2 * 6
