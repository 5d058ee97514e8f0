"""``iapf drive``: options, exit status, outputs (iapf.cli.drive)."""

import json

import numpy as np
import pytest

from iapf.cli import main
from iapf.io.ros import write_ros_map
from iapf.world.grid import OccupancyGrid


def _run(capsys, *args):
    try:
        code = main(["drive", *args])
    except SystemExit as stop:  # argparse's own errors (a value of the wrong form)
        code = stop.code
    out, err = capsys.readouterr()
    return code, out, err


def test_json_and_exit_zero_when_reached(capsys, tmp_path):
    out = tmp_path / "run.csv"
    code, text, _ = _run(capsys, "--scenario", "corridor-people", "--json", "--out", str(out))
    d = json.loads(text)
    assert code == 0 and d["status"] == "reached"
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
    rows = out.read_text().splitlines()
    assert rows[0].startswith("t,x,y,yaw,v") and len(rows) > 100


def test_exit_one_when_not_reached(capsys):
    code, text, _ = _run(capsys, "--scenario", "corridor-people", "--set", "drive.time_limit=1")
    assert code == 1 and "timeout" in text


def test_negative_coordinates_on_a_ros_map(capsys, tmp_path):
    occ = np.zeros((40, 30), bool)
    occ[20, 5:25] = True
    write_ros_map(OccupancyGrid(occ, 0.25, origin=(-5.0, -2.0)), tmp_path / "m.yaml")
    code, text, err = _run(
        capsys,
        "--map",
        str(tmp_path / "m.yaml"),
        "--start",
        "-2.25,1,1.57",
        "--goal",
        "-2.25,6.5",
        "--known",
        "none",
        "--json",
    )
    assert code == 0, err
    assert json.loads(text)["status"] == "reached"


@pytest.mark.parametrize(
    "args, message",
    [
        (["--scenario", "nowhere"], "no such scenario"),
        (["--scenario", ""], "--scenario needs a TOML file or a built-in name, got ''"),
        (["--scenario", " "], "--scenario needs a TOML file or a built-in name, got ' '"),
        (["--scenario", "corridor-people", "--set", "etta=1"], "unknown iapf parameter 'etta'"),
        (["--scenario", "corridor-people", "--set", "robot.speed=1"], "--set robot.speed: unknown"),
        (["--scenario", "corridor-people", "--plot", "x.jpg"], "--plot must end in .png"),
        (["--scenario", "corridor-people", "--start", "1,1"], "--start and --goal go with --map"),
        (["--scenario", "corridor-people", "--robot-radius", "2"], "lies inside an obstacle"),
        (["--map", "m.yaml", "--start", "a,b", "--goal", "1,1"], "--start must be X,Y"),
        # read as 10 by float(), as plan reads it: a plain finite decimal only
        (["--scenario", "indoor-box", "--robot-radius", "1_0"], "expected a finite number"),
        (["--map", "m.yaml", "--resolution", "nan"], "expected a finite number, got 'nan'"),
    ],
)
def test_bad_input_is_one_line_and_exit_two(capsys, tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    code, _, err = _run(capsys, *args)
    assert code == 2 and message in err and err.count("\n") == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_help_lists_the_examples(capsys):
    with pytest.raises(SystemExit):
        main(["drive", "--help"])
    assert "iapf drive --scenario indoor-box" in capsys.readouterr().out


SCENARIO = """[world]
size = [10, 5]
[task]
start = [1, 1, 0.5]
goal = [9, 4]
"""


@pytest.mark.parametrize(
    "extra, message",
    [
        ("[laser]\nfoo = 1\n", "unknown key [laser] 'foo' (did you mean 'fov'?; known: "),
        ("[online]\ntime_limit = true\n", "[online] time_limit must be a number, got True"),
        ("[[pedestrians]]\nstart = [5, 2]\n", "[[pedestrians]] 0: needs a kind"),
        (
            '[[pedestrians]]\nkind = "loop"\nstart = [5, 2]\nwaypoints = [1.0, 2.0]\n',
            "waypoints must be a list of [x, y] points",
        ),
    ],
)
def test_online_scenario_files_of_the_wrong_shape_name_the_key(capsys, tmp_path, extra, message):
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO + extra)
    code, _, err = _run(capsys, "--scenario", str(path))
    assert code == 2 and message in err and err.count("\n") == 1, err
    assert "Traceback" not in err


def test_an_online_scenario_is_read_only_if_a_small_regular_file(capsys, tmp_path):
    import os

    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    code, _, err = _run(capsys, "--scenario", str(fifo))  # would block on open
    assert code == 2 and "FIFO" in err and "not a regular file" in err
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * (17 * 2**20) + "\n" + SCENARIO)
    code, _, err = _run(capsys, "--scenario", str(big))
    assert code == 2 and "big.toml" in err and err.count("\n") == 1


@pytest.mark.parametrize("option, name", [("--out", "s.csv"), ("--plot", "s.png")])
def test_no_output_overwrites_the_scenario_and_none_is_written_on_error(
    capsys, tmp_path, option, name
):
    path = tmp_path / name
    path.write_text(SCENARIO)
    code, _, err = _run(capsys, "--scenario", str(path), option, str(path))
    assert code == 2 and "is an input of this command" in err
    assert path.read_text() == SCENARIO


@pytest.mark.parametrize(
    "args, message",
    [
        (["--out", ""], "--out needs a file name"),
        (["--bag", "run.db3"], "--bag must be a .mcap file or a folder"),
        (["--out", "folder.csv"], "--out folder.csv is a folder"),
        (["--out", "a.csv", "--plot", "b.png", "--animate", "x.gif", "--bag", "b.MCAP"], None),
    ],
)
def test_outputs_are_checked_before_the_drive(capsys, tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "folder.csv").mkdir()
    if message is None:  # a bag name in capitals is one MCAP file, like run.mcap
        code, _, err = _run(
            capsys, "--scenario", "corridor-people", "--set", "drive.time_limit=0.5", *args
        )
        assert code == 1, err
        assert (tmp_path / "b.MCAP").is_file()
        return
    code, _, err = _run(capsys, "--scenario", "corridor-people", *args)
    assert code == 2 and message in err and err.count("\n") == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder.csv"]


def _tree(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_a_bag_never_replaces_the_folder_of_the_inputs(capsys, tmp_path):
    d = tmp_path / "d"
    d.mkdir()
    (d / "s.toml").write_text(SCENARIO)
    (d / "notes.txt").write_text("mine")
    code, _, err = _run(capsys, "--scenario", str(d / "s.toml"), "--bag", str(d))
    assert code == 2 and err.count("\n") == 1, err
    assert err.startswith(f"iapf: error: --bag {d}: an existing folder that is not a bag")
    assert _tree(d) == ["notes.txt", "s.toml"] and (d / "s.toml").read_text() == SCENARIO


def test_a_bag_never_empties_the_working_folder(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "keep.txt").write_text("mine")
    code, _, err = _run(capsys, "--scenario", "corridor-people", "--bag", ".")
    assert code == 2 and err.count("\n") == 1, err
    assert "iapf: error: --bag .: an existing folder that is not a bag" in err
    assert _tree(tmp_path) == ["keep.txt"]


def test_a_bag_folder_holding_the_other_outputs_is_refused_before_the_drive(
    capsys, tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    args = ["--out", "run/t.csv", "--plot", "run/p.png", "--bag", "run"]
    code, _, err = _run(capsys, "--scenario", "corridor-people", *args)
    assert code == 2 and err == "iapf: error: --out run/t.csv lies inside the --bag folder run\n"
    assert _tree(tmp_path) == []


def test_a_bag_replaces_a_bag_and_keeps_the_outputs_beside_it(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    args = ["--set", "drive.time_limit=0.5", "--out", "t.csv", "--bag", "run"]
    for _ in range(2):  # the second run replaces the first run's bag, and nothing else
        code, _, err = _run(capsys, "--scenario", "corridor-people", *args)
        assert code == 1, err
        assert _tree(tmp_path) == ["run", "run/bag.mcap", "run/metadata.yaml", "t.csv"]
