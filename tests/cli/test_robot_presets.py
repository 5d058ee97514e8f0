"""Named robots on the command line and in scenario files: ``--robot jackal``,
``robot = "jackal"``, ``--robot`` on ``iapf bench run --drive``."""

import json

import pytest

from iapf.cli import main
from iapf.online.presets import JACKAL
from iapf.online.scenario_toml import read_online_scenario

ROOM = """
name = "room"
robot = "jackal"
[world]
size = [8.0, 4.0]
[task]
start = [1.0, 2.0]
goal = [7.0, 2.0]
[laser]
noise = 0.0
"""


def test_drive_takes_a_named_robot(capsys):
    code = main(
        ["drive", "--scenario", "indoor-box", "--robot", "jackal", "--json"]
        + ["--set", "drive.time_limit=1", "--set", "robot.v_max=1.5"]
    )
    d = json.loads(capsys.readouterr().out)
    assert code == 1 and d["status"] == "timeout"  # 1 s is not enough to arrive
    assert d["robot_radius"] == pytest.approx(0.265)  # the padded box's inscribed radius


def test_an_unknown_robot_is_bad_input(capsys):
    assert main(["drive", "--scenario", "indoor-box", "--robot", "husky"]) == 2
    assert "no preset 'husky'; there is jackal" in capsys.readouterr().err


def test_a_scenario_file_names_its_robot(tmp_path):
    (tmp_path / "room.toml").write_text(ROOM)
    sc = read_online_scenario(tmp_path / "room.toml")
    assert sc.robot == JACKAL.robot and sc.laser.beams == 720 and sc.laser.noise == 0.0
    assert sc.laser.mount_x == pytest.approx(0.055)
    (tmp_path / "bad.toml").write_text(ROOM.replace('"jackal"', '"husky"'))
    with pytest.raises(ValueError, match=r"bad.toml.*no preset 'husky'"):
        read_online_scenario(tmp_path / "bad.toml")


def test_bench_run_robot_needs_drive(capsys, tmp_path):
    code = main(["bench", "run", "builtin:wall", "--robot", "jackal", "--out", str(tmp_path)])
    assert code == 2 and "--robot goes with --drive" in capsys.readouterr().err
