"""BARN's evaluation as report_test.py computes it: the 50 worlds, per world then across."""

from __future__ import annotations

import math

import pyarrow as pa
import pytest

from iapf.experiments.barn import (
    EVALUATION_RUNS,
    EVALUATION_WORLDS,
    barn_evaluation,
    format_barn_evaluation,
    world_index,
)


def test_the_fifty_worlds_of_test_sh():
    # test.sh: for i in {0..49}; n = i * 6; for j in {1..10}
    assert EVALUATION_WORLDS == tuple(6 * i for i in range(50)) and EVALUATION_RUNS == 10
    assert EVALUATION_WORLDS[-1] == 294 and 296 not in EVALUATION_WORLDS
    assert world_index("world_6") == 6 and world_index("BARN/world_12") == 12
    assert world_index("world_x") is None and world_index("xworld_6") is None


def _records(rows: list[tuple[str, str, str, float, float]]) -> pa.Table:
    """Records (method, scenario, status, time, score) of BARN episodes."""
    return pa.table(
        {
            "method": [r[0] for r in rows],
            "params": ["" for _ in rows],
            "protocol": ["barn" for _ in rows],
            "scenario": [r[1] for r in rows],
            "status": [r[2] for r in rows],
            "time_s": [r[3] for r in rows],
            "score": [r[4] for r in rows],
        }
    )


def test_per_world_then_across_worlds_on_hand_made_records():
    rows = [
        # world 0: 4 runs, 3 reached (20, 30, 40 s), 1 collided -> success 0.75
        ("iapf", "world_0", "reached", 20.0, 0.3),
        ("iapf", "world_0", "reached", 30.0, 0.2),
        ("iapf", "world_0", "reached", 40.0, 0.1),
        ("iapf", "world_0", "collided", 3.0, 0.0),
        # world 6: 1 run, a timeout
        ("iapf", "world_6", "timeout", 100.0, 0.0),
        # world 2: not one of the 50; reached in 10 s
        ("iapf", "world_2", "reached", 10.0, 0.4),
        ("iapf", "world_4", "error", math.nan, math.nan),  # errors do not count
    ]
    evaluation, everything = barn_evaluation(_records(rows))
    assert evaluation.selection == "evaluation (50 x 10)" and everything.selection == "all worlds"
    # per world first: world 0 weighs as much as world 6, whatever its number of runs
    assert (evaluation.worlds, evaluation.missing) == (2, 48)
    assert (evaluation.runs_min, evaluation.runs_max) == (1, 4)
    assert evaluation.success == pytest.approx((0.75 + 0.0) / 2)
    assert evaluation.collision == pytest.approx((0.25 + 0.0) / 2)
    assert evaluation.timeout == pytest.approx((0.0 + 1.0) / 2)
    assert evaluation.score == pytest.approx((0.15 + 0.0) / 2)
    # the time: the mean over the worlds with a success of their successful runs' mean
    assert evaluation.time_s == pytest.approx(30.0)
    assert everything.worlds == 3 and everything.missing == 0
    assert everything.success == pytest.approx((0.75 + 0.0 + 1.0) / 3)
    assert everything.score == pytest.approx((0.15 + 0.0 + 0.4) / 3)
    assert everything.time_s == pytest.approx((30.0 + 10.0) / 2)
    text = format_barn_evaluation([evaluation, everything])
    assert "evaluation (50 x 10)" in text and "2 (48 missing)" in text and "1-4" in text


def test_only_barn_records_of_known_worlds_count():
    t = _records([("rpp", "world_0", "reached", 20.0, 0.3)])
    assert barn_evaluation(t.drop(["protocol"])) == []
    floor = t.set_column(2, "protocol", pa.array(["floor"]))
    assert barn_evaluation(floor) == []
    (only_all,) = barn_evaluation(_records([("rpp", "world_2", "reached", 20.0, 0.3)]))
    assert only_all.selection == "all worlds" and only_all.success == 1.0
