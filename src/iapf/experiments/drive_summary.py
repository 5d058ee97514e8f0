"""Summaries of online records: per controller and parameter set, the rates and the score.

Rates are over the *valid* episodes (all but ``error``), with Wilson's 95% interval:
success (reached), collision (and its two kinds: ``static``, ``moving``) and timeout — as
BARN counts it, every failure that is not a collision: our ``timeout``, ``stuck`` (no
progress three times in a row) and ``no_path`` (none on the robot's map for 5 s), split
in the outcome table. The score (BARN's, over the valid episodes with an optimal time)
and the time to goal (over the reached ones) are means with Student's t 95% interval;
compute time per control step is the mean of the episodes' means and the median of
their 99th percentiles. The crowd measures, as CrowdNav reports them
(:mod:`iapf.online.crowd_measures`): the discomfort frequency pooled over the valid
episodes (their steps with a person within 0.2 m over all their steps), the minimum
separation from people (the mean of the episodes' smallest edge-to-edge distance, over
the valid episodes with people) and the path length of the reached episodes.
Tracking (:mod:`iapf.online.track_quality`): the means over the episodes with people in
view of their position and velocity errors and their recall (``nan`` for records without
these columns). :func:`iapf.experiments.summary.paired` pairs these groups with a
baseline as it does planning groups.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from ..errors import IapfError
from .summary import Estimate, float_column, group_masks, mean_interval, text_table, wilson

__all__ = [
    "DriveSummary",
    "is_drive_records",
    "summarize_drives",
    "format_drive_table",
    "drive_table_rows",
    "DRIVE_HEADERS",
    "FAILED_OTHERWISE",
    "drive_label",
]

FAILED_OTHERWISE = ("timeout", "stuck", "no_path")
"""The statuses BARN counts as a timeout: no success and no collision."""
EXCLUDED = ("error",)


def drive_label(method: str) -> str:
    """The label a controller goes by in tables and figures.

    Examples
    --------
    >>> drive_label("iapf"), drive_label("dwa"), drive_label("mine")
    ('IAPF', 'DWA', 'mine')
    """
    from .driving import controller_label

    return controller_label(method)


@dataclass(frozen=True)
class DriveSummary:
    """The summary of one controller and parameter set (and suite, when split by suite)."""

    method: str
    params: str
    suite: str | None
    episodes: int
    valid: int
    statuses: dict[str, int]
    success: Estimate
    collision: Estimate
    collision_static: Estimate
    collision_moving: Estimate
    timeout: Estimate
    score: Estimate
    time_s: Estimate
    median_time_s: float
    step_ms: Estimate
    step_ms_p99: float
    discomfort: Estimate = Estimate(math.nan, math.nan, math.nan, 0)
    min_separation_m: Estimate = Estimate(math.nan, math.nan, math.nan, 0)
    length_m: Estimate = Estimate(math.nan, math.nan, math.nan, 0)
    track_position_error: Estimate = Estimate(math.nan, math.nan, math.nan, 0)
    track_velocity_error: Estimate = Estimate(math.nan, math.nan, math.nan, 0)
    track_recall: Estimate = Estimate(math.nan, math.nan, math.nan, 0)

    @property
    def label(self) -> str:
        parts = [drive_label(self.method)] + ([self.params] if self.params else [])
        if self.suite is not None:
            parts.append(f"[{self.suite}]")
        return " ".join(parts)

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["label"] = self.label
        return d


def is_drive_records(table: pa.Table) -> bool:
    """Whether ``table`` holds online records (``iapf bench run --drive``)."""
    return {"time_s", "score", "collided_with"} <= set(table.column_names)


def _strings(table: pa.Table, name: str) -> np.ndarray[Any, Any]:
    return np.array(["" if v is None else str(v) for v in table.column(name).to_pylist()])


def summarize_drives(table: pa.Table, *, by_suite: bool = False) -> list[DriveSummary]:
    """One :class:`DriveSummary` per controller and parameter set, in the order of the
    records (and per suite when ``by_suite``)."""
    needed = ("method", "params", "suite", "status", "time_s", "score", "step_ms_mean")
    missing = [c for c in needed if c not in table.column_names]
    if missing:
        raise IapfError(f"these are not online iapf records: no column {', '.join(missing)}")
    if table.num_rows == 0:
        raise IapfError("there are no records to summarise")
    table = table.sort_by("episode")
    method, params = _strings(table, "method"), _strings(table, "params")
    suite, status = _strings(table, "suite"), _strings(table, "status")
    hit = _strings(table, "collided_with")
    t, score = float_column(table, "time_s"), float_column(table, "score")
    step, p99 = float_column(table, "step_ms_mean"), float_column(table, "step_ms_p99")
    crowd = _crowd_columns(table)
    tracking = {
        name: float_column(table, name)
        if name in table.column_names
        else np.full(table.num_rows, math.nan)
        for name in ("track_position_error", "track_velocity_error", "track_recall")
    }
    out = []
    for m, p, s, sel in group_masks(method, params, suite, by_suite):
        st = status[sel]
        valid = ~np.isin(st, EXCLUDED)
        n = int(valid.sum())
        reached = st == "reached"
        collided = st == "collided"

        def rate(mask: np.ndarray[Any, Any], n: int = n) -> Estimate:
            return wilson(int(mask.sum()), n)

        out.append(
            DriveSummary(
                method=m,
                params=p,
                suite=s,
                episodes=int(sel.sum()),
                valid=n,
                statuses={
                    str(k): int(v) for k, v in zip(*np.unique(st, return_counts=True), strict=True)
                },
                success=rate(reached),
                collision=rate(collided),
                collision_static=rate(collided & (hit[sel] == "static")),
                collision_moving=rate(collided & (hit[sel] == "moving")),
                timeout=rate(np.isin(st, FAILED_OTHERWISE)),
                score=mean_interval(score[sel][valid]),
                time_s=mean_interval(t[sel][reached]),
                median_time_s=float(np.median(t[sel][reached])) if reached.any() else math.nan,
                step_ms=mean_interval(step[sel][valid]),
                step_ms_p99=float(np.median(p99[sel][valid])) if n else math.nan,
                **_crowd_measures(crowd, sel, valid, reached),
                **{k: mean_interval(v[sel][valid]) for k, v in tracking.items()},
            )
        )
    return out


def _crowd_columns(table: pa.Table) -> dict[str, np.ndarray[Any, Any]]:
    """The columns of the crowd measures; NaN in the records of a run that predates them."""
    nan = np.full(table.num_rows, math.nan)
    return {
        name: float_column(table, name) if name in table.column_names else nan
        for name in ("discomfort_steps", "steps", "min_clearance_moving", "people", "length_m")
    }


def _crowd_measures(
    c: dict[str, np.ndarray[Any, Any]],
    sel: np.ndarray[Any, Any],
    valid: np.ndarray[Any, Any],
    reached: np.ndarray[Any, Any],
) -> dict[str, Estimate]:
    close, steps = c["discomfort_steps"][sel][valid], c["steps"][sel][valid]
    known = np.isfinite(close) & np.isfinite(steps)
    total = float(steps[known].sum())
    pooled = float(close[known].sum()) / total if total > 0 else math.nan
    sep = c["min_clearance_moving"][sel][valid]
    with_people = c["people"][sel][valid] > 0
    return {
        "discomfort": Estimate(pooled, math.nan, math.nan, int(known.sum()) if total else 0),
        "min_separation_m": mean_interval(sep[with_people]),
        "length_m": mean_interval(c["length_m"][sel][reached]),
    }


DRIVE_HEADERS = (
    "controller",
    "n",
    "success %",
    "collision %",
    "static/moving",
    "timeout %",
    "score",
    "time to goal s",
    "step ms",
    "p99",
    "discomfort %",
    "min sep m",
    "path m",
)


def _count(e: Estimate) -> int:
    return int(round(e.value * e.n)) if e.n else 0


def _short(e: Estimate, digits: int = 2, scale: float = 1.0) -> str:
    return "-" if e.n == 0 or not math.isfinite(e.value) else f"{e.value * scale:.{digits}f}"


def drive_table_rows(groups: list[DriveSummary]) -> list[tuple[str, ...]]:
    """The printed table's cells, one tuple per group (see :data:`DRIVE_HEADERS`)."""
    return [
        (
            g.label,
            str(g.valid),
            g.success.text(100, 1),
            g.collision.text(100, 1),
            f"{_count(g.collision_static)}/{_count(g.collision_moving)}",
            g.timeout.text(100, 1),
            g.score.text(1, 3),
            g.time_s.text(1, 1),
            _short(g.step_ms),
            "-" if not math.isfinite(g.step_ms_p99) else f"{g.step_ms_p99:.2f}",
            _short(g.discomfort, 1, 100),
            _short(g.min_separation_m),
            _short(g.length_m),
        )
        for g in groups
    ]


def format_drive_table(groups: list[DriveSummary]) -> str:
    """The summary as a text table."""
    return text_table(DRIVE_HEADERS, drive_table_rows(groups))
