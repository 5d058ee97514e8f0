"""The grid benchmark's own scoring, on tiny maps: a bug here would misreport every peer.

No peer is needed: the scoring helpers are checked against hand-computed values, and the
whole script runs once end to end with iapf's A* alone on a 64² floor.
"""

from __future__ import annotations

import doctest
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[1] / "bench"
sys.path.insert(0, str(BENCH))

import grid_report  # noqa: E402
import grid_scoring  # noqa: E402
import grid_search  # noqa: E402
from grid_scoring import (  # noqa: E402
    SQRT2,
    corner_free_edges,
    cost_matches,
    move_graph,
    optimal_cost,
    score_path,
)

import iapf  # noqa: E402


def parse(art: str) -> np.ndarray:
    rows = [ln.strip() for ln in art.strip().splitlines()]
    return np.array([[ch == "#" for ch in r] for r in rows], dtype=bool)


ROOM = parse(
    """
    .....
    .#...
    ...#.
    .....
    """
)


def test_cost_is_exact_step_count():
    # 2 orthogonal + 2 diagonal steps; the last diagonal passes the blocked (2, 3)
    cells = np.array([[0, 2], [0, 3], [1, 4], [2, 4], [3, 3]])
    s = score_path(ROOM, cells, (0, 2), (3, 3))
    assert s.valid and s.problem == ""
    assert (s.orthogonal, s.diagonal, s.corner_cuts) == (2, 2, 1)
    assert s.cost == 2 + 2 * SQRT2


def test_corner_cuts_are_counted_once_per_step():
    # (1,0)->(2,1) passes the blocked (1,1); (2,2)->(1,3) passes the blocked (2,3)
    cells = np.array([[1, 0], [2, 1], [2, 2], [1, 3]])
    s = score_path(ROOM, cells, (1, 0), (1, 3))
    assert s.valid
    assert s.corner_cuts == 2
    squeeze = parse(
        """
        .#
        #.
        """
    )
    s = score_path(squeeze, np.array([[0, 0], [1, 1]]), (0, 0), (1, 1))
    assert s.valid and s.corner_cuts == 1 and s.cost == SQRT2


@pytest.mark.parametrize(
    ("cells", "problem"),
    [
        ([[0, 0], [0, 2]], "step 0 from (0, 0) to (0, 2)"),  # a jump
        ([[0, 0], [0, 0], [0, 1], [0, 2]], "step 0 from (0, 0) to (0, 0)"),  # standing still
        ([[0, 0], [1, 1], [0, 2]], "cell (1, 1) is blocked"),
        ([[0, 1], [0, 2]], "starts at (0, 1), not (0, 0)"),
        ([[0, 0], [0, 1]], "ends at (0, 1), not (0, 2)"),
        ([[0, 0], [-1, 1], [0, 2]], "cell (-1, 1) is off the grid"),
    ],
)
def test_invalid_paths_are_flagged(cells, problem):
    s = score_path(ROOM, np.array(cells), (0, 0), (0, 2))
    assert s.found and not s.valid
    assert s.problem == problem


def test_no_path_is_not_found():
    for empty in (None, np.empty((0, 2), dtype=np.int64)):
        s = score_path(ROOM, empty, (0, 0), (0, 2))
        assert not s.found and not s.valid and s.cost == math.inf


def test_move_graph_has_no_corner_cutting_diagonal():
    occ = parse(
        """
        ..
        .#
        """
    )
    u, v, w = corner_free_edges(occ)
    assert sorted(zip(u.tolist(), v.tolist(), w.tolist(), strict=True)) == [
        (0, 1, 1.0),
        (0, 2, 1.0),
    ]  # (0,1)-(1,0) would pass the blocked (1,1): not an edge


def test_optimal_cost_by_hand_and_against_iapf():
    wall = parse(
        """
        ...
        ##.
        ...
        """
    )
    assert optimal_cost(move_graph(wall), wall.shape, (0, 0), (2, 0)) == 6.0
    assert optimal_cost(move_graph(wall), wall.shape, (0, 0), (1, 0)) == math.inf
    rng = np.random.default_rng(7)
    for _ in range(20):
        occ = rng.random((12, 15)) < 0.3
        free = np.argwhere(~occ)
        s, g = (tuple(int(x) for x in free[i]) for i in rng.integers(len(free), size=2))
        best = optimal_cost(move_graph(occ), occ.shape, s, g)
        ours = iapf.astar(occ, s, g, heuristic="octile")
        assert cost_matches(ours.cost, best) or (math.isinf(best) and not ours)
        if ours:  # the bounded search agrees with the full one
            bounded = optimal_cost(move_graph(occ), occ.shape, s, g, bound=ours.cost)
            assert cost_matches(bounded, best)


def test_a_corner_cutting_shortcut_is_no_match_and_shows_as_negative_excess():
    m = grid_search.Map("t", "indoor", ROOM, [((1, 0), (1, 3))], [None], [None])
    method = grid_search.Method("cutter", "x", "", False, lambda o: o, lambda *a: None)
    optimal = optimal_cost(move_graph(ROOM), ROOM.shape, (1, 0), (1, 3))
    cut = np.array([[1, 0], [2, 1], [2, 2], [1, 3]])  # 1 + 2*sqrt(2), two cuts
    rec = grid_search.record(m, method, 0, cut, 1e-3, 1, optimal)
    assert rec["valid"] and rec["corner_cuts"] == 2 and not rec["match"]
    assert optimal == pytest.approx(3 + SQRT2)  # around the top: (0,1),(0,2) then down
    assert rec["excess_pct"] == pytest.approx(((1 + 2 * SQRT2) / (3 + SQRT2) - 1) * 100)
    exact = iapf.astar(ROOM, (1, 0), (1, 3)).cells
    rec = grid_search.record(m, method, 0, exact, 1e-3, 1, optimal)
    assert rec["match"] and rec["excess_pct"] == 0.0


def test_doctests_of_the_bench_helpers():
    for module in (grid_scoring, grid_report):
        assert doctest.testmod(module).failed == 0, module.__name__


def test_script_runs_end_to_end_on_a_small_floor(tmp_path, capsys):
    out, plot = tmp_path / "run.json", tmp_path / "growth.png"
    methods = ["iapf.astar", "iapf.jps", "GridSearch.astar", "GridSearch.jps"]
    args = ["--sizes", "64", "96", "--pairs", "3", "--repeats", "2", "--methods", *methods]
    args += ["--adjacent", "2", "--adjacent-runs", "3", "--builds", "1"]
    args += ["--movingai", str(tmp_path / "none"), "--out", str(out), "--plot", str(plot)]
    assert grid_search.main(args) == 0
    run = json.loads(out.read_text())
    assert len(run["records"]) == 2 * 3 * len(methods)  # maps x queries x methods
    assert all(r["valid"] and r["match"] and r["corner_cuts"] == 0 for r in run["records"])
    assert all(r["runs"] == 2 for r in run["records"])  # every fast method, every round
    for m in run["maps"]:
        assert set(m["adjacent_us"]) == set(methods)
        assert m["grid_search"]["build_s"] > 0 and m["grid_search"]["nbytes"] > 0
    assert run["load_average"]["start"] is not None
    assert plot.stat().st_size > 0
    text = capsys.readouterr().out
    assert "#### indoor-64 (64×64" in text and "MovingAI maps skipped" in text
    assert "### GridSearch: build once, query many times" in text


def test_methods_take_turns_and_slow_peers_are_capped(tmp_path):
    occ = np.zeros((300, 300), dtype=bool)  # over 256²: the slow peer gets 2 queries
    queries = [((0, 0), (i, 299)) for i in range(5)]
    m = grid_search.Map("t", "indoor", occ, queries, [None] * 5, [None] * 5)
    calls: list[str] = []

    def method(name: str, slow: bool) -> grid_search.Method:
        def solve(state, s, g):
            calls.append(name)
            return None

        return grid_search.Method(name, "x", "", slow, lambda o: o, solve)

    fast, slow = method("a", False), method("b", True)
    args = grid_search.parse_args(["--repeats", "3", "--slow-pairs", "2"])
    states = {"a": occ, "b": occ}
    times, _, notes = grid_search.timed_queries(m, [fast, slow], states, args)
    assert len(times[("a", 4)]) == 3 and len(times[("b", 1)]) == 1
    assert ("b", 2) not in times
    assert notes == ["b: first 2 queries only (--slow-pairs, maps over 256²)"]
    assert calls[:6] == ["a", "b", "a", "a", "b", "a"]  # query 0: a first; query 1: b first


def test_experiment_benchmark_runs_end_to_end(tmp_path):
    import subprocess

    out = tmp_path / "experiments.json"
    res = subprocess.run(
        [
            sys.executable,
            str(BENCH / "experiments.py"),
            "--floors",
            "3",
            "--repeats",
            "1",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        cwd=BENCH,
    )
    assert res.returncode == 0, res.stderr
    data = json.loads(out.read_text())
    configs = [r["config"] for r in data["results"]]
    assert configs == ["in-process", "1 local worker", "2 local workers", "Dask, 2 workers"]
    assert all(r["same_records"] and r["episodes"] == 12 for r in data["results"])
    assert "Dask vs local processes" in res.stdout


def test_navigation_benchmark_runs_end_to_end(tmp_path):
    import subprocess

    barn = Path(__file__).parent / "data" / "barn"
    res = subprocess.run(
        [
            sys.executable,
            str(BENCH / "navigation.py"),
            "--barn",
            str(barn),
            "--limit",
            "1",
            "--crowd-seeds",
            "0",
            "--densities",
            "0,3",
            "--methods",
            "iapf",
            "--workers",
            "0",
            "--out",
            str(tmp_path / "records"),
            "--results",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        cwd=BENCH,
    )
    assert res.returncode == 0, res.stderr
    data = json.loads((tmp_path / "navigation.json").read_text())
    assert data["barn"]["run"]["recorded"] == 1 and data["crowds"]["run"]["recorded"] == 2
    assert data["barn"]["cpu_s"] > 0 and "iapf bench run" in data["barn"]["command"]
    assert (tmp_path / "barn_rates.png").exists() and (tmp_path / "crowds_density.png").exists()
    assert "[floors:seeds=0,people=3]" in data["crowds"]["table"]
