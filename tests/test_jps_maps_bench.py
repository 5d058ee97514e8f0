"""bench/jps_maps.py end to end on tiny MovingAI-format maps (no peer needed)."""

from __future__ import annotations

import doctest
import json
import sys
from pathlib import Path

import numpy as np

BENCH = Path(__file__).resolve().parents[1] / "bench"
sys.path.insert(0, str(BENCH))

import jps_maps  # noqa: E402

import iapf  # noqa: E402


def write_map(folder: Path, name: str, occ: np.ndarray, seed: int) -> None:
    rows, cols = occ.shape
    lines = ["type octile", f"height {rows}", f"width {cols}", "map"]
    lines += ["".join("@" if v else "." for v in row) for row in occ]
    (folder / f"{name}.map").write_text("\n".join(lines) + "\n")
    rng = np.random.default_rng(seed)
    free = np.argwhere(~occ)
    scen = ["version 1"]
    while len(scen) < 9:
        (r0, c0), (r1, c1) = free[rng.integers(len(free), size=2)]
        cost = iapf.astar(occ, (r0, c0), (r1, c1)).cost
        if np.isfinite(cost):
            scen.append(f"0\t{name}.map\t{cols}\t{rows}\t{c0}\t{r0}\t{c1}\t{r1}\t{cost:.8f}")
    (folder / f"{name}.map.scen").write_text("\n".join(scen) + "\n")


def test_doctests_of_the_script():
    assert doctest.testmod(jps_maps).failed == 0


def test_every_city_and_room_map_and_nothing_else(tmp_path, capsys):
    rng = np.random.default_rng(0)
    city = rng.random((40, 48)) < 0.25
    rooms = np.zeros((33, 33), dtype=bool)
    rooms[::8, :] = rooms[:, ::8] = True
    rooms[4::8, ::8] = rooms[::8, 4::8] = False  # doors
    write_map(tmp_path, "Tiny_0_48", city, 1)
    write_map(tmp_path, "4room_000", rooms, 2)
    write_map(tmp_path, "arena9", city, 3)  # neither kind: not measured
    out = tmp_path / "run.json"
    args = ["--movingai", str(tmp_path), "--pairs", "4", "--repeats", "2", "--adjacent", "2"]
    args += ["--adjacent-runs", "3", "--builds", "1", "--out", str(out)]
    assert jps_maps.main(args) == 0
    run = json.loads(out.read_text())
    assert [(m["name"], m["kind"]) for m in run["maps"]] == [
        ("4room_000", "room"),
        ("Tiny_0_48", "city"),
    ]
    ours = [r for r in run["records"] if r["method"] == "iapf.jps"]
    assert len(ours) == 8 and all(r["match"] and r["runs"] == 2 for r in ours)
    assert run["all_optimal"] is True
    for m in run["maps"]:
        assert m["same_cells_as_scans"] == m["queries"] == 4
        assert m["costs_sha256"] == m["scan_costs_sha256"]
        assert m["table_build_ms"] > 0
        assert {"iapf.jps", "iapf.jps scans", "GridSearch.jps"} <= set(m["adjacent_us"])
    assert run["load_average"]["start"] is not None
    text = capsys.readouterr().out
    assert "| 4room_000 | room |" in text and "arena9" not in text


def test_no_map_of_either_kind_is_an_error(tmp_path, capsys):
    assert jps_maps.main(["--movingai", str(tmp_path), "--out", str(tmp_path / "x.json")]) == 2
    assert "no city or room map" in capsys.readouterr().out
    assert not (tmp_path / "x.json").exists()
