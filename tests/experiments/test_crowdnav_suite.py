"""The crowdnav suites: parsing, options, bad options, and the episodes they drive."""

import pytest

from iapf.errors import ParameterError
from iapf.experiments.design import Design
from iapf.experiments.driving import online_problem
from iapf.experiments.suites import parse_suite


def test_defaults_are_crowdnavs_500_test_cases_invisible_holonomic():
    problems = parse_suite("crowdnav:circle")
    assert len(problems) == 500
    assert (problems[0].name, problems[-1].name) == ("circle-1000", "circle-1499")
    assert problems[0].source == ("crowdnav", "circle", 1000, 5, False, "holonomic", "270")
    assert problems[0].people == 5


def test_options():
    p = parse_suite("crowdnav:square:people=3,seeds=1,4-5,visible=yes,robot=unicycle,laser=360")
    assert [q.name for q in p] == ["square-1", "square-4", "square-5"]
    assert p[0].source == ("crowdnav", "square", 1, 3, True, "unicycle", "360")


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("crowdnav", r"expected crowdnav:circle or crowdnav:square .*got ''"),
        ("crowdnav:cirle", r"expected .*got 'cirle' \(did you mean 'circle'\?\)"),
        ("crowdnav:circle:people=0", r"people must be an integer in \[1, 15\] for circle"),
        ("crowdnav:square:people=41", r"people must be an integer in \[1, 40\] for square"),
        ("crowdnav:circle:people=five", r"people must be an integer .* got 'five'"),
        ("crowdnav:circle:visible=maybe", r"visible must be one of yes, no, got 'maybe'"),
        ("crowdnav:circle:robot=car", r"robot must be one of holonomic, unicycle, got 'car'"),
        ("crowdnav:circle:laser=180", r"laser must be one of 270, 360, got '180'"),
        ("crowdnav:circle:peeple=3", r"unknown key 'peeple' \(did you mean 'people'\?\)"),
        ("crowdnav:circle:people=3,people=4", r"people is given twice"),
        ("crowdnav:circle:people", r"expected KEY=VALUE, got 'people'"),
        ("crowdnav:circle:seeds=5-2", r"seeds: range '5-2' runs backwards"),
    ],
)
def test_bad_options_get_one_clear_message(spec, message):
    with pytest.raises(ParameterError, match=f"^suite {spec!r}: {message}"):
        parse_suite(spec)


def test_offline_planning_refuses_the_people():
    d = Design(suites=("crowdnav:circle:seeds=1000",), methods=("iapf",))
    with pytest.raises(ParameterError, match="people walk only in online episodes"):
        d.problems()


def test_online_problem_is_the_case_under_crowdnavs_protocol():
    (p,) = parse_suite("crowdnav:circle:seeds=1000,robot=unicycle")
    sc, protocol = online_problem(p, {"a_max": 3.0}, {"beams": 541})
    assert (protocol.name, protocol.goal_tolerance) == ("crowdnav", 0.3)
    assert sc.name == "circle-1000" and len(sc.people) == 5
    assert (sc.robot.kind, sc.robot.radius, sc.robot.a_max) == ("unicycle", 0.3, 3.0)
    assert sc.laser.beams == 541 and sc.time_limit == 24.025
    assert sc.people[0].start == (15.0 - 2.6625559084662678, 15.0 - 2.837985290326649)
