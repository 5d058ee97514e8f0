"""Experiments: suites, designs, records, executors, summaries (issue 5)."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from iapf import ParameterError, ScenarioError, plan
from iapf.errors import IapfError
from iapf.experiments import (
    Design,
    InProcess,
    LocalProcesses,
    RecordStore,
    load_records,
    parse_grid,
    parse_suite,
    run_experiment,
)
from iapf.experiments.floors import write_floors
from iapf.experiments.records import CSV_NAME, KEY, VOLATILE, schema_for
from iapf.experiments.suites import parse_int_list
from iapf.experiments.summary import mean_interval, paired, summarize, wilson
from iapf.experiments.worker import run_episode
from iapf.io.movingai import read_map, read_scen
from iapf.scenarios import builtin_names
from iapf.scenarios.generate import random_floor

DATA = Path(__file__).parents[1] / "data" / "movingai"


def stable(table: pa.Table) -> pa.Table:
    """The records without the columns that depend on where and when they ran."""
    return table.sort_by("episode").drop_columns(list(VOLATILE))


# --- suites ------------------------------------------------------------------------------


def test_builtin_suite_holds_every_case_and_names_unknown_ones():
    assert [p.name for p in parse_suite("builtin")] == list(builtin_names())
    with pytest.raises(
        ParameterError, match=r"no built-in scenario 'u-trp' \(did you mean 'u-trap'"
    ):
        parse_suite("builtin:u-trp")


def test_floor_suite_is_the_generator_seed_by_seed():
    problems = parse_suite("floors:seeds=5-6,8,pairs=2,radius=0.2")
    assert [p.name for p in problems] == [f"floor-{s}-{k}" for s in (5, 6, 8) for k in (0, 1)]
    sc = problems[3].scenario()
    ref = random_floor(6, pairs=2, robot_radius=0.2)[1]
    assert (sc.start, sc.goal, sc.robot.radius) == (ref.start, ref.goal, 0.2)
    with pytest.raises(ParameterError, match="floors need seeds"):
        parse_suite("floors:pairs=2")
    with pytest.raises(ParameterError, match=r"unknown key 'pair' \(did you mean 'pairs'"):
        parse_suite("floors:seeds=1,pair=2")
    with pytest.raises(ParameterError, match="bad value for radius: 'big'"):
        parse_suite("floors:seeds=1,radius=big")
    with pytest.raises(ParameterError, match="pairs must be >= 1"):
        parse_suite("floors:seeds=1,pairs=0")


def test_movingai_suite_maps_cells_to_their_centres():
    problems = parse_suite(str(DATA / "arena2.map.scen"))
    entries = read_scen(DATA / "arena2.map.scen")
    grid = read_map(DATA / "arena2.map")
    assert len(problems) == len(entries) == 910
    e, p = entries[17], problems[17]
    assert p.name == f"arena2:{e.line}"
    sc = p.scenario()
    rows, cols = grid.shape
    # cell (row, col) of a 1 m grid, row 0 at the top, covers x in [col, col+1]
    assert sc.start == (e.start[1] + 0.5, rows - e.start[0] - 0.5)
    assert sc.goal == (e.goal[1] + 0.5, rows - e.goal[0] - 0.5)
    # the same through the map file, with the .scen beside it
    assert [q.name for q in parse_suite(str(DATA / "arena2.map"))][:3] == [
        q.name for q in problems[:3]
    ]
    sample = parse_suite(str(DATA / "8room_000.sample.scen"))
    assert sample[0].source[1] == str(DATA / "8room_000.map")


def test_folder_suite_reads_scenario_files_and_map_pairs(tmp_path):
    write_floors(tmp_path / "t", [3], pairs=2)
    write_floors(tmp_path / "r", [3], pairs=2, layout="ros")
    toml = parse_suite(str(tmp_path / "t"))
    ros = parse_suite(str(tmp_path / "r"))
    assert [p.name for p in toml] == [p.name for p in ros] == ["floor-3-0", "floor-3-1"]
    ref = random_floor(3, pairs=2)
    for a, b, r in zip(toml, ros, ref, strict=True):
        sa, sb = a.scenario(), b.scenario()
        assert sa.start == sb.start == r.start and sa.goal == sb.goal == r.goal
        assert sa.world.rectangles == r.world.rectangles
        assert sb.robot.radius == 0.25 and sb.world.grid.resolution == 0.05


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("name,map,x\n", r"pairs.csv:1: the header must be name,map,start_x.*, got 'name,map,x'"),
        ("name,map,start_x,start_y,goal_x,goal_y\n", r"pairs.csv: no problem below the header"),
        ("name,map,start_x,start_y,goal_x,goal_y\r\n\r\n", r"pairs.csv: no problem below the"),
        (
            "name,map,start_x,start_y,goal_x,goal_y\na,floor.yaml,1,2,3\n",
            r"pairs.csv:2: expected 6",
        ),
        ("name,map,start_x,start_y,goal_x,goal_y\na,floor.yaml,1,x,3,4\n", r"pairs.csv:2: coord"),
        ("name,map,start_x,start_y,goal_x,goal_y\na,nofile.yaml,1,2,3,4\n", r"no such map 'nofile"),
        ("name,map,start_x,start_y,goal_x,goal_y\na,floor.yaml,1,nan,3,4\n", r"must be finite"),
    ],
)
def test_a_bad_pairs_file_is_named_with_its_line(tmp_path, text, message):
    (tmp_path / "floor.yaml").write_text("")
    (tmp_path / "pairs.csv").write_text(text)
    with pytest.raises(ScenarioError, match=message):
        parse_suite(str(tmp_path))


def test_a_pairs_file_with_a_utf8_byte_order_mark_reads(tmp_path):
    # spreadsheets write one: the header was refused as "the header must be ..."
    (tmp_path / "floor.pgm").write_bytes(b"P5 4 4 255 " + bytes([254] * 16))
    (tmp_path / "floor.yaml").write_text(
        "image: floor.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    text = "name,map,start_x,start_y,goal_x,goal_y\r\na,floor.yaml,0.5,0.5,3.5,3.5\r\n"
    (tmp_path / "pairs.csv").write_bytes(b"\xef\xbb\xbf" + text.encode())
    (problem,) = parse_suite(str(tmp_path))
    assert problem.name == "a" and problem.scenario().goal == (3.5, 3.5)


def test_an_unknown_suite_says_what_a_suite_can_be(tmp_path):
    with pytest.raises(ParameterError, match=r"expected builtin\[:NAMES\].*\(no such file\)"):
        parse_suite(str(tmp_path / "nothing.txt"))
    with pytest.raises(ParameterError, match="holds no scenario .toml files"):
        parse_suite(str(tmp_path))
    with pytest.raises(ParameterError, match=r"'.*nothing.scen': no such file"):
        parse_suite(str(tmp_path / "nothing.scen"))
    (tmp_path / "lone.map").write_text("type octile\n")
    with pytest.raises(ParameterError, match=r"side by side; there is no .*lone.map.scen"):
        parse_suite(str(tmp_path / "lone.map"))


def test_integer_lists():
    assert parse_int_list("0-3,9", "--seeds") == [0, 1, 2, 3, 9]
    for bad, msg in (("a", "expected integers"), ("-2", "expected integers"), ("1,1", "twice")):
        with pytest.raises(ParameterError, match=msg):
            parse_int_list(bad, "--seeds")


# --- designs -----------------------------------------------------------------------------


def test_grid_is_crossed_only_with_the_methods_that_have_the_parameter():
    d = Design(
        ("builtin:wall,gnron",),
        methods=("apf", "iapf"),
        grid=parse_grid(["eta=4,8", "global_planner=astar,jps"]),
    )
    eps = d.episodes()
    # apf: 2 eta values; iapf: 2 x 2; per problem
    assert len(eps) == 2 * (2 + 4)
    assert [e.index for e in eps] == list(range(len(eps)))
    apf = [e.params_text for e in eps if e.method == "apf" and e.problem.name == "wall"]
    assert apf == ["eta=4", "eta=8"]
    iapf = [e.params_text for e in eps if e.method == "iapf" and e.problem.name == "wall"]
    assert iapf[1] == "eta=4;global_planner=jps"
    assert len({e.key for e in eps}) == len(eps)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"methods": ("iapf", "dwa")}, r"unknown method 'dwa'"),
        ({"grid": {"eta": [4, -1]}}, r"--grid: eta must be >= 0, got -1"),
        ({"grid": {"targets": ["global", "sideways"]}}, r"--grid: targets must be one of"),
        ({"grid": {"robot.radius": [-0.1]}}, r"--grid: robot.radius must be >= 0"),
        ({"methods": ("apf",), "grid": {"global_planner": ["jps"]}}, "no method of apf has"),
        ({"seeds": (0, 1)}, "several --seeds need --perturb > 0"),
        ({"perturb": float("nan")}, "--perturb must be a distance"),
        ({"limit": 0}, "--limit must be >= 1"),
    ],
)
def test_a_bad_design_is_refused_before_anything_runs(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        Design(("builtin",), **kwargs)


def test_grid_syntax_errors():
    for items, msg in (
        (["eta"], "needs KEY=V1,V2"),
        (["eta=4", "eta=8"], "given twice"),
        (["eta=4,4"], "lists a value twice"),
        (["robot.raduis=1"], r"did you mean 'robot.radius'"),
    ):
        with pytest.raises(ParameterError, match=msg):
            parse_grid(items)
    assert parse_grid(["robot.step=0.2,0.3", "settle_lateral=true"]) == {
        "robot.step": [0.2, 0.3],
        "settle_lateral": [True],
    }


def test_seeds_perturb_start_and_goal_within_the_radius_on_free_floor():
    d = Design(("builtin:u-trap",), methods=("iapf",), seeds=(0, 1, 2), perturb=0.5)
    base = d.episodes()[0].problem.scenario()
    seen = set()
    for ep in d.episodes():
        sc = ep.scenario()
        assert math.dist(sc.start, base.start) <= 0.5 and math.dist(sc.goal, base.goal) <= 0.5
        assert sc.world.clearance(np.array(sc.start)) > sc.robot.radius
        assert ep.scenario().start == sc.start  # the same seed draws the same points
        seen.add(sc.start)
    assert len(seen) == 3


# --- records -----------------------------------------------------------------------------


def test_an_episode_record_is_the_plan_result():
    ep = Design(("builtin:u-trap",), methods=("iapf",), grid={"eta": [4.0]}).episodes()[0]
    row = run_episode(ep)
    res = plan(ep.problem.scenario(), "iapf", eta=4.0)
    m = res.metrics
    assert row["status"] == "reached" and row["error"] is None
    for k in (
        "steps",
        "path_length",
        "shortest_length",
        "length_ratio",
        "smoothness_sum",
        "smoothness_max",
        "jitter",
        "min_clearance",
        "trap_count",
        "targets_used",
    ):
        assert row[k] == getattr(m, k), k
    assert (row["suite"], row["scenario"], row["method"], row["params"], row["seed"]) == (
        "builtin:u-trap",
        "u-trap",
        "iapf",
        "eta=4.0",
        0,
    )
    assert row["param.eta"] == 4.0 and row["version"] and row["host"]
    assert row["start_x"] == ep.problem.scenario().start[0]


def test_an_episode_that_fails_to_build_is_an_error_record():
    # a 6 m floor has no start/goal pair 5 m apart in separate rooms: the generator says so
    ep = Design(("floors:seeds=0,size=4x4",), methods=("iapf",)).episodes()[0]
    row = run_episode(ep)
    assert row["status"] == "error"
    assert "no start/goal pair 0 found on floor seed 0" in row["error"]


def _rows(n: int, schema: pa.Schema) -> list[dict]:
    return [
        {
            "episode": i,
            "suite": "s",
            "scenario": f"p{i}",
            "method": "iapf",
            "params": "",
            "seed": 0,
            "status": "reached",
            "error": None,
            "steps": i,
            "path_length": 0.1 * i,
            "length_ratio": float("nan"),
            "host": "h, with comma",
        }
        for i in range(n)
    ]


def test_store_recovers_a_cut_line_and_fills_missing_parquet_parts(tmp_path):
    schema = schema_for({})
    with RecordStore(tmp_path, schema) as store:
        store.append(_rows(5, schema))
    csv_path = tmp_path / CSV_NAME
    # a kill in the middle of a line, and a Parquet part that never got written
    with open(csv_path, "a") as fh:
        fh.write("5,s,p5,iapf,,0,reach")
    for part in (tmp_path / "records.parquet").glob("part-*.parquet"):
        part.unlink()
    (tmp_path / "records.parquet" / "part-000009.tmp").write_bytes(b"half")
    with RecordStore(tmp_path, schema) as store:
        assert set(store.done) == set(range(5))  # the episode indices
        store.append(_rows(7, schema)[5:])
    table = load_records(tmp_path)
    assert sorted(table.column("episode").to_pylist()) == list(range(7))
    assert table.column("host").to_pylist()[0] == "h, with comma"
    assert math.isnan(table.column("length_ratio").to_pylist()[0])
    assert not list((tmp_path / "records.parquet").glob("*.tmp"))
    assert set(table.column("params").to_pylist()) == {""}  # rebuilt parts match live ones
    from_csv = load_records(csv_path)
    assert sorted(from_csv.column("path_length").to_pylist()) == sorted(
        table.column("path_length").to_pylist()
    )


@pytest.mark.parametrize("stop", ["before the swap", "between the renames", "after"])
def test_compaction_stopped_anywhere_is_completed_or_undone(tmp_path, stop):
    schema = schema_for({})
    with RecordStore(tmp_path, schema) as store:
        store.append(_rows(3, schema))
        store.flush_parts()
        store.append(_rows(6, schema)[3:])
    parts = tmp_path / "records.parquet"
    assert [p.name for p in parts.iterdir()] == ["part-000000.parquet"]  # compacted on close
    new, old = tmp_path / "records.parquet.new", tmp_path / "records.parquet.old"
    new.mkdir()
    (new / "part-000000.parquet").write_bytes((parts / "part-000000.parquet").read_bytes())
    if stop == "before the swap":
        (new / "part-000000.parquet").write_bytes(b"half")  # the new part was being written
    elif stop == "between the renames":
        parts.rename(old)
    else:  # both renames done, the old folder not yet removed
        shutil.rmtree(new)
        old.mkdir()
        (old / "part-000000.parquet").write_bytes(b"stale")
    with RecordStore(tmp_path, schema) as store:
        assert len(store.done) == 6
    assert not new.exists() and not old.exists()
    assert sorted(load_records(tmp_path).column("episode").to_pylist()) == list(range(6))


def test_store_refuses_a_duplicate_and_foreign_columns(tmp_path):
    schema = schema_for({})
    with RecordStore(tmp_path, schema) as store:
        store.append(_rows(2, schema))
        with pytest.raises(IapfError, match="recorded twice"):
            store.append(_rows(1, schema))
    with pytest.raises(IapfError, match="columns are not those of this experiment"):
        with RecordStore(tmp_path, schema_for({"eta": [1]})):
            pass


def test_records_are_the_same_in_process_and_on_local_workers(tmp_path):
    d = Design(("builtin", "floors:seeds=0-3"), methods=("apf", "iapf"), grid={"eta": [4, 8]})
    run_experiment(d, tmp_path / "a", InProcess(), progress=False)
    report = run_experiment(d, tmp_path / "b", LocalProcesses(2, chunk=3), progress=False)
    assert report.complete and report.recorded == len(d.episodes()) == 40
    a, b = load_records(tmp_path / "a"), load_records(tmp_path / "b")
    assert stable(a).equals(stable(b))
    # the CSV journal and the Parquet dataset hold the same rows
    csv_table = load_records(tmp_path / "b" / CSV_NAME)
    assert stable(csv_table.cast(b.schema)).equals(stable(b))
    assert len({tuple(r[k] for k in KEY) for r in b.to_pylist()}) == b.num_rows
    assert len({w for w in b.column("worker").to_pylist()}) >= 1


def test_resuming_runs_only_what_is_missing(tmp_path):
    d = Design(("builtin",), methods=("apf", "iapf"))
    first = run_experiment(
        Design(("builtin",), methods=("apf", "iapf"), limit=3),
        tmp_path / "x",
        InProcess(),
        progress=False,
    )
    assert first.recorded == 6
    with pytest.raises(IapfError, match=r"holds another experiment \(its limit differ"):
        run_experiment(d, tmp_path / "x", InProcess(), progress=False)
    run_experiment(d, tmp_path / "y", InProcess(), progress=False)
    again = run_experiment(d, tmp_path / "y", InProcess(), progress=False)
    assert (again.already, again.recorded, again.complete) == (12, 0, True)
    assert len(pq.read_table(tmp_path / "y" / "records.parquet")) == 12


def test_an_episode_that_kills_its_worker_is_recorded_and_the_run_goes_on(tmp_path, monkeypatch):
    import os

    from iapf.experiments import worker
    from iapf.experiments.executors import DIED

    real = worker.run_episode

    def deadly(ep):
        if ep.problem.name == "wall" and ep.method == "iapf":
            os._exit(3)
        return real(ep)

    monkeypatch.setattr(worker, "run_episode", deadly)
    messages: list[str] = []
    d = Design(("builtin",), methods=("apf", "iapf"))
    ex = LocalProcesses(2, chunk=2, start_method="fork")  # fork: the children see the patch
    report = run_experiment(d, tmp_path, ex, notify=messages.append, progress=False)
    assert report.complete and report.statuses["error"] == 1
    rows = {(r["scenario"], r["method"]): r for r in load_records(tmp_path).to_pylist()}
    assert rows[("wall", "iapf")]["status"] == "error"
    assert rows[("wall", "iapf")]["error"] == DIED
    assert rows[("u-trap", "iapf")]["status"] == "reached"
    assert any("a worker process died" in m and "exit code 3" in m for m in messages)
    assert any("recorded as an error, the run goes on" in m for m in messages)


# --- summaries ---------------------------------------------------------------------------


def test_wilson_and_t_intervals_against_hand_computed_values():
    # Wilson: (k + z^2/2) / (n + z^2) +- z sqrt(k (n-k) / n + z^2 / 4) / (n + z^2)
    z = 1.959963984540054
    k, n = 8, 10
    centre = (k + z * z / 2) / (n + z * z)
    half = z * math.sqrt(k * (n - k) / n + z * z / 4) / (n + z * z)
    e = wilson(k, n)
    assert e.value == 0.8
    assert e.low == pytest.approx(centre - half, abs=1e-12)
    assert e.high == pytest.approx(centre + half, abs=1e-12)
    assert wilson(0, 0).n == 0 and math.isnan(wilson(0, 0).value)
    # t: mean +- t(0.975, 3) s / sqrt(4), t(0.975, 3) = 3.182446305284263
    x = np.array([1.0, 2.0, 4.0, 5.0])
    m = mean_interval(x)
    assert m.value == 3.0
    assert m.high - 3.0 == pytest.approx(3.182446305284263 * x.std(ddof=1) / 2, abs=1e-12)


def test_summary_counts_rates_over_valid_episodes():
    rows = []
    statuses = ["reached"] * 6 + ["collided"] * 2 + ["trapped"] + ["no_path"] + ["error"]
    for i, st in enumerate(statuses):
        rows.append(
            {
                "episode": i,
                "suite": "s",
                "method": "iapf",
                "params": "eta=4",
                "status": st,
                "length_ratio": 1.0 + 0.1 * i if st == "reached" else None,
                "smoothness_sum": 1.0,
                "jitter": 2,
                "planning_time": 0.002,
            }
        )
    rows.append(
        {
            "episode": 99,
            "suite": "s",
            "method": "apf",
            "params": "",
            "status": "trapped",
            "length_ratio": None,
            "smoothness_sum": None,
            "jitter": None,
            "planning_time": 0.001,
        }
    )
    (iapf, apf) = summarize(pa.Table.from_pylist(rows))
    assert (iapf.label, iapf.episodes, iapf.valid) == ("IAPF eta=4", 11, 9)
    assert iapf.success.value == 6 / 9 and iapf.collision.value == 2 / 9
    assert iapf.length_ratio.value == pytest.approx(1.25) and iapf.length_ratio.n == 6
    assert iapf.time_ms.value == pytest.approx(2.0) and iapf.median_time_ms == pytest.approx(2.0)
    assert iapf.statuses == {"collided": 2, "error": 1, "no_path": 1, "reached": 6, "trapped": 1}
    assert apf.success.value == 0.0 and apf.length_ratio.n == 0
    with pytest.raises(IapfError, match="no column"):
        summarize(pa.table({"x": [1]}))


def test_paired_comparison_counts_discordant_problems_and_tests_them():
    rows = []
    # five problems; the baseline (apf) reaches 1 and 2, iapf reaches 0, 1, 2, 3 and
    # problem 4 has no path (left out of the pairs)
    for i, (a, b) in enumerate(
        [
            ("trapped", "reached"),
            ("reached", "reached"),
            ("reached", "reached"),
            ("collided", "reached"),
            ("no_path", "no_path"),
        ]
    ):
        for method, st in (("apf", a), ("iapf", b)):
            rows.append(
                {
                    "episode": 2 * i + (method == "iapf"),
                    "suite": "s",
                    "scenario": f"p{i}",
                    "seed": 0,
                    "method": method,
                    "params": "",
                    "status": st,
                    "length_ratio": None,
                    "smoothness_sum": None,
                    "jitter": None,
                    "planning_time": 0.001,
                }
            )
    table = pa.Table.from_pylist(rows)
    groups = summarize(table)
    (p,) = paired(table, groups)
    assert (p.label, p.baseline, p.pairs, p.both, p.only_this, p.only_baseline) == (
        "IAPF",
        "Classic APF",
        4,
        2,
        2,
        0,
    )
    assert p.p_value == pytest.approx(0.5)  # two discordant pairs, both one way: 2 * 0.5^2
    (q,) = paired(table, groups, baseline="IAPF")
    assert (q.label, q.only_this, q.only_baseline) == ("Classic APF", 0, 2)
    with pytest.raises(IapfError, match="--baseline: no group 'DWA'; groups are Classic APF"):
        paired(table, groups, baseline="DWA")


# --- what a review found ---------------------------------------------------------------


def test_a_folder_in_use_by_another_run_is_refused(tmp_path):
    from iapf.experiments.runner import _locked

    d = Design(("builtin:wall",), methods=("iapf",))
    tmp_path.mkdir(exist_ok=True)
    with _locked(tmp_path):
        with pytest.raises(IapfError, match=r"is in use by another iapf bench run \(pid \d+ on"):
            run_experiment(d, tmp_path, InProcess(), progress=False)
    assert run_experiment(d, tmp_path, InProcess(), progress=False).complete  # free again


def test_summaries_refuse_records_of_an_episode_given_twice():
    row = {
        "episode": 0,
        "suite": "s",
        "scenario": "p",
        "method": "iapf",
        "params": "",
        "seed": 0,
        "status": "reached",
        "length_ratio": 1.0,
        "smoothness_sum": 0.0,
        "jitter": 0,
        "planning_time": 0.001,
    }
    with pytest.raises(IapfError, match="1 episodes are recorded more than once"):
        summarize(pa.Table.from_pylist([row, dict(row)]))


def test_ctrl_c_inside_compiled_code_interrupts_and_is_no_error_record(monkeypatch):
    import iapf.planners

    def interrupted(*args, **kwargs):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:  # what numba hands back: a SystemError on top
            raise SystemError("returned a result with an exception set") from exc

    monkeypatch.setattr(iapf.planners, "plan", interrupted)
    ep = Design(("builtin:wall",), methods=("iapf",)).episodes()[0]
    with pytest.raises(KeyboardInterrupt):
        run_episode(ep)


def test_a_damaged_parquet_part_is_rebuilt_from_the_journal(tmp_path):
    schema = schema_for({})
    with RecordStore(tmp_path, schema) as store:
        store.append(_rows(4, schema))
    (tmp_path / "records.parquet" / "part-000000.parquet").write_bytes(b"\x00garbage")
    with RecordStore(tmp_path, schema) as store:
        assert len(store.done) == 4
    table = load_records(tmp_path / "records.parquet")
    assert sorted(table.column("episode").to_pylist()) == [0, 1, 2, 3]


def test_a_results_folder_is_read_from_its_journal_while_parts_lag(tmp_path):
    schema = schema_for({})
    with RecordStore(tmp_path, schema) as store:
        store.append(_rows(3, schema))  # flushed to the CSV, not yet to Parquet
        assert not list((tmp_path / "records.parquet").glob("part-*"))
        assert load_records(tmp_path).num_rows == 3


def test_parameters_a_method_does_not_use_are_not_crossed_with_it():
    with pytest.raises(ParameterError, match="no method of astar has parameter 'eta'"):
        Design(("builtin:wall",), methods=("astar",), grid={"eta": [4, 8]})
    d = Design(
        ("builtin:wall",),
        methods=("iapf", "astar"),
        grid={"eta": [4, 8], "heuristic": ["octile", "euclidean"]},
    )
    astar = [e.params_text for e in d.episodes() if e.method == "astar"]
    assert astar == ["heuristic=octile", "heuristic=euclidean"]


def test_the_same_problem_through_two_suites_is_refused():
    with pytest.raises(ParameterError, match=r"hold the same problem \(arena2:2\)"):
        Design(
            (str(DATA / "arena2.map"), str(DATA / "arena2.map.scen")), methods=("iapf",)
        ).episodes()


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("floors:seeds=0-2,seeds=3", "seeds is given twice"),
        ("floors:seeds=0-2,pairs", "expected KEY=VALUE, got 'pairs'"),
        ("floors:seeds=0,pairs=5000", "pairs is at most 1000"),
        ("floors:seeds=0,furniture=100", "furniture is at most 20"),
        ("floors:seeds=0,size=1e9", "size is at most 200"),
        ("floors:seeds=0,radius=-1", r"suite 'floors:seeds=0,radius=-1': robot_radius must be"),
        ("builtin:", "name scenarios after the colon"),
        ("builtin:wall,wall", "a scenario is named twice"),
    ],
)
def test_suite_strings_that_would_misbehave_are_refused(spec, message):
    with pytest.raises(ParameterError, match=message):
        parse_suite(spec)


def test_a_broken_scenario_file_in_a_folder_is_named_before_anything_runs(tmp_path):
    write_floors(tmp_path, [1])
    (tmp_path / "zz-broken.toml").write_text("[world]\nsize = [10, 10]\n")
    with pytest.raises(ScenarioError, match=r"zz-broken.toml.*task"):
        parse_suite(str(tmp_path))


def test_atomic_writes_get_the_usual_permissions(tmp_path):
    import os

    from iapf.io.files import write_text

    mask = os.umask(0)
    os.umask(mask)
    path = write_text(tmp_path / "x.txt", "x")
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask


def test_retry_errors_runs_the_error_records_again(tmp_path, monkeypatch):
    from iapf.experiments import worker

    real = worker.run_episode

    def failing(ep):
        if ep.problem.name == "wall":
            return worker.error_record(ep, "ScenarioError: the file was broken")
        return real(ep)

    d = Design(("builtin:wall,u-trap",), methods=("iapf",))
    monkeypatch.setattr(worker, "run_episode", failing)
    first = run_experiment(d, tmp_path, InProcess(), progress=False)
    assert first.statuses == {"error": 1, "reached": 1}
    monkeypatch.setattr(worker, "run_episode", real)  # the input was fixed
    again = run_experiment(d, tmp_path, InProcess(), progress=False)
    assert again.recorded == 0  # errors are records: a plain resume leaves them
    messages: list[str] = []
    fixed = run_experiment(
        d, tmp_path, InProcess(), progress=False, retry_errors=True, notify=messages.append
    )
    assert (fixed.already, fixed.recorded, dict(fixed.statuses)) == (1, 1, {"reached": 1})
    assert messages == ["1 episodes recorded as errors run again"]
    for table in (load_records(tmp_path), load_records(tmp_path / "records.parquet")):
        assert sorted(table.column("status").to_pylist()) == ["reached", "reached"]


def test_records_of_an_older_run_are_read_with_todays_spelling_of_the_statuses(tmp_path):
    import pyarrow.parquet as pq

    old = pa.table(
        {
            "episode": [0, 1, 2, 3, 4],
            "status": ["reached", "no path", "iteration limit", "invalid start", None],
        }
    )
    pq.write_table(old, tmp_path / "old.parquet")
    table = load_records(tmp_path / "old.parquet")
    assert table.column("status").to_pylist() == [
        "reached",
        "no_path",
        "iteration_limit",
        "invalid_start",
        None,
    ]
    assert table.column("episode").to_pylist() == [0, 1, 2, 3, 4]
