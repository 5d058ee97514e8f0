"""The dynabarn suite: the challenge's DynaBARN worlds under its protocol
(iapf.experiments.suites, iapf.experiments.driving)."""

import math

import pytest

from iapf import ParameterError
from iapf.cli import main
from iapf.experiments import Design, InProcess, load_records, run_experiment
from iapf.experiments.driving import barn_score, online_problem
from iapf.experiments.suites import parse_suite


def test_the_suite_names_all_60_worlds_or_the_ones_asked_for():
    every = parse_suite("dynabarn")
    assert [p.name for p in every] == [f"dynabarn-{w}" for w in range(60)]
    some = parse_suite("dynabarn:worlds=0-2,7")
    assert [p.source for p in some] == [("dynabarn", w, 0.0) for w in (0, 1, 2, 7)]
    late = parse_suite("dynabarn:delay=12.5,worlds=4")
    assert [p.source for p in late] == [("dynabarn", 4, 12.5)]
    assert some[3].people == 6  # world 7's cylinders


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("dynabarn:worlds=60", "DynaBARN has worlds 0 to 59, got 60"),
        ("dynabarn:worlds=3-1", "range '3-1' runs backwards"),
        ("dynabarn:worlds=a", "expected integers like 0-9"),
        ("dynabarn:seeds=1", r"expected worlds=A-B or delay=SECONDS .*, got 'seeds=1'"),
        ("dynabarn:delay=-2", r"delay is seconds in \[0, 1000\], got -2.0"),
        ("dynabarn:delay=soon", "delay: expected a number, got 'soon'"),
        ("dynabarn:worlds=1,worlds=2", "worlds is given twice"),
        ("dynabarn:", "name worlds=A-B after the colon, or nothing"),
    ],
)
def test_bad_options_get_one_message(spec, message):
    with pytest.raises(ParameterError, match=message):
        parse_suite(spec)


def test_the_command_line_refuses_a_bad_world_and_planning_without_drive(tmp_path, capsys):
    out = str(tmp_path / "r")
    assert main(["bench", "run", "dynabarn:worlds=99", "--drive", "--out", out]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "iapf: error: suite 'dynabarn:worlds=99': DynaBARN has worlds 0 to 59, got 99"
    assert main(["bench", "run", "dynabarn:worlds=1", "--out", out]) == 2
    assert "people walk only in online episodes (--drive)" in capsys.readouterr().err


def test_the_protocol_is_the_challenges_start_goal_and_limits():
    (p,) = parse_suite("dynabarn:worlds=3")
    sc, protocol = online_problem(p, {"v_max": 1.5}, {"beams": 360})
    assert (sc.start, sc.goal, sc.time_limit, sc.known) == (
        (11.0, 0.0, 3.14),
        (-9.0, 0.0),
        100.0,
        "none",
    )
    # the Jackal as for BARN: its box (inscribed 0.265 m), the grid's speed and beams
    assert (sc.robot.polygon, sc.robot.radius, sc.robot.v_max, sc.laser.beams) == (
        True,
        0.265,
        1.5,
        360,
    )
    disc, _ = online_problem(p, {"preset": "disc"}, {})
    assert (disc.robot.polygon, disc.robot.radius, disc.laser.beams) == (False, 0.25, 1081)
    assert (protocol.name, protocol.goal_tolerance, protocol.t_opt) == ("dynabarn", 1.0, 10.0)
    assert [q.kind for q in sc.people] == ["scripted"] * 8


def test_one_world_drives_to_an_end_status_with_its_score(tmp_path):
    d = Design(("dynabarn:worlds=5",), methods=("rpp",), drive=True)
    report = run_experiment(d, tmp_path, InProcess(), progress=False)
    assert report.complete and report.recorded == 1
    (r,) = load_records(tmp_path).to_pylist()
    assert r["status"] in ("reached", "collided", "timeout"), r
    assert (r["protocol"], r["people"], r["t_opt"], r["known"]) == ("dynabarn", 5, 10.0, "none")
    assert (r["start_x"], r["start_y"], r["goal_x"], r["goal_y"]) == (11.0, 0.0, -9.0, 0.0)
    assert r["score"] == barn_score(r["status"] == "reached", r["time_s"], 10.0)
    assert r["steps"] == round(r["time_s"] * 20)
    if r["status"] == "reached":
        assert r["final_distance_m"] <= 1.0 and r["time_s"] < 100.0 and r["score"] > 0
    elif r["status"] == "collided":
        assert r["collided_with"] in ("static", "moving") and r["score"] == 0.0
    else:
        assert r["time_s"] == 100.0 and math.isfinite(r["final_distance_m"])
