"""Outputs of a drive: the ROS 2 bag, the figures, online scenario files."""

import re
from pathlib import Path

import numpy as np
import pytest

from iapf.errors import ScenarioError
from iapf.online import drive, online_builtin
from iapf.online.bag import write_bag
from iapf.online.scenario_toml import read_online_scenario


@pytest.fixture(scope="module")
def recorded():
    sc = online_builtin("corridor-people")
    return sc, drive(sc, "iapf", time_limit=1.5, record=True, map_every=10)


def test_the_bag_holds_every_topic(recorded, tmp_path):
    from rosbags.highlevel import AnyReader

    sc, res = recorded
    path = write_bag(res, tmp_path / "run.mcap", resolution=0.1, origin=(0.0, 0.0))
    with AnyReader([path]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        n = len(res.trajectory)
        assert counts == {"/odom": n, "/tf": n, "/cmd_vel": n, "/scan": n, "/plan": 1, "/map": 4}
        scan = next(c for c in reader.connections if c.topic == "/scan")
        _, _, raw = next(reader.messages(connections=[scan]))
        msg = reader.deserialize(raw, scan.msgtype)
        assert len(msg.ranges) == 1081 and msg.header.frame_id == "base_link"
    folder = write_bag(res, tmp_path / "runbag", resolution=0.1, origin=(0.0, 0.0))
    assert (folder / "metadata.yaml").exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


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
        (("time_limit = 30", "time_limt = 30"), "unknown key [online] 'time_limt'"),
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
