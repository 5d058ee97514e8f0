"""Online episodes in the experiment machinery (issue 14): suites, designs, the BARN and
floor protocols, records, resume, executors, the online summary, figures and gallery."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest

from iapf import ParameterError, ScenarioError
from iapf.cli import main
from iapf.experiments import Design, InProcess, LocalProcesses, load_records, run_experiment
from iapf.experiments.drive_summary import (
    format_drive_table,
    is_drive_records,
    summarize_drives,
)
from iapf.experiments.driving import (
    BARN_GOAL_TOLERANCE,
    barn_score,
    barn_start_time,
    check_drive_params,
    drive_applies,
    online_problem,
)
from iapf.experiments.gallery import worst_rows
from iapf.experiments.records import DRIVE_VOLATILE, schema_for
from iapf.experiments.suites import BARN_ENV, parse_suite
from iapf.online.presets import JACKAL
from iapf.scenarios.generate import random_floor

BARN = Path(__file__).parents[1] / "data" / "barn"
WORLDS = ["world_4", "world_158", "world_230", "world_262", "world_264", "world_286"]


def stable(table: pa.Table) -> pa.Table:
    return table.sort_by("episode").drop_columns(list(DRIVE_VOLATILE))


# --- suites ------------------------------------------------------------------------------


def test_a_barn_folder_is_its_pairs_with_barns_optimal_times(monkeypatch):
    problems = parse_suite(str(BARN))
    assert [p.name for p in problems][:6] == WORLDS and len(problems) == 8
    p = problems[0]
    assert p.source[0] == "barn" and p.source[4] == 0.25 and p.source[5] == 5.964313
    assert [q.source for q in parse_suite(f"barn:{BARN}")] == [q.source for q in problems]
    monkeypatch.setenv(BARN_ENV, str(BARN))
    assert len(parse_suite("barn")) == 8
    monkeypatch.delenv(BARN_ENV)
    with pytest.raises(ParameterError, match="set IAPF_BARN"):
        parse_suite("barn")
    with pytest.raises(ParameterError, match="holds no barn.csv"):
        parse_suite(f"barn:{BARN.parent / 'movingai'}")


def test_a_barn_row_without_an_optimal_time_is_bad_input(tmp_path):
    for f in BARN.glob("world_4.*"):
        (tmp_path / f.name).write_bytes(f.read_bytes())
    (tmp_path / "pairs.csv").write_text(
        "name,map,start_x,start_y,goal_x,goal_y,robot_radius\n"
        "world_4,world_4.yaml,-2.25,3.0,-2.25,13.0,0.25\n"
    )
    (tmp_path / "barn.csv").write_text("name,cylinders,ref_length_m,optimal_time_s\n")
    with pytest.raises(ScenarioError, match=r"pairs.csv:2: world_4 has no optimal time"):
        parse_suite(str(tmp_path))
    (tmp_path / "barn.csv").write_text("name,cylinders,ref_length_m,optimal_time_s\nw,1,2,x\n")
    with pytest.raises(ScenarioError, match=r"barn.csv:2: expected name,cylinders"):
        parse_suite(str(tmp_path))


def test_floors_take_people_and_online_names_the_builtin_online_scenarios():
    (p,) = parse_suite("floors:seeds=3,people=4")
    assert p.people == 4 and p.name == "floor-3-0"
    assert parse_suite("floors:seeds=3")[0].people == 0
    assert [q.name for q in parse_suite("online:lab-crowd,indoor-box")] == [
        "lab-crowd",
        "indoor-box",
    ]
    with pytest.raises(ParameterError, match=r"scenario 'lab-crwd' \(did you mean 'lab-crowd'"):
        parse_suite("online:lab-crwd")
    with pytest.raises(ParameterError, match="people walk only in online episodes"):
        Design(("floors:seeds=3,people=4",)).episodes()
    with pytest.raises(ParameterError, match="bad value for people"):
        parse_suite("floors:seeds=3,people=-1")


# --- designs -----------------------------------------------------------------------------


def test_an_online_design_crosses_each_key_with_the_controllers_that_have_it():
    d = Design(
        (str(BARN),),
        methods=("iapf", "dwa"),
        grid={"eta": [4, 8], "robot.v_max": [1.0, 1.5]},
        limit=1,
        seeds=(0, 1),
        drive=True,
    )
    eps = d.episodes()
    assert [(e.method, e.params_text, e.seed) for e in eps if e.method == "dwa"] == [
        ("dwa", "robot.v_max=1.0", 0),
        ("dwa", "robot.v_max=1.0", 1),
        ("dwa", "robot.v_max=1.5", 0),
        ("dwa", "robot.v_max=1.5", 1),
    ]
    assert len(eps) == 8 + 4 and all(e.drive for e in eps)
    assert drive_applies("apf", "eta") and not drive_applies("rpp", "eta")
    assert drive_applies("rpp", "laser.beams") and drive_applies("dwa", "planning.margin")
    assert Design.from_dict(json.loads(json.dumps(d.as_dict()))) == d
    assert "drive" not in Design(("builtin",)).as_dict()  # old manifests still match


def test_online_designs_check_every_value_before_the_first_episode():
    with pytest.raises(ParameterError, match=r"unknown controller 'teb'"):
        Design(("builtin",), methods=("teb",), drive=True)
    with pytest.raises(ParameterError, match=r"unknown method 'dwa'.*\(online: --drive\)"):
        Design(("builtin",), methods=("dwa",))
    with pytest.raises(
        ParameterError, match=r"--grid: robot\.v_max must lie in \(0, 10\] m/s, got -1"
    ):
        Design(("builtin",), methods=("rpp",), grid={"robot.v_max": [-1.0]}, drive=True)
    with pytest.raises(ParameterError, match=r"no controller of rpp has parameter 'eta'"):
        Design(("builtin",), methods=("rpp",), grid={"eta": [4]}, drive=True)
    with pytest.raises(ParameterError, match="--perturb moves the start and goal"):
        Design(("builtin",), methods=("rpp",), perturb=0.5, seeds=(0, 1), drive=True)
    with pytest.raises(ParameterError, match=r"^laser\.beams must lie in \[2, 10000\], got 1$"):
        check_drive_params("iapf", (("laser.beams", 1),))
    from iapf.experiments import parse_grid

    with pytest.raises(ParameterError, match=r"--grid: unknown parameter 'robot.vmax'"):
        parse_grid(["robot.vmax=1"], drive=True)
    assert parse_grid(["robot.v_max=1,1.5", "safe=0.3"], drive=True) == {
        "robot.v_max": [1, 1.5],
        "safe": [0.3],
    }


# --- protocols ---------------------------------------------------------------------------


def test_barn_problems_follow_barns_protocol():
    p = parse_suite(str(BARN))[0]
    sc, protocol = online_problem(p, {"v_max": 1.5}, {})
    assert sc.start == (-2.25, 3.0, 1.57) and sc.goal == (-2.25, 13.0)
    assert sc.known == "none" and sc.time_limit == 100.0
    # the Jackal as BARN runs it, by default: its footprint box and its UST-10
    assert sc.robot == replace(JACKAL.robot, v_max=1.5) and sc.laser == JACKAL.laser
    assert protocol.name == "barn" and protocol.goal_tolerance == BARN_GOAL_TOLERANCE == 1.0
    assert protocol.t_opt == 5.964313
    # robot.preset=disc: the folder's disc of 0.25 m and the default laser
    sc, _ = online_problem(p, {"v_max": 1.5, "preset": "disc"}, {"beams": 541})
    assert math.isclose(sc.laser.fov, 1.5 * math.pi) and sc.robot.kind == "unicycle"
    assert (sc.robot.radius, sc.robot.v_max, sc.robot.polygon) == (0.25, 1.5, False)
    assert sc.laser.beams == 541


def test_barns_clock_starts_when_the_robot_has_moved():
    t = np.array([0.0, 0.05, 0.1, 0.15, 0.2])
    pose = np.array([[0.0, 0.0, 0], [0.0, 0.05, 0], [0.0, 0.099, 0], [0.0, 0.1, 0], [0, 0.3, 0]])
    assert barn_start_time(t, pose) == 0.15  # 0.1 m from the start at the fourth pose
    assert barn_start_time(t, np.zeros((5, 3))) == 0.0  # it never moved


def test_floor_problems_know_the_walls_and_not_the_furniture():
    (p,) = parse_suite("floors:seeds=7,people=5")
    sc, protocol = online_problem(p, {}, {"beams": 361})
    ref = random_floor(7)[0]
    furniture = set(ref.world.rectangles) - set(sc.known_map.rectangles)
    assert furniture and set(sc.known_map.rectangles) < set(sc.truth.rectangles)
    assert sc.known == "map" and sc.random_people == 5 and sc.laser.beams == 361
    assert sc.start[:2] == ref.start and protocol.goal_tolerance == 0.25
    assert math.isnan(protocol.t_opt)


def test_barns_score():
    assert barn_score(True, 20.0, 6.0) == 0.3
    assert barn_score(True, 5.0, 6.0) == barn_score(True, 12.0, 6.0) == 0.5
    assert barn_score(True, 100.0, 6.0) == 0.125 and barn_score(False, 20.0, 6.0) == 0.0
    assert math.isnan(barn_score(True, 20.0, math.nan))


# --- running -----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def barn_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("barn")
    d = Design(
        (str(BARN),), methods=("iapf", "rpp"), limit=2, drive=True, grid={"robot.preset": ["disc"]}
    )
    report = run_experiment(d, folder, InProcess(), progress=False)
    return folder, d, report


def test_online_records_hold_the_protocols_measures(barn_run):
    folder, d, report = barn_run
    assert report.complete and report.recorded == 4
    t = load_records(folder)
    assert is_drive_records(t) and t.schema.names == schema_for(d.grid, drive=True).names
    for r in t.to_pylist():
        assert r["status"] == "reached" and r["collided_with"] is None, r
        assert r["protocol"] == "barn" and r["known"] == "none" and r["people"] == 0
        assert 0.0 < r["score"] <= 0.5
        assert r["score"] == barn_score(True, r["time_s"], r["t_opt"])
        assert r["final_distance_m"] <= 1.0 and r["min_clearance_static"] > 0
        assert r["steps"] == round(r["drive_time_s"] * 20)
        # BARN's clock starts at 0.1 m (a still world: the passage gate holds the robot one
        # control period at most, the rest is turning and speeding up)
        assert 0.0 < r["drive_time_s"] - r["time_s"] <= 1.5
        assert r["step_ms_p99"] >= r["step_ms_mean"] > 0
        assert r["robot_radius"] == r["robot_circumscribed"] == 0.25 and r["footprint"] is None
    again = run_experiment(d, folder, InProcess(), progress=False)
    assert again.already == 4 and again.recorded == 0  # resumed: nothing runs twice


def test_online_records_are_the_same_on_local_workers(barn_run, tmp_path):
    folder, d, _ = barn_run
    run_experiment(d, tmp_path, LocalProcesses(2), progress=False)
    assert stable(load_records(tmp_path)).equals(stable(load_records(folder)))


# --- summaries ---------------------------------------------------------------------------


def _records(rows: list[dict]) -> pa.Table:
    base = {"suite": "s", "params": "", "seed": 0, "collided_with": None, "people": 0}
    base |= {"score": 0.0, "t_opt": 6.0, "step_ms_mean": 1.0, "step_ms_p99": 2.0}
    full = [base | {"episode": i, "scenario": f"w{i}"} | r for i, r in enumerate(rows)]
    return pa.Table.from_pylist(full)


def test_the_online_summary_counts_as_barn_does():
    t = _records(
        [
            {"method": "iapf", "status": "reached", "time_s": 12.0, "score": 0.5},
            {"method": "iapf", "status": "reached", "time_s": 24.0, "score": 0.25},
            {"method": "iapf", "status": "collided", "time_s": 3.0, "collided_with": "moving"},
            {"method": "iapf", "status": "stuck", "time_s": 40.0},
            {"method": "iapf", "status": "error", "time_s": math.nan, "score": math.nan},
            {"method": "dwa", "status": "timeout", "time_s": 100.0},
        ]
    )
    g, dwa = summarize_drives(t)
    assert (g.episodes, g.valid) == (5, 4) and g.success.value == 0.5
    assert g.collision.value == 0.25 and g.collision_moving.value == 0.25
    assert g.collision_static.value == 0.0 and g.timeout.value == 0.25  # stuck counts
    assert g.score.value == 0.1875 and g.time_s.value == 18.0 and g.median_time_s == 18.0
    assert dwa.timeout.value == 1.0 and dwa.label == "DWA" and g.label == "IAPF"
    text = format_drive_table([g, dwa])
    assert "IAPF" in text and "0.188" in text and "0/1" in text
    assert [r["status"] for r in worst_rows(t, g, 3)] == ["collided", "stuck", "reached"]


def test_summarize_writes_the_online_report_and_replays_the_worst(barn_run, tmp_path, capsys):
    folder, _, _ = barn_run
    out = tmp_path / "report"
    assert main(["bench", "summarize", str(folder), "--out", str(out), "--gallery", "1"]) == 0
    text = capsys.readouterr().out
    assert "IAPF" in text and "RPP" in text and "score" in text
    for name in ("rates.png", "time_to_goal.png", "report.html", "summary.csv", "summary.json"):
        assert (out / name).stat().st_size > 0, name
    assert sorted(p.name for p in out.glob("gallery_*.png")) == [
        "gallery_iapf_robot.preset_disc.png",
        "gallery_rpp_robot.preset_disc.png",
    ]
    page = (out / "report.html").read_text()
    assert "The worst episodes" in page and page.count("data:image/png;base64") == 4
    assert main(["bench", "summarize", str(folder), "--no-report", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {g["label"] for g in data["groups"]} == {
        "IAPF robot.preset=disc",
        "RPP robot.preset=disc",
    } and data["files"] == {}


def test_success_against_crowd_density_is_drawn_when_the_crowds_differ(tmp_path):
    from iapf.plots.report import write_drive_report

    rows = [
        {"method": m, "status": s, "time_s": 30.0, "people": n, "t_opt": math.nan}
        for m in ("iapf", "rpp")
        for n, s in ((0, "reached"), (5, "reached"), (10, "collided"))
    ]
    t = _records(rows)
    paths = write_drive_report(t, summarize_drives(t), tmp_path, "synthetic")
    assert paths["density"].stat().st_size > 0 and "gallery_iapf" not in paths
    assert "crowd density" in paths["html"].read_text()


def test_the_gallery_replays_each_episode_as_it_was_recorded(barn_run):
    from iapf.experiments.gallery import replay_worst

    folder, _, _ = barn_run
    t = load_records(folder)
    gallery, notes = replay_worst(folder, t, summarize_drives(t), 1)
    assert notes == [] and [name for name, _ in gallery] == [
        "iapf_robot.preset_disc",
        "rpp_robot.preset_disc",
    ]
    ((caption, sc, res),) = gallery[0][1]
    row = next(r for r in t.to_pylist() if r["method"] == "iapf" and r["scenario"] in caption)
    assert res.status.value == row["status"] and res.measures.time_s == row["drive_time_s"]
    assert res.trajectory.scans is not None and sc.known == "none"
    assert np.isfinite(res.trajectory.pose).all()


def test_online_records_are_the_same_on_a_dask_cluster(barn_run, tmp_path, dask_scheduler):
    from iapf.experiments import DaskCluster

    folder, d, _ = barn_run
    executor = DaskCluster(dask_scheduler)
    try:
        run_experiment(d, tmp_path, executor, progress=False)
    finally:
        executor.close()
    assert stable(load_records(tmp_path)).equals(stable(load_records(folder)))


ONLINE_TOML = (
    'name = "lab"\n[world]\nsize = [8.0, 6.0]\nrectangles = [[3.5, 0.0, 4.0, 3.5]]\n'
    "[task]\nstart = [1.0, 1.0, 0.0]\ngoal = [7.0, 5.0]\n[robot]\nradius = 0.2\n"
    "[online]\ntime_limit = 1.0\n[laser]\nbeams = 31\n"
    '[[pedestrians]]\nkind = "bounce"\nstart = [6.0, 1.0]\nvelocity = [0.0, 0.6]\n'
)


def test_a_suite_of_online_scenario_files_drives_as_iapf_drive_reads_them(tmp_path, capsys):
    """A scenario file with the online tables is a suite of ``bench run --drive`` (it was
    refused: "unknown key 'online'"), and planned offline on its true world without."""
    (tmp_path / "lab.toml").write_text(ONLINE_TOML)
    base = ["bench", "run", str(tmp_path / "lab.toml"), "--workers", "0", "--progress", "off"]
    out = tmp_path / "drives"
    assert main([*base, "--drive", "--methods", "iapf", "--out", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["statuses"] == {"timeout": 1}  # 1 s of 9 m
    assert load_records(out).column("time_s").to_pylist() == [1.0]
    assert main([*base, "--methods", "iapf", "--out", str(tmp_path / "plans")]) == 0
    assert "1 reached" in capsys.readouterr().out
    bad = tmp_path / "bad.toml"
    bad.write_text(ONLINE_TOML.replace("time_limit = 1.0", "time_limit = -1"))
    assert main([*base[:2], str(bad), *base[3:], "--drive", "--out", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"iapf: error: {bad}: time_limit must lie in (0, 3600] s, got -1.0"]
    assert not (tmp_path / "bad").exists()
