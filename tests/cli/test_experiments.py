"""``iapf generate`` and ``iapf bench summarize`` from the command line."""

from __future__ import annotations

import csv
import json
import re

import pytest

from iapf.cli import main
from iapf.experiments import load_records
from iapf.io.scenario_toml import read_scenario
from iapf.scenarios.generate import random_floor


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    args = [
        "bench",
        "builtin",
        "floors:seeds=0-2",
        "--methods",
        "apf,iapf",
        "--grid",
        "eta=4,8",
        "--out",
        str(out),
        "--workers",
        "0",
        "--progress",
        "off",
    ]
    assert main(args) == 0
    return out


def test_generate_writes_floors_that_read_back_exactly(tmp_path, capsys):
    out = tmp_path / "floors"
    assert (
        main(
            [
                "generate",
                "--out",
                str(out),
                "--seeds",
                "4-5",
                "--pairs",
                "2",
                "--robot-radius",
                "0.3",
                "--size",
                "16x12",
            ]
        )
        == 0
    )
    assert "wrote 2 floors x 2 pairs" in capsys.readouterr().out
    names = sorted(p.name for p in out.iterdir())
    assert names == ["floor-4-0.toml", "floor-4-1.toml", "floor-5-0.toml", "floor-5-1.toml"]
    for got, ref in zip(
        (read_scenario(out / "floor-5-1.toml"),),
        (random_floor(5, pairs=2, robot_radius=0.3, size=(16, 12))[1],),
        strict=True,
    ):
        assert (got.start, got.goal, got.robot) == (ref.start, ref.goal, ref.robot)
        assert got.world.rectangles == ref.world.rectangles


def test_generate_ros_layout_and_its_errors(tmp_path, capsys):
    out = tmp_path / "ros"
    assert main(["generate", "--out", str(out), "--seeds", "2", "--format", "ros", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["floors"] == 1 and (out / "floor-2.yaml").exists()
    with open(out / "pairs.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["name", "map", "start_x", "start_y", "goal_x", "goal_y", "robot_radius"]
    ref = random_floor(2)[0]
    assert rows[1] == [
        "floor-2-0",
        "floor-2.yaml",
        *(repr(v) for v in (*ref.start, *ref.goal)),
        "0.25",
    ]
    for extra, message in (
        (["--seeds", "x"], "--seeds: expected integers"),
        (["--seeds", "1", "--size", "big"], "--size must be WIDTHxHEIGHT"),
        (["--seeds", "1", "--pairs", "0"], "pairs must be >= 1"),
    ):
        assert main(["generate", "--out", str(tmp_path / "bad"), *extra]) == 2
        assert message in capsys.readouterr().err


def test_summarize_prints_every_group_with_intervals(results, capsys):
    assert main(["bench", "summarize", str(results)]) == 0
    out = capsys.readouterr().out
    assert "36 records of" in out  # (6 + 3) problems x (2 + 2) method and parameter sets
    table, _, pairs = out.partition("\n\n")
    lines = [ln for ln in table.splitlines() if ln.startswith(("Classic APF", "IAPF"))]
    assert [ln.split("  ")[0] for ln in lines] == [
        "Classic APF eta=4",
        "Classic APF eta=8",
        "IAPF eta=4",
        "IAPF eta=8",
    ]
    iapf = next(ln for ln in lines if ln.startswith("IAPF eta=8"))
    assert re.search(r"100\.0 \[\d+\.\d, 100\.0\]", iapf)  # reached all, Wilson interval
    assert "report:" in out
    assert "McNemar's exact test" in pairs
    iapf8 = next(ln for ln in pairs.splitlines() if ln.startswith("IAPF eta=8"))
    assert iapf8.split()[2:6] == ["Classic", "APF", "eta=4", "9"]  # against the first, 9 pairs


def test_summarize_drops_a_cut_last_line_as_resume_does_and_says_so(results, tmp_path, capsys):
    killed = tmp_path / "killed"
    killed.mkdir()
    text = (results / "records.csv").read_text()
    last = text.splitlines()[-1]
    (killed / "records.csv").write_text(text + last[: len(last) // 2])  # a kill mid-line
    assert main(["bench", "summarize", str(killed), "--json", "--no-report"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["records"] == 36  # the whole lines, the cut one dropped
    assert (
        err == f"iapf: note: {killed / 'records.csv'}: dropped its last line, cut short "
        "(a killed run's)\n"
    )
    assert load_records(killed / "records.csv").num_rows == 36
    (killed / "records.csv").write_text(text)  # whole: nothing dropped, nothing said
    assert main(["bench", "summarize", str(killed), "--json", "--no-report"]) == 0
    assert capsys.readouterr().err == ""


def test_summarize_json_is_strict_and_matches_the_records(results, capsys):
    assert main(["bench", "summarize", str(results), "--json", "--no-report"]) == 0
    text = capsys.readouterr().out
    assert "NaN" not in text
    data = json.loads(text)
    table = load_records(results).to_pylist()
    groups = {g["label"]: g for g in data["groups"]}
    apf4 = [r for r in table if r["method"] == "apf" and r["params"] == "eta=4"]
    g = groups["Classic APF eta=4"]
    assert g["episodes"] == len(apf4) == 9
    assert g["success"]["value"] == sum(r["status"] == "reached" for r in apf4) / 9
    assert g["length_ratio"]["value"] is None  # no reached episode: undefined, not NaN
    vs = {p["label"]: p for p in data["paired"]}
    assert set(vs) == {"Classic APF eta=8", "IAPF eta=4", "IAPF eta=8"}
    assert vs["IAPF eta=4"]["baseline"] == "Classic APF eta=4" and vs["IAPF eta=4"]["pairs"] == 9


def test_the_report_is_one_self_contained_page(results, tmp_path, capsys):
    out = tmp_path / "report"
    assert (
        main(["bench", "summarize", str(results / "records.csv"), "--out", str(out), "--by-suite"])
        == 0
    )
    capsys.readouterr()
    page = (out / "report.html").read_text()
    assert page.count("data:image/png;base64,") == 2
    assert not re.search(r"(src|href)=['\"]?(https?:|/|\.\.?/)", page)  # nothing outside
    assert "IAPF eta=8 [floors:seeds=0-2]" in page and "Wilson" in page and "McNemar" in page
    for name in ("rates.png", "distributions.png", "summary.csv", "summary.json"):
        assert (out / name).stat().st_size > 0
    with open(out / "summary.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 8 and rows[0]["label"] == "Classic APF eta=4 [builtin]"


def test_summarize_names_a_missing_or_foreign_file(tmp_path, capsys):
    assert main(["bench", "summarize", str(tmp_path / "nothing")]) == 2
    assert "no such results folder or file" in capsys.readouterr().err
    (tmp_path / "x.csv").write_text("a,b\n1,2\n")
    assert main(["bench", "summarize", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"iapf: error: {tmp_path / 'x.csv'}: these are not iapf records: ")


def test_summarize_refuses_an_out_under_a_file_before_reading(results, tmp_path, capsys):
    (tmp_path / "notes").write_text("keep")
    out = tmp_path / "notes" / "summary"
    assert main(["bench", "summarize", str(results), "--out", str(out)]) == 2
    assert (
        capsys.readouterr().err
        == f"iapf: error: --out {out}: {tmp_path / 'notes'} is not a folder\n"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes"]
