"""The command line against hostile and careless input: each class of issue 11, by many cases.

Classes: parameter values past their ranges (exit 2, one line, no traceback); TOML configs and
scenarios of the wrong shape; values misread or ignored (booleans, parameters a method does
not use, points given with a scenario, negative numbers, map-only options); strict JSON from
every ``--json``; figure formats; outputs over inputs, over other maps' images, into folders
and /proc; permissions; suites checked up front; MovingAI versions and blocked cells; a
closed stdout.
"""

from __future__ import annotations

import json
import os
import re
import stat
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from iapf.cli import main

DATA = Path(__file__).parents[1] / "data" / "movingai"
SCENARIO = "[world]\nsize = [10.0, 6.0]\n[task]\nstart = [1.0, 1.0]\ngoal = [9.0, 5.0]\n"


def _run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[Any, str, list[str]]:
    try:
        code: Any = main(args)
    except SystemExit as exc:
        code = exc.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err.strip().splitlines()


def _bad_input(args: list[str], capsys: pytest.CaptureFixture[str], pattern: str) -> str:
    code, _, err = _run(args, capsys)
    assert code == 2, (args, err)
    errors = [ln for ln in err if "error:" in ln]
    assert len(errors) == 1 and not any("Traceback" in ln for ln in err), err
    assert re.search(pattern, errors[0]), errors[0]
    return errors[0]


def _strict(text: str) -> Any:
    def refuse(name: str) -> Any:
        raise AssertionError(f"{name} is not JSON")

    return json.loads(text, parse_constant=refuse)


# -- planning that ran out of memory, hung or raised: now one line, exit 2 ------------------
@pytest.mark.parametrize(
    ("setting", "pattern"),
    [
        ("max_iterations=1000000000000", r"max_iterations must lie in \[1, 100000\]"),
        ("grid_resolution=0.0001", r"grid_resolution must lie in \[0.001, 100\]"),
        (
            "grid_resolution=0.001",
            r"grid_resolution 0.001: 20 x 20 m .* over the limit of "
            r"16000000 cells",
        ),
        ("robot.step=1e-20", r"step must lie in \[0.0001, 100\]"),
        ("robot.step=1e308", r"step must lie in"),
        ("trap_radius=1e-12", r"trap_radius must lie in"),
        ("rho0=1e-300", r"rho0 must lie in \[0.001, 20\]"),
        ("rho0=1e308", r"rho0 must lie in"),
        ("n=1e6", r"n must lie in \[0, 10\]"),
        ("n=400", r"n must lie in"),
        ("eta=1e308", r"eta must lie in \[0, 1e\+15\]"),
        ("lookahead=1e-6", r"lookahead must lie in \[0.001, 1000\]"),
        ("xi=1e-300", r"xi must lie in"),
        ("robot.radius=1e9", r"radius must lie in \[0, 10\]"),
        ("max_replans=100000", r"max_replans must lie in \[0, 100\]"),
        ("max_iterations=99999999999999999999", r"integer beyond the 64-bit range|must lie in"),
        ("max_iterations=" + "9" * 400, r"max_iterations"),
        ("eta=nan", r"eta must be finite"),
        ("xi=inf", r"xi must be finite"),
        ("clearance_margin=-1", r"clearance_margin must be >= 0"),
        ("substep=0", r"substep must be > 0"),
        ("redirect_ramp=2", r"redirect_ramp must lie in \[0, 1\]"),
        ("safe_steps=0", r"safe_steps must be true or false"),
        ("goal_tolerance=1e9", r"goal_tolerance must lie in"),
    ],
)
def test_parameter_values_past_their_range(setting, pattern, capsys):
    line = _bad_input(["plan", "--scenario", "u-trap", "--set", setting], capsys, pattern)
    assert line.startswith(("iapf: error: --set: [", "iapf: error: grid_resolution"))
    assert len(line) < 200


def test_field_target_far_away_and_a_large_exponent(tmp_path, capsys):
    out = str(tmp_path / "f.png")
    _bad_input(
        ["field", "--scenario", "u-trap", "--target=1e308,1e308", "--out", out],
        capsys,
        r"--target \(1e\+308, 1e\+308\) lies outside the map",
    )
    _bad_input(
        ["field", "--scenario", "u-trap", "--set", "n=400", "--out", out],
        capsys,
        r"n must lie in \[0, 10\]",
    )
    assert not Path(out).exists()


# -- TOML of the wrong shape ------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ("planner = [1, 2]\n", r"planner must be a table \[planner\], got an array of tables"),
        ("[[planner]]\neta = 1\n", r"planner must be a table"),
        ('robot = "fast"\n', r"robot must be a table \[robot\], got str"),
        ("robot = 3\n", r"robot must be a table"),
        (b"[planner]\neta = 1 # \xff\n", r"not UTF-8 text"),
        ("[planner]\neta = " + "[" * 5000 + "]" * 5000 + "\n", r"nested too deeply"),
        ("[planner]\nmax_iterations = 99999999999999999999\n", r"beyond the 64-bit range"),
        ("[planner]\netta = 1\n", r"\[planner\] unknown parameter 'etta' \(did you mean 'eta'"),
        ("[robot]\nspeed = 1\n", r"\[robot\] unknown parameter 'speed'"),
        ('[planner]\nsettle_lateral = "false"\n', r"settle_lateral must be true or false"),
        ('[planner]\nglobal_planner = "bogus"\n', r"global_planner must be one of"),
        ("[planner]\neta = 1e400\n", r"eta must be finite"),
        ("[world]\nsize = 1\n", r"unknown table\(s\) \['world'\]"),
        ("[planner\n", r"not valid TOML"),
    ],
)
def test_config_files_of_the_wrong_shape_are_named(tmp_path, text, pattern, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_bytes(text if isinstance(text, bytes) else text.encode())
    line = _bad_input(
        ["plan", "--scenario", "u-trap", "--config", str(cfg), "--method", "apf"], capsys, pattern
    )
    assert str(cfg) in line  # errors about a config file name it


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        (SCENARIO.replace("[10.0, 6.0]", "[true, 6.0]"), r"size must be \[width, height\]"),
        (SCENARIO.replace("[10.0, 6.0]", "[1e308, 1e308]"), r"at most 1e\+06 m a side"),
        (SCENARIO.replace("[1.0, 1.0]", "[true, 1.0]"), r"start must be \[x, y\], two numbers"),
        (SCENARIO.replace("[1.0, 1.0]", '["1", "1"]'), r"start must be \[x, y\]"),
        (SCENARIO + '[planner]\nsettle_lateral = "off"\n', r"settle_lateral must be true or"),
        ("planner = [1, 2]\n" + SCENARIO, r"planner must be a table"),
        ("[[world]]\nsize = [1, 1]\n", r"world must be a table"),
        (SCENARIO.replace("[task]", "task = 3\n[other]"), r"unknown key|task"),
    ],
)
def test_scenario_files_of_the_wrong_shape_are_named(tmp_path, text, pattern, capsys):
    f = tmp_path / "s.toml"
    f.write_text(text)
    line = _bad_input(["plan", "--scenario", str(f)], capsys, pattern)
    assert str(f) in line and len(line) < 300


@pytest.mark.parametrize("name", ["", " ", "\t"])
def test_an_empty_scenario_name(name, capsys):
    _bad_input(["plan", "--scenario", name], capsys, r"--scenario needs a TOML file or a built-in")


# -- values silently misread or ignored ------------------------------------------------------
@pytest.mark.parametrize("value", ["off", "no", '"false"', "0", "1", "yes", "False", "[true]"])
def test_booleans_take_true_or_false_only(value, capsys):
    _bad_input(
        ["plan", "--scenario", "corridor", "--set", f"settle_lateral={value}"],
        capsys,
        r"settle_lateral must be true or false",
    )
    _bad_input(
        [
            "bench",
            "run",
            "builtin:gnron",
            "--grid",
            f"settle_lateral=true,{value}",
            "--workers",
            "0",
            "--out",
            "never",
        ],
        capsys,
        r"settle_lateral must be true or",
    )


def test_booleans_true_and_false_reach_the_run(capsys):
    # whole steps towards a point 2 m ahead: settling keeps the corridor walk straight
    turning = {}
    for value in ("true", "false"):
        code, out, _ = _run(
            [
                "plan",
                "--scenario",
                "corridor",
                "--set",
                f"settle_lateral={value}",
                "--set",
                "substep=0.3",
                "--set",
                "lookahead=2",
                "--json",
            ],
            capsys,
        )
        assert code in (0, 1)
        turning[value] = _strict(out)["smoothness_sum"]
    assert turning["false"] > 5 * turning["true"]


@pytest.mark.parametrize("method", ["apf", "astar"])
def test_a_bad_value_for_a_parameter_the_method_ignores_is_an_error(method, capsys):
    for setting in ("global_planner=bogus", "targets=always", "n=-1", "heuristic=manhattan"):
        _bad_input(
            ["plan", "--scenario", "gnron", "--method", method, "--set", setting],
            capsys,
            r"must be|must lie",
        )


def test_a_parameter_the_method_does_not_use_is_named_in_a_warning(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[planner]\nn = 3\n[robot]\nstep = 0.2\n")
    code, _, err = _run(
        [
            "plan",
            "--scenario",
            "gnron",
            "--method",
            "astar",
            "--config",
            str(cfg),
            "--set",
            "eta=4",
            "--set",
            "clearance_margin=0.1",
        ],
        capsys,
    )
    assert code == 0
    assert err == [
        f"iapf: warning: --method astar does not use n ({cfg}), robot.step ({cfg}), "
        "eta (--set); it has no effect on this run"
    ]
    code, _, err = _run(
        ["plan", "--scenario", "gnron", "--method", "apf", "--set", "global_planner=jps"], capsys
    )
    assert code == 1 and "does not use global_planner (--set)" in err[0]
    code, _, err = _run(["plan", "--scenario", "gnron", "--set", "eta=4"], capsys)
    assert code == 0 and err == []  # every parameter given is used: nothing said


def test_points_given_with_a_scenario_replace_its_own(capsys):
    code, out, _ = _run(
        [
            "plan",
            "--scenario",
            "u-trap",
            "--start",
            "1,1",
            "--goal",
            "2,2",
            "--method",
            "astar",
            "--json",
        ],
        capsys,
    )
    data = _strict(out)
    assert code == 0 and data["path"][0] == [1.0, 1.0] and data["path"][-1] == [2.0, 2.0]
    code, out, _ = _run(
        ["plan", "--scenario", "u-trap", "--goal", "5,10", "--json", "--method", "astar"], capsys
    )
    assert _strict(out)["path"][0] == [3.0, 10.0] and _strict(out)["path"][-1] == [5.0, 10.0]


@pytest.mark.parametrize(
    ("points", "pattern"),
    [
        (["--start", "abc"], r"--start must be X,Y in metres, got 'abc'"),
        (["--start", "1,2,3"], r"--start must be X,Y"),
        (["--goal", "nan,1"], r"--goal must be X,Y in metres"),
        (["--goal", "1e400,1"], r"--goal must be finite"),
        (["--goal", "1_0,2"], r"--goal must be X,Y"),
        (["--start", "-5,3"], r"start \(-5.0, 3.0\) lies outside the map"),
        (["--start", "3,10", "--goal", "3,10"], r"start and goal are the same point"),
        (["--start", "12,10"], r"start \(12.0, 10.0\) lies inside an obstacle"),
        (["--resolution", "0.5"], r"--resolution applies to --map only"),
        (["--origin", "-2,-1"], r"--origin applies to --map only"),
        (["--unknown", "free"], r"--unknown applies to --map only"),
    ],
)
def test_points_and_map_options_with_a_scenario_are_checked(points, pattern, capsys):
    _bad_input(["plan", "--scenario", "u-trap", *points], capsys, pattern)


def _image(tmp_path: Path) -> Path:
    pixels = np.full((20, 30), 254, np.uint8)
    pixels[5:15, 12:15] = 0
    Image.fromarray(pixels).save(tmp_path / "m.png")
    return tmp_path / "m.png"


@pytest.mark.parametrize(
    "args",
    [
        ["--origin", "-2,-1", "--start", "-1.5,-0.5", "--goal", "0.5,0.5"],
        ["--origin=-2,-1", "--start=-1.5,-0.5", "--goal", "0.5,0.5"],
        ["--origin", "-2.5e0,-1", "--start", "-2,-0.5", "--goal", "-.5,0.25"],
        ["--origin", "-3,-2", "--start", "-2.5,-1.5", "--goal", "-0.5,-0.25"],
    ],
)
def test_negative_numbers_are_values(tmp_path, args, capsys):
    code, out, err = _run(
        [
            "plan",
            "--map",
            str(_image(tmp_path)),
            "--resolution",
            "0.1",
            *args,
            "--json",
            "--method",
            "astar",
        ],
        capsys,
    )
    assert code == 0, err


def test_negative_numbers_on_every_numeric_option(tmp_path, capsys):
    m = str(_image(tmp_path))
    for args, pattern in (
        (
            ["plan", "--map", m, "--resolution", "-0.1", "--start", "1,1", "--goal", "2,1"],
            r"--resolution must be > 0, got -0.1",
        ),
        (["plan", "--scenario", "gnron", "--robot-radius", "-0.5"], r"radius must be >= 0"),
        (
            ["scen", str(DATA / "arena2.map"), str(DATA / "arena2.map.scen"), "--limit", "-1"],
            r"--limit must be >= 1, got -1",
        ),
        (
            ["bench", "run", "builtin", "--perturb", "-1", "--out", "x"],
            r"--perturb must be a distance >= 0",
        ),
        (
            ["bench", "run", "builtin", "--workers", "-2", "--out", "x"],
            r"--workers must be >= 0, got -2",
        ),
        (
            ["generate", "--out", str(tmp_path / "g"), "--seeds", "0", "--pairs", "-1"],
            r"pairs must be >= 1, got -1",
        ),
        (["generate", "--out", str(tmp_path / "g"), "--seeds", "-3"], r"--seeds: expected"),
        (["animate", "--scenario", "gnron", "--fps", "-5"], r"--fps must lie in \[1, 100\]"),
        (["field", "--scenario", "gnron", "--target", "-1,-1"], r"--target \(-1, -1\) lies"),
    ):
        _bad_input(args, capsys, pattern)
    assert not (tmp_path / "g").exists()


@pytest.mark.parametrize("value", ["1_0", "+3", "0x10", "\u0663", " ", "", "1e", "--", "inf"])
def test_numbers_are_plain_decimals(value, capsys):
    _bad_input(
        ["scen", str(DATA / "arena2.map"), str(DATA / "arena2.map.scen"), "--limit", value],
        capsys,
        r"argument --limit|expected one argument",
    )


def test_scen_versions_and_blocked_cells(tmp_path, capsys):
    m = tmp_path / "t.map"
    m.write_text("type octile\nheight 3\nwidth 4\nmap\n.@..\n....\n....\n")
    line = "\tt.map\t4\t3\t0\t0\t3\t2\t3.82842712\n"
    for version in ("version 2", "version 0", "version 1.5", "version", "Version 2.0"):
        s = tmp_path / "v.scen"
        s.write_text(f"{version}\n0{line}")
        _bad_input(["scen", str(m), str(s)], capsys, r"v.scen:1: expected 'version 1', got")
    s.write_text(f"version 1.0\n0{line}")
    assert _run(["scen", str(m), str(s)], capsys)[0] in (0, 1)  # read: version 1.0 is 1
    for fields, label, cell in (
        ("1\t0\t3\t2", "start", "(1, 0)"),
        ("0\t0\t1\t0", "goal", "(1, 0)"),
        ("9\t0\t3\t2", "start", "(9, 0)"),
    ):
        s.write_text(f"version 1\n0\tt.map\t4\t3\t{fields}\t3\n")
        _bad_input(
            ["scen", str(m), str(s)],
            capsys,
            rf"v.scen:2: {label} \{cell[:-1]}\) lies (on a blocked cell of|outside)",
        )
        suite = tmp_path / "t.map.scen"  # a suite finds the map by the name
        suite.write_text(s.read_text())
        _bad_input(
            ["bench", "run", str(suite), "--workers", "0", "--out", str(tmp_path / "r")],
            capsys,
            rf"{label} .* lies",
        )
    assert not (tmp_path / "r").exists()


# -- strict JSON from every --json ----------------------------------------------------------
def test_every_json_output_is_strict_json(tmp_path, capsys):
    m = _image(tmp_path)
    (tmp_path / "s.toml").write_text(SCENARIO)
    walled = tmp_path / "walled.toml"
    walled.write_text(SCENARIO.replace("[world]\n", "[world]\nrectangles = [[4, 0, 5, 6]]\n"))
    runs = [
        ["plan", "--scenario", str(walled), "--method", "apf"],  # no path: NaN, inf before
        ["plan", "--scenario", "wall", "--method", "apf"],
        ["plan", "--scenario", "gnron", "--set", "max_iterations=1"],
        ["plan", "--scenario", "gnron", "--method", "astar"],
        ["plan", "--map", str(m), "--resolution", "0.1", "--start", "0.5,0.5", "--goal", "2.9,1.9"],
        ["scen", str(DATA / "arena2.map"), str(DATA / "arena2.map.scen"), "--limit", "3"],
        ["show", "--scenario", "gnron", "--out", str(tmp_path / "s.png")],
        ["field", "--scenario", "gnron", "--out", str(tmp_path / "f.png")],
        [
            "animate",
            "--scenario",
            "gnron",
            "--out",
            str(tmp_path / "a.gif"),
            "--set",
            "max_iterations=5",
            "--method",
            "apf",
        ],
        ["export", "--scenario", str(tmp_path / "s.toml"), "--out", str(tmp_path / "e.yaml")],
        ["generate", "--out", str(tmp_path / "g"), "--seeds", "0", "--size", "8x8"],
        [
            "bench",
            "run",
            "builtin:wall",
            "--methods",
            "apf",
            "--workers",
            "0",
            "--progress",
            "off",
            "--out",
            str(tmp_path / "r"),
        ],
        ["bench", "summarize", str(tmp_path / "r"), "--no-report"],
        ["bench", "summarize", str(tmp_path / "r"), "--out", str(tmp_path / "sum")],
    ]
    for args in runs:
        code, out, err = _run([*args, "--json"], capsys)
        assert code in (0, 1), (args, err)
        data = _strict(out)
        assert isinstance(data, dict)
    no_path = _strict(_run(runs[0] + ["--json"], capsys)[1])
    assert no_path["length_ratio"] is None and no_path["shortest_length"] is None
    code, _, _ = _run(runs[0] + ["--out", str(tmp_path / "p.json")], capsys)
    assert _strict((tmp_path / "p.json").read_text())["length_ratio"] is None
    _strict((tmp_path / "sum" / "summary.json").read_text())


# -- figures in the format their suffix names -------------------------------------------------
MAGIC = {
    ".png": b"\x89PNG",
    ".pdf": b"%PDF",
    ".svg": b"<?xml",
    ".jpg": b"\xff\xd8",
    ".eps": b"%!PS",
    ".tif": b"II*\x00",
}


@pytest.mark.parametrize("suffix", sorted(MAGIC))
def test_figures_are_written_in_the_format_of_their_suffix(tmp_path, suffix, capsys):
    fig = tmp_path / f"fig{suffix}"
    assert _run(["plan", "--scenario", "gnron", "--plot", str(fig)], capsys)[0] == 0
    assert fig.read_bytes().startswith(MAGIC[suffix])
    assert _run(["show", "--scenario", "gnron", "--out", str(fig)], capsys)[0] == 0
    assert fig.read_bytes().startswith(MAGIC[suffix])


@pytest.mark.parametrize("name", ["fig.txt", "fig", "fig.gif", "fig.yaml", "fig.png.bak"])
def test_a_figure_suffix_that_names_no_format_is_refused_before_planning(tmp_path, name, capsys):
    fig = tmp_path / name
    _bad_input(
        ["plan", "--scenario", "gnron", "--plot", str(fig)],
        capsys,
        r"--plot .*: the suffix must name a format: \.png, \.pdf",
    )
    _bad_input(["field", "--scenario", "gnron", "--out", str(fig)], capsys, r"--out .*suffix")
    assert not fig.exists()


# -- outputs that destroyed inputs or lied about where they were ------------------------------
def _ros(tmp_path: Path, stem: str = "ok") -> Path:
    pixels = np.full((20, 30), 254, np.uint8)
    Image.fromarray(pixels).save(tmp_path / f"{stem}.pgm")
    y = tmp_path / f"{stem}.yaml"
    y.write_text(
        f"image: {stem}.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return y


def test_no_command_writes_over_its_own_input(tmp_path, capsys):
    y = _ros(tmp_path)
    m = _image(tmp_path)
    s = tmp_path / "room.toml"
    s.write_text(SCENARIO)
    c = tmp_path / "c.json"
    c.write_text("{}")
    os.symlink(y, tmp_path / "link.yaml")
    snapshot = {p: p.read_bytes() for p in (y, m, s, tmp_path / "ok.pgm")}
    mp = ["--start", "0.5,0.5", "--goal", "2.5,1.5"]
    for args, pattern in (
        (["plan", "--map", str(y), *mp, "--out", str(y)], r"--out .*ok.yaml is an input"),
        (["plan", "--map", str(tmp_path / "link.yaml"), *mp, "--out", str(y)], r"is an input"),
        (["plan", "--map", str(y), *mp, "--out", str(tmp_path / "." / "ok.yaml")], r"an input"),
        (
            ["plan", "--map", str(m), "--resolution", "0.1", *mp, "--plot", str(m)],
            r"--plot .*m.png is an input",
        ),
        (["show", "--map", str(m), "--resolution", "0.1", *mp, "--out", str(m)], r"is an input"),
        (
            [
                "plan",
                "--scenario",
                str(s),
                "--out",
                str(tmp_path / "p.csv"),
                "--plot",
                str(tmp_path / "p.csv"),
            ],
            r"--plot .*suffix",
        ),
        (
            [
                "plan",
                "--scenario",
                str(s),
                "--out",
                str(tmp_path / "p.json"),
                "--plot",
                str(tmp_path / "p.png"),
                "--config",
                str(s),
            ],
            r"unknown table",
        ),
        (["export", "--scenario", str(s), "--out", str(s)], r"--out must end in .yaml or .yml"),
        (["export", "--scenario", str(y.with_suffix(".toml")), "--out", str(y)], r"No such file"),
    ):
        _bad_input(args, capsys, pattern)
    assert {p: p.read_bytes() for p in snapshot} == snapshot
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "c.json",
        "link.yaml",
        "m.png",
        "ok.pgm",
        "ok.yaml",
        "room.toml",
    ]


def test_export_replaces_its_own_image_but_not_another_maps(tmp_path, capsys):
    (tmp_path / "s.toml").write_text(SCENARIO)
    s = str(tmp_path / "s.toml")
    assert _run(["export", "--scenario", s, "--out", str(tmp_path / "u.yaml")], capsys)[0] == 0
    assert _run(["export", "--scenario", s, "--out", str(tmp_path / "u.yaml")], capsys)[0] == 0
    image = (tmp_path / "u.pgm").read_bytes()
    _bad_input(
        ["export", "--scenario", s, "--resolution", "0.1", "--out", str(tmp_path / "u.yml")],
        capsys,
        r"would replace .*u.pgm, which .*u.yml does not",
    )
    assert (tmp_path / "u.pgm").read_bytes() == image and not (tmp_path / "u.yml").exists()
    assert (
        _run(
            [
                "export",
                "--scenario",
                s,
                "--resolution",
                "0.1",
                "--out",
                str(tmp_path / "u.yml"),
                "--force",
            ],
            capsys,
        )[0]
        == 0
    )
    _bad_input(
        ["export", "--scenario", s, "--out", str(tmp_path / "u.txt")],
        capsys,
        r"--out must end in .yaml or .yml, got",
    )


def test_generate_replaces_files_only_with_force(tmp_path, capsys):
    out = tmp_path / "g"
    args = ["generate", "--out", str(out), "--seeds", "0-1", "--size", "8x8"]
    assert _run(args, capsys)[0] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    _bad_input(args, capsys, r"would replace .*floor-0-0.toml and 1 more; use --force")
    assert _run([*args, "--force"], capsys)[0] == 0
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    _bad_input(
        ["generate", "--out", str(out), "--seeds", "1-2", "--size", "8x8"],
        capsys,
        r"floor-1-0.toml",
    )
    assert sorted(p.name for p in out.iterdir()) == ["floor-0-0.toml", "floor-1-0.toml"]
    _bad_input(
        ["generate", "--out", str(tmp_path / "t"), "--seeds", "0", "--resolution", "0.1"],
        capsys,
        r"--resolution applies to --format ros",
    )


def test_a_failing_floor_leaves_nothing_behind(tmp_path, capsys):
    out = tmp_path / "g"
    # seed 0 fits a 4 x 4 m floor with min_distance 5? No: it fails after nothing; the ROS
    # layout writes seed 0's map, then fails on the tiny floor of seed 1 only if it fails:
    # a robot too large for every door fails at the first floor
    _bad_input(
        ["generate", "--out", str(out), "--seeds", "0-3", "--size", "4x4", "--format", "ros"],
        capsys,
        r"no start/goal pair",
    )
    assert not out.exists()


def _mode(p: Path) -> int:
    return stat.S_IMODE(p.stat().st_mode)


def test_every_writer_gives_the_usual_permissions(tmp_path, capsys):
    umask = os.umask(0o022)
    try:
        (tmp_path / "s.toml").write_text(SCENARIO)
        s = str(tmp_path / "s.toml")
        for args in (
            ["export", "--scenario", s, "--out", str(tmp_path / "e.yaml")],
            ["export", "--scenario", s, "--out", str(tmp_path / "p.yaml"), "--image", "png"],
            [
                "generate",
                "--out",
                str(tmp_path / "g"),
                "--seeds",
                "0",
                "--format",
                "ros",
                "--size",
                "8x8",
            ],
            ["generate", "--out", str(tmp_path / "t"), "--seeds", "0", "--size", "8x8"],
            [
                "plan",
                "--scenario",
                "gnron",
                "--out",
                str(tmp_path / "p.csv"),
                "--plot",
                str(tmp_path / "p.pdf"),
            ],
            ["plan", "--scenario", "gnron", "--out", str(tmp_path / "p.json")],
            ["plan", "--scenario", "gnron", "--out", str(tmp_path / "path.yaml")],
            [
                "animate",
                "--scenario",
                "gnron",
                "--out",
                str(tmp_path / "a.gif"),
                "--set",
                "max_iterations=5",
            ],
        ):
            assert _run(args, capsys)[0] in (0, 1), args
    finally:
        os.umask(umask)
    files = [p for p in tmp_path.rglob("*") if p.is_file() and p.name != "s.toml"]
    assert len(files) >= 12
    assert {p.name: _mode(p) for p in files} == {p.name: 0o644 for p in files}


@pytest.mark.parametrize(
    "where",
    ["folder.csv", "folder/x.csv/y.csv", "/proc/x.csv", "/proc/self/x.csv", "/dev/null/x.csv"],
)
def test_write_errors_name_the_users_path_not_a_temporary_one(tmp_path, where, capsys):
    (tmp_path / "folder.csv").mkdir()
    (tmp_path / "folder").mkdir()
    (tmp_path / "folder" / "x.csv").write_text("a file, not a folder")
    target = where if where.startswith("/") else str(tmp_path / where)
    line = _bad_input(["plan", "--scenario", "gnron", "--out", target], capsys, re.escape(target))
    assert ".tmp" not in line
    assert not [p for p in tmp_path.rglob(".*tmp")]


@pytest.mark.parametrize(
    "args",
    [
        ["plan", "--scenario", "gnron", "--out", "a\x00.csv"],
        ["generate", "--out", "\x00", "--seeds", "0"],
        ["bench", "run", "builtin", "--out", "r\x00"],
        ["export", "--scenario", "gnron", "--out", "e\x00.yaml"],
        ["show", "--scenario", "g\x00"],
        ["plan\x00"],
    ],
)
def test_a_nul_byte_in_any_argument_is_one_line(tmp_path, args, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _bad_input(args, capsys, r"argument '.*\\x00.*' holds a NUL byte")
    assert list(tmp_path.iterdir()) == []


def test_a_single_file_suite_is_checked_before_the_first_episode(tmp_path, capsys):
    for text, pattern in (
        (SCENARIO.replace("[9.0, 5.0]", "[1.0, 1.0]"), r"start and goal are the same point"),
        ("[world\n", r"not valid TOML"),
        (SCENARIO + "[planner]\neta = -1\n", r"eta must be >= 0"),
    ):
        f = tmp_path / "one.toml"
        f.write_text(text)
        _bad_input(
            ["bench", "run", str(f), "--workers", "0", "--out", str(tmp_path / "r")],
            capsys,
            pattern,
        )
        assert not (tmp_path / "r").exists()


def test_invalid_map_yaml_and_images_are_one_accurate_line(tmp_path, capsys):
    (tmp_path / "folder").mkdir()
    os.mkfifo(tmp_path / "fifo")
    os.symlink("loop2", tmp_path / "loop1")
    os.symlink("loop1", tmp_path / "loop2")
    base = (
        "resolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
        "free_thresh: 0.196\n"
    )
    for image, pattern in (
        ("[m.pgm", r"not valid YAML: .*\(line \d+, column \d+\)"),
        ("folder", r"image file .*folder' is a directory, not a regular file"),
        ("fifo", r"image file .*fifo' is a FIFO, not a regular file"),
        ("/dev/zero", r"image file '/dev/zero' is a character device, not a regular file"),
        ("loop1", r"image file .*loop1' cannot be opened: Too many levels of symbolic links"),
        ("nothere.pgm", r"image file .*nothere.pgm' does not exist"),
    ):
        y = tmp_path / "m.yaml"
        y.write_text(f"image: {image}\n{base}")
        _bad_input(["plan", "--map", str(y), "--start", "1,1", "--goal", "2,2"], capsys, pattern)


def test_a_closed_stdout_is_a_quiet_normal_end():
    for args in (
        ["plan", "--scenario", "indoor", "--json"],
        ["plan", "--help"],
        ["scen", str(DATA / "arena2.map"), str(DATA / "arena2.map.scen")],
    ):
        r = subprocess.run(
            f"{sys.executable} -m iapf.cli {' '.join(args)} | head -c 10",
            shell=True,
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert len(r.stdout) == 10 and r.stderr == "", (args, r.stderr)
