"""Summaries of records: per method and parameter set, rates and means with 95% intervals.

Rates (success, collision) are over the *valid* episodes: those that ran to an outcome on
a solvable problem (statuses ``no path``, ``invalid start``, ``invalid goal`` and
``error`` are counted apart). Their interval is Wilson's score interval. The path
measures (length ratio to the shortest path, smoothness, jitter) are over the reached
episodes, planning time over the valid ones; their interval is Student's t interval of
the mean. :func:`paired` compares each group with a baseline on the episodes they share
(same suite, scenario and seed): who reached the goal where the other did not, and
McNemar's exact test of the difference.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any, Protocol

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
from numpy.typing import NDArray
from scipy import stats

from ..errors import IapfError
from ..planners import PLANNERS

__all__ = [
    "Estimate",
    "GroupSummary",
    "Paired",
    "summarize",
    "paired",
    "group_rows",
    "wilson",
    "mean_interval",
    "EXCLUDED",
    "float_column",
    "group_masks",
    "text_table",
]

EXCLUDED = ("no path", "invalid start", "invalid goal", "error")
LEVEL = 0.95


@dataclass(frozen=True)
class Estimate:
    """A value with its 95% interval (``nan`` where it is undefined) and its sample size.

    Examples
    --------
    >>> e = wilson(9, 10)
    >>> round(e.value, 2), round(e.low, 3), round(e.high, 3), e.n
    (0.9, 0.596, 0.982, 10)
    """

    value: float
    low: float
    high: float
    n: int

    def text(self, scale: float = 1.0, digits: int = 2, unit: str = "") -> str:
        if self.n == 0 or not math.isfinite(self.value):
            return "-"
        v, lo, hi = (x * scale for x in (self.value, self.low, self.high))
        if not (math.isfinite(lo) and math.isfinite(hi)):
            return f"{v:.{digits}f}{unit}"
        return f"{v:.{digits}f}{unit} [{lo:.{digits}f}, {hi:.{digits}f}]"


def wilson(k: int, n: int) -> Estimate:
    """The rate ``k / n`` with Wilson's 95% score interval.

    Examples
    --------
    >>> e = wilson(8, 10)
    >>> round(e.value, 3), round(e.low, 4), round(e.high, 4)
    (0.8, 0.4902, 0.9433)
    """
    if n == 0:
        return Estimate(math.nan, math.nan, math.nan, 0)
    ci = stats.binomtest(k, n).proportion_ci(LEVEL, method="wilson")
    return Estimate(k / n, float(ci.low), float(ci.high), n)


def mean_interval(x: NDArray[np.float64]) -> Estimate:
    """The mean of the finite values of ``x`` with Student's t 95% interval.

    Examples
    --------
    >>> e = mean_interval(np.array([1.0, 2.0, 3.0, np.nan]))
    >>> e.value, round(e.low, 4), round(e.high, 4), e.n
    (2.0, -0.4841, 4.4841, 3)
    """
    x = x[np.isfinite(x)]
    n = len(x)
    if n == 0:
        return Estimate(math.nan, math.nan, math.nan, 0)
    m = float(x.mean())
    if n == 1:
        return Estimate(m, math.nan, math.nan, 1)
    half = float(stats.t.ppf(0.5 + LEVEL / 2, n - 1) * x.std(ddof=1) / math.sqrt(n))
    return Estimate(m, m - half, m + half, n)


@dataclass(frozen=True)
class GroupSummary:
    """The summary of one method and parameter set (and suite, when split by suite)."""

    method: str
    params: str
    suite: str | None
    episodes: int
    valid: int
    statuses: dict[str, int]
    success: Estimate
    collision: Estimate
    length_ratio: Estimate
    smoothness: Estimate
    jitter: Estimate
    time_ms: Estimate
    median_time_ms: float

    @property
    def label(self) -> str:
        name = PLANNERS[self.method].label if self.method in PLANNERS else self.method
        parts = [name] + ([self.params] if self.params else [])
        if self.suite is not None:
            parts.append(f"[{self.suite}]")
        return " ".join(parts)

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["label"] = self.label
        return d


def _column(table: pa.Table, name: str) -> NDArray[Any]:
    return np.asarray(table.column(name).to_numpy(zero_copy_only=False))


def float_column(table: pa.Table, name: str) -> NDArray[np.float64]:
    """Column ``name`` of ``table`` as float64 (a null becomes NaN), for the summaries.

    Examples
    --------
    >>> float_column(pa.table({"t": [1, None, 3]}), "t")
    array([ 1., nan,  3.])
    """
    return np.asarray(table.column(name).cast(pa.float64()).to_numpy(zero_copy_only=False))


def group_masks(
    method: NDArray[Any], params: NDArray[Any], suite: NDArray[Any], by_suite: bool
) -> list[tuple[str, str, str | None, NDArray[np.bool_]]]:
    """The groups of the records: ``(method, params, suite, rows)`` per method and parameter
    set (and suite when ``by_suite``; else None), in the order they first appear, with the
    mask of their rows."""
    keys: dict[tuple[str, str, str | None], None] = {}
    for m, p, s in zip(method, params, suite, strict=True):
        keys.setdefault((m, p, s if by_suite else None), None)
    return [
        (m, p, s, (method == m) & (params == p) & ((suite == s) if s is not None else True))
        for m, p, s in keys
    ]


def summarize(table: pa.Table, *, by_suite: bool = False) -> list[GroupSummary]:
    """One :class:`GroupSummary` per method and parameter set, in the order of the methods
    in the records (and per suite when ``by_suite``)."""
    needed = (
        "method",
        "params",
        "suite",
        "status",
        "length_ratio",
        "smoothness_sum",
        "jitter",
        "planning_time",
        "episode",
    )
    missing = [c for c in needed if c not in table.column_names]
    if missing:
        raise IapfError(f"these are not iapf records: no column {', '.join(missing)}")
    if table.num_rows == 0:
        raise IapfError("there are no records to summarise")
    key = [c for c in ("suite", "scenario", "method", "params", "seed") if c in table.column_names]
    if len(key) == 5:
        n_keys = table.group_by(key, use_threads=False).aggregate([]).num_rows
        if n_keys != table.num_rows:
            raise IapfError(
                f"{table.num_rows - n_keys} episodes are recorded more than once: "
                "these records are not one experiment's"
            )
    table = table.sort_by("episode")
    method = _column(table, "method").astype(str)
    params = np.array(["" if p is None else p for p in table.column("params").to_pylist()])
    suite = _column(table, "suite").astype(str)
    status = _column(table, "status").astype(str)
    ratio, smooth = float_column(table, "length_ratio"), float_column(table, "smoothness_sum")
    jit, ptime = float_column(table, "jitter"), float_column(table, "planning_time")
    out = []
    for m, p, s, sel in group_masks(method, params, suite, by_suite):
        st = status[sel]
        valid = ~np.isin(st, EXCLUDED)
        reached = st == "reached"
        n_valid = int(valid.sum())
        out.append(
            GroupSummary(
                method=m,
                params=p,
                suite=s,
                episodes=int(sel.sum()),
                valid=n_valid,
                statuses={
                    str(k): int(v) for k, v in zip(*np.unique(st, return_counts=True), strict=True)
                },
                success=wilson(int(reached.sum()), n_valid),
                collision=wilson(int((st == "collided").sum()), n_valid),
                length_ratio=mean_interval(ratio[sel][reached]),
                smoothness=mean_interval(smooth[sel][reached]),
                jitter=mean_interval(jit[sel][reached]),
                time_ms=mean_interval(1e3 * ptime[sel][valid]),
                median_time_ms=float(np.median(1e3 * ptime[sel][valid])) if n_valid else math.nan,
            )
        )
    return out


HEADERS = (
    "method",
    "n",
    "valid",
    "success %",
    "collision %",
    "length ratio",
    "smoothness rad",
    "jitter",
    "time ms",
)


def table_rows(groups: list[GroupSummary]) -> list[tuple[str, ...]]:
    """The printed table's cells, one tuple per group (see :data:`HEADERS`)."""
    return [
        (
            g.label,
            str(g.episodes),
            str(g.valid),
            g.success.text(100, 1),
            g.collision.text(100, 1),
            g.length_ratio.text(1, 3),
            g.smoothness.text(1, 2),
            g.jitter.text(1, 1),
            g.time_ms.text(1, 2),
        )
        for g in groups
    ]


def format_table(groups: list[GroupSummary]) -> str:
    return text_table(HEADERS, table_rows(groups))


def text_table(headers: tuple[str, ...], body: list[tuple[str, ...]], left: int = 1) -> str:
    """A plain-text table: columns as wide as their widest cell, the first ``left`` of them
    aligned left and the rest right, a rule under the headers.

    Examples
    --------
    >>> print(text_table(("method", "n"), [("iapf", "12"), ("apf", "3")]))
    method   n
    ------  --
    iapf    12
    apf      3
    """
    rows = [headers, *body]
    widths = [max(len(r[i]) for r in rows) for i in range(len(headers))]
    lines = [
        "  ".join(
            c.ljust(w) if i < left else c.rjust(w)
            for i, (c, w) in enumerate(zip(r, widths, strict=True))
        )
        for r in rows
    ]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


@dataclass(frozen=True)
class Paired:
    """A group against the baseline on the problems both ran (valid for both)."""

    label: str
    baseline: str
    pairs: int
    both: int  # both reached
    only_this: int  # this group reached, the baseline did not
    only_baseline: int
    p_value: float  # McNemar's exact test (two-sided binomial on the discordant pairs)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


class Group(Protocol):
    """What pairing and selecting records need of a group (planning or online)."""

    @property
    def method(self) -> str: ...
    @property
    def params(self) -> str: ...
    @property
    def suite(self) -> str | None: ...
    @property
    def label(self) -> str: ...


def group_rows(table: pa.Table, g: Group) -> pa.Table:
    """The records of group ``g``: its method and parameter set (and suite, if split)."""
    sel = pc.and_(
        pc.equal(table.column("method"), g.method),
        pc.equal(pc.fill_null(table.column("params"), ""), g.params),
    )
    if g.suite is not None:
        sel = pc.and_(sel, pc.equal(table.column("suite"), g.suite))
    return table.filter(sel)


def _outcomes(table: pa.Table, g: Group) -> dict[tuple[str, str, int], str]:
    rows = group_rows(table, g).select(["suite", "scenario", "seed", "status"]).to_pylist()
    return {(r["suite"], r["scenario"], r["seed"]): r["status"] for r in rows}


def paired(table: pa.Table, groups: Sequence[Group], baseline: str | None = None) -> list[Paired]:
    """Every group against the baseline (the group labelled ``baseline``, default the first;
    per suite when the groups are split by suite) on their shared valid episodes."""
    if not groups:
        return []
    first = groups[0]
    if baseline is not None:
        named = [g for g in groups if g.label == baseline or g.label.split(" [")[0] == baseline]
        if not named:
            labels = sorted({g.label.split(" [")[0] for g in groups})
            raise IapfError(f"--baseline: no group {baseline!r}; groups are {', '.join(labels)}")
        first = named[0]
    out = []
    for base in [g for g in groups if (g.method, g.params) == (first.method, first.params)]:
        ref = _outcomes(table, base)
        for g in groups:
            if g is base or g.suite != base.suite:
                continue
            mine = _outcomes(table, g)
            keys = [
                k for k in mine if k in ref and mine[k] not in EXCLUDED and ref[k] not in EXCLUDED
            ]
            a = [mine[k] == "reached" for k in keys]
            b = [ref[k] == "reached" for k in keys]
            only_this = sum(x and not y for x, y in zip(a, b, strict=True))
            only_base = sum(y and not x for x, y in zip(a, b, strict=True))
            both = sum(x and y for x, y in zip(a, b, strict=True))
            discordant = only_this + only_base
            p = stats.binomtest(only_this, discordant).pvalue if discordant else 1.0
            out.append(Paired(g.label, base.label, len(keys), both, only_this, only_base, float(p)))
    return out


PAIRED_HEADERS = (
    "method",
    "against",
    "pairs",
    "both reached",
    "only this",
    "only baseline",
    "McNemar p",
)


def paired_rows(pairs: list[Paired]) -> list[tuple[str, ...]]:
    return [
        (
            p.label,
            p.baseline,
            str(p.pairs),
            str(p.both),
            str(p.only_this),
            str(p.only_baseline),
            f"{p.p_value:.3g}",
        )
        for p in pairs
    ]


def format_paired(pairs: list[Paired]) -> str:
    return text_table(PAIRED_HEADERS, paired_rows(pairs), left=2)
