"""The crowdnav suites: parsing, options, bad options, and the episodes they drive."""

import math

import numpy as np
import pyarrow as pa
import pytest

from iapf.errors import ParameterError
from iapf.experiments.design import Design, Episode
from iapf.experiments.drive_summary import DRIVE_HEADERS, drive_table_rows, summarize_drives
from iapf.experiments.driving import online_problem, replay, run_drive_episode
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


# --- the crowd measures in the records and the summary ----------------------------------


def _rows(rows):
    base = {"suite": "crowdnav:circle", "params": "", "seed": 0, "collided_with": None}
    base |= {"score": math.nan, "step_ms_mean": 1.0, "step_ms_p99": 2.0, "people": 5}
    return pa.Table.from_pylist(
        [base | {"episode": i, "scenario": f"c{i}"} | r for i, r in enumerate(rows)]
    )


def test_the_summary_pools_discomfort_as_crowdnav_does():
    t = _rows(
        [
            {"method": "iapf", "status": "reached", "time_s": 10.0, "steps": 200,
             "discomfort_steps": 10, "min_clearance_moving": 0.1, "length_m": 8.5},
            {"method": "iapf", "status": "reached", "time_s": 12.0, "steps": 240,
             "discomfort_steps": 0, "min_clearance_moving": 0.5, "length_m": 9.5},
            {"method": "iapf", "status": "collided", "collided_with": "moving", "time_s": 3.0,
             "steps": 60, "discomfort_steps": 20, "min_clearance_moving": -0.01, "length_m": 3.0},
            {"method": "iapf", "status": "error", "time_s": math.nan, "steps": 0,
             "discomfort_steps": 0, "min_clearance_moving": math.nan, "length_m": math.nan},
        ]
    )  # fmt: skip
    (g,) = summarize_drives(t)
    assert g.discomfort.value == 30 / 500  # steps in discomfort over all steps, pooled
    assert g.min_separation_m.value == pytest.approx((0.1 + 0.5 - 0.01) / 3)
    assert g.length_m.value == 9.0 and g.time_s.value == 11.0  # of the reached ones
    assert g.collision_moving.value == pytest.approx(1 / 3) and g.success.value == 2 / 3
    row = drive_table_rows([g])[0]
    assert row[DRIVE_HEADERS.index("discomfort %")] == "6.0"
    assert row[DRIVE_HEADERS.index("min sep m")] == "0.20"
    assert row[DRIVE_HEADERS.index("path m")] == "9.00"


def test_records_of_a_run_before_the_crowd_measures_still_summarise():
    t = _rows([{"method": "iapf", "status": "reached", "time_s": 10.0, "length_m": 8.0}])
    (g,) = summarize_drives(t)
    assert g.discomfort.n == 0 and math.isnan(g.min_separation_m.value)
    assert drive_table_rows([g])[0][DRIVE_HEADERS.index("discomfort %")] == "-"


def test_a_crowdnav_episode_records_its_crowd_measures():
    (p,) = parse_suite("crowdnav:circle:seeds=1000,visible=yes")
    ep = Episode(0, p, "iapf", (), 0, 0.0, True)
    row = run_drive_episode(ep)
    _, res = replay(ep)
    tr = res.trajectory
    assert row["protocol"] == "crowdnav" and row["people"] == 5 and row["error"] is None
    assert row["steps"] == len(tr) - 1
    expected = int(np.count_nonzero(tr.clearance_moving[:-2] < 0.2))
    assert row["discomfort_steps"] == expected
    assert row["discomfort"] == expected / row["steps"]
    assert row["min_clearance_moving"] == float(np.min(tr.clearance_moving))
