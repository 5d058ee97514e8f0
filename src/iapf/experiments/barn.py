"""BARN's evaluation as the challenge reports it: per world, then across worlds.

The challenge's ``test.sh`` runs a navigation stack on 50 BARN worlds, ``0, 6, 12, ..., 294``
(:data:`EVALUATION_WORLDS`), 10 times each, and its ``report_test.py`` averages each measure
over the runs of a world first, then over the worlds: success, collision and timeout rates
and the score (``success * t_opt / clip(t, 2 t_opt, 8 t_opt)``); the time is the mean over
the worlds with a success of the mean time of their successful runs. :func:`barn_evaluation`
does the same on online records (``iapf bench run barn --drive``), once over the 50 worlds
of the evaluation (those present) and once over every world present, per controller and
parameter set; the runs of a world are its seeds (each seed draws the laser's noise anew).

Examples
--------
>>> EVALUATION_WORLDS[:3], EVALUATION_WORLDS[-1], len(EVALUATION_WORLDS)
((0, 6, 12), 294, 50)
>>> world_index("world_294"), world_index("floor-1-0")
(294, None)
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from .summary import mean_interval, text_table

__all__ = [
    "EVALUATION_WORLDS",
    "EVALUATION_RUNS",
    "BarnEvaluation",
    "world_index",
    "barn_evaluation",
    "format_barn_evaluation",
]

EVALUATION_WORLDS = tuple(range(0, 300, 6))
"""The 50 worlds of the challenge's evaluation (``test.sh``: ``n = i * 6`` for i in 0..49)."""
EVALUATION_RUNS = 10
"""Runs per world in the challenge's evaluation (``test.sh``: ``for j in {1..10}``)."""
_WORLD = re.compile(r"(?:.*/)?world_(\d+)")


def world_index(name: str) -> int | None:
    """The BARN world number of a problem named ``world_N`` (None for any other name)."""
    m = _WORLD.fullmatch(name)
    return int(m.group(1)) if m else None


@dataclass(frozen=True)
class BarnEvaluation:
    """One controller and parameter set over a selection of worlds, as ``report_test.py``
    prints it (means of per-world means), with how many worlds and runs it saw."""

    method: str
    params: str
    selection: str  # "evaluation (50 x 10)" or "all worlds"
    worlds: int
    missing: int  # worlds of the selection without a record (the evaluation: of 50)
    runs_min: int
    runs_max: int
    success: float
    collision: float
    timeout: float
    score: float
    score_low: float  # the score's 95% interval over the worlds (Student's t)
    score_high: float
    time_s: float

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def _evaluate(
    method: str,
    params: str,
    selection: str,
    rows: dict[int, list[tuple[str, float, float]]],
    want: int,
) -> BarnEvaluation:
    worlds = sorted(rows)
    per = {k: rows[k] for k in worlds}
    success = [np.mean([s == "reached" for s, _, _ in per[k]]) for k in worlds]
    collision = [np.mean([s == "collided" for s, _, _ in per[k]]) for k in worlds]
    timeout = [np.mean([s not in ("reached", "collided") for s, _, _ in per[k]]) for k in worlds]
    score = np.array([np.mean([sc for _, _, sc in per[k]]) for k in worlds])
    times = [
        np.mean([t for s, t, _ in per[k] if s == "reached"])
        for k in worlds
        if any(s == "reached" for s, _, _ in per[k])
    ]
    n = len(worlds)
    est = mean_interval(score.astype(np.float64))
    counts = [len(per[k]) for k in worlds]
    return BarnEvaluation(
        method=method,
        params=params,
        selection=selection,
        worlds=n,
        missing=max(want - n, 0),
        runs_min=min(counts) if counts else 0,
        runs_max=max(counts) if counts else 0,
        success=float(np.mean(success)) if n else math.nan,
        collision=float(np.mean(collision)) if n else math.nan,
        timeout=float(np.mean(timeout)) if n else math.nan,
        score=est.value,
        score_low=est.low,
        score_high=est.high,
        time_s=float(np.mean(times)) if times else math.nan,
    )


def barn_evaluation(table: pa.Table) -> list[BarnEvaluation]:
    """BARN's evaluation of the BARN records of ``table`` (``protocol == "barn"``, status
    not ``error``): per controller and parameter set, the 50-world evaluation (when any of
    its worlds is present) and all the worlds present. Empty without BARN records.

    Examples
    --------
    >>> rows = {"method": ["iapf"] * 3, "params": [""] * 3, "protocol": ["barn"] * 3,
    ...         "scenario": ["world_0", "world_0", "world_2"],
    ...         "status": ["reached", "collided", "reached"],
    ...         "time_s": [20.0, 5.0, 30.0], "score": [0.3, 0.0, 0.2]}
    >>> ev = barn_evaluation(pa.table(rows))
    >>> [(e.selection, e.worlds, e.success, e.score) for e in ev]
    [('evaluation (50 x 10)', 1, 0.5, 0.15), ('all worlds', 2, 0.75, 0.175)]
    """
    need = {"method", "params", "protocol", "scenario", "status", "time_s", "score"}
    if not need <= set(table.column_names):
        return []
    cols = {c: table.column(c).to_pylist() for c in need}
    groups: dict[tuple[str, str], dict[int, list[tuple[str, float, float]]]] = {}
    for i in range(table.num_rows):
        if cols["protocol"][i] != "barn" or cols["status"][i] == "error":
            continue
        k = world_index(str(cols["scenario"][i]))
        if k is None:
            continue
        key = (str(cols["method"][i]), str(cols["params"][i] or ""))
        t, sc = cols["time_s"][i], cols["score"][i]
        groups.setdefault(key, {}).setdefault(k, []).append(
            (str(cols["status"][i]), float("nan" if t is None else t), float(sc or 0.0))
        )
    out = []
    for (method, params), worlds in groups.items():
        chosen = {k: v for k, v in worlds.items() if k in EVALUATION_WORLDS}
        if chosen:
            out.append(
                _evaluate(method, params, "evaluation (50 x 10)", chosen, len(EVALUATION_WORLDS))
            )
        out.append(_evaluate(method, params, "all worlds", worlds, 0))
    return out


def format_barn_evaluation(rows: Sequence[BarnEvaluation]) -> str:
    """The evaluation as a text table (rates in percent, the score with its interval)."""
    from .drive_summary import drive_label

    def pct(v: float) -> str:
        return "-" if not math.isfinite(v) else f"{100 * v:.1f}"

    cells: list[tuple[str, ...]] = [
        (
            " ".join([drive_label(r.method)] + ([r.params] if r.params else [])),
            r.selection,
            f"{r.worlds}" + (f" ({r.missing} missing)" if r.missing else ""),
            f"{r.runs_min}" if r.runs_min == r.runs_max else f"{r.runs_min}-{r.runs_max}",
            pct(r.success),
            pct(r.collision),
            pct(r.timeout),
            "-"
            if not math.isfinite(r.score)
            else f"{r.score:.4f}"
            + (f" [{r.score_low:.3f}, {r.score_high:.3f}]" if math.isfinite(r.score_low) else ""),
            "-" if not math.isfinite(r.time_s) else f"{r.time_s:.2f}",
        )
        for r in rows
    ]
    headers = (
        "controller",
        "worlds",
        "n",
        "runs",
        "success %",
        "collision %",
        "timeout %",
        "score",
        "time s",
    )
    return text_table(headers, cells)
