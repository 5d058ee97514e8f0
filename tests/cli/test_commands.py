"""The command line (SPEC §6): outputs, JSON, exit statuses, one-line errors."""

from __future__ import annotations

import csv
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from iapf.cli import main

DATA = Path(__file__).parents[1] / "data" / "movingai"


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "iapf.cli", *args], capture_output=True, text=True, timeout=300
    )


def test_plan_json_has_status_path_and_measures(capsys):
    assert main(["plan", "--scenario", "u-trap", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "reached"
    assert data["path"][0] == [3.0, 10.0] and data["path"][-1] == [17.0, 10.0]
    for key in (
        "steps",
        "path_length",
        "length_ratio",
        "smoothness_sum",
        "smoothness_max",
        "jitter",
        "min_clearance",
        "trap_count",
        "targets_used",
        "planning_time",
    ):
        assert key in data


def test_plan_failure_exits_1(capsys):
    assert main(["plan", "--scenario", "u-trap", "--method", "apf", "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["status"] == "trapped"


def test_plan_writes_csv_and_json(tmp_path, capsys):
    out = tmp_path / "p.csv"
    assert main(["plan", "--scenario", "gnron", "--out", str(out)]) == 0
    rows = list(csv.reader(out.open()))
    assert rows[0] == ["x", "y"] and rows[1] == ["2.0", "4.0"] and rows[-1] == ["10.0", "4.0"]
    js = tmp_path / "p.json"
    assert main(["plan", "--scenario", "gnron", "--out", str(js)]) == 0
    assert json.loads(js.read_text())["status"] == "reached"
    assert [p.name for p in tmp_path.iterdir()] != []  # no temporary files left behind
    assert not list(tmp_path.glob(".*tmp"))


def test_plan_with_config_file(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[planner]\nmax_iterations = 5\n")
    assert main(["plan", "--scenario", "u-trap", "--config", str(cfg), "--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "iteration_limit" and data["steps"] == 5


def test_plan_on_a_movingai_map(tmp_path, capsys):
    m = tmp_path / "m.map"
    m.write_text("type octile\nheight 4\nwidth 8\nmap\n........\n...@@...\n...@@...\n........\n")
    assert (
        main(
            [
                "plan",
                "--map",
                str(m),
                "--start",
                "0.5,1.5",
                "--goal",
                "7.5,1.5",
                "--method",
                "astar",
                "--json",
            ]
        )
        == 0
    )
    assert json.loads(capsys.readouterr().out)["status"] == "reached"


@pytest.mark.parametrize(
    "args,message",
    [
        (["plan", "--scenario", "nope"], "not a built-in scenario"),
        (["plan", "--scenario", "gnron", "--method", "rrt"], "invalid choice: 'rrt'"),
        (
            ["plan", "--scenario", "gnron", "--out", "x.txt"],
            "--out must end in .csv, .json or .yaml",
        ),
        (["plan", "--scenario", "gnron", "--robot-radius", "-1"], "radius must be >= 0"),
        (
            ["plan", "--scenario", "gnron", "--robot-radius", "0.8"],
            r"goal \(10.0, 4.0\) lies inside an obstacle",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line(args, message, capsys):
    try:
        code = main(args)
    except SystemExit as exc:  # argparse's own usage errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert re.search(message, err[-1])
    assert not any("Traceback" in line for line in err)
    assert len([line for line in err if "error" in line]) == 1


def test_missing_map_start_is_reported_in_a_subprocess(tmp_path):
    m = tmp_path / "m.map"
    m.write_text("type octile\nheight 2\nwidth 2\nmap\n..\n..\n")
    r = run("plan", "--map", str(m), "--goal", "1,1")
    assert r.returncode == 2
    assert r.stderr.strip() == "iapf: error: --start X,Y is required with --map"


def test_scen_matches_optimal_lengths(capsys):
    code = main(["scen", str(DATA / "arena2.map"), str(DATA / "arena2.map.scen"), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    assert data["problems"] == 910 and data["matched"] == 910


def test_scen_limit(capsys):
    main(["scen", str(DATA / "arena2.map"), str(DATA / "arena2.map.scen"), "--limit", "7"])
    assert "7/7 lengths match" in capsys.readouterr().out


def test_version_and_help(capsys):
    import tomllib

    import iapf

    r = run("--version")
    assert r.returncode == 0 and r.stdout == "iapf 0.2.0\n"
    # one version: the package's is the project's
    pyproject = Path(__file__).resolve().parents[2] / "pyproject.toml"
    assert tomllib.loads(pyproject.read_text())["project"]["version"] == iapf.__version__
    for cmd in (
        "demo",
        "plan",
        "scen",
        "show",
        "field",
        "animate",
        "export",
        "generate",
        "bench",
        "bench run",
        "bench summarize",
    ):
        # in this process: the subprocess above already shows the entry point works
        with pytest.raises(SystemExit) as stop:
            main([*cmd.split(), "--help"])
        assert stop.value.code == 0 and "examples:" in capsys.readouterr().out, cmd


def test_demo_writes_figures_and_table(tmp_path, capsys):
    code = main(["demo", "--out", str(tmp_path), "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    data = json.loads(out)
    names = sorted(p.name for p in tmp_path.glob("*.png"))
    assert "fig5_indoor.png" in names and len(names) == 7
    runs = {(x["scenario"], x["method"]): x["status"] for x in data["runs"]}
    assert runs[("indoor", "iapf")] == "reached" and runs[("indoor", "apf")] != "reached"
    assert all(runs[(n, "iapf")] == "reached" for n, _ in runs)
