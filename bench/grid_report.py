"""Summaries of stored grid-search records: tables per map, the targets, growth, a plot.

Everything here reads only the records that :mod:`grid_search` wrote, so a stored JSON can
be summarised again without running anything (``grid_search.py --summarise FILE``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from grid_scoring import growth_exponent

Record = dict[str, Any]
REFERENCE = "pyastar2d"
TARGETS = (  # method, largest median time as a multiple of pyastar2d's, in words
    ("iapf.astar", 1.0, "≤ 1.0×"),
    ("iapf.jps", 1.0 / 3.0, "≤ 0.333×"),
    ("GridSearch.jps", 0.1, "≤ 0.1×"),
)
ALSO = ("GridSearch.astar", "iapf.astar euclidean")  # reported beside the targets
GROWTH_METHODS = ("iapf.astar", "iapf.jps", "GridSearch.jps", REFERENCE)
ADJACENT_TARGET_US = 10.0  # a GridSearch query to a neighbour cell


def markdown_table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    """A GitHub-markdown table; numbers right-aligned.

    Examples
    --------
    >>> print(markdown_table(["a", "b"], [["x", 1]]))
    | a | b |
    |---|--:|
    | x | 1 |
    """
    numeric = [bool(rows) and all(_is_number(r[i]) for r in rows) for i in range(len(headers))]
    rule = ["--:" if n else "---" for n in numeric]
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join(rule) + "|"]
    lines += ["| " + " | ".join(str(v) for v in r) + " |" for r in rows]
    return "\n".join(lines)


def _is_number(v: object) -> bool:
    if isinstance(v, int | float):
        return True
    text = str(v).rstrip("×%").replace(",", "")
    try:
        float(text)
    except ValueError:
        return False
    return True


def _by(records: list[Record], map_name: str, method: str) -> list[Record]:
    return [r for r in records if r["map"] == map_name and r["method"] == method]


def _median_ms(records: list[Record]) -> float:
    return float(np.median([r["ms"] for r in records])) if records else math.nan


def _ratio(records: list[Record], map_name: str, method: str) -> float:
    """Median time of ``method`` over pyastar2d's median on the very same queries."""
    mine = _by(records, map_name, method)
    queries = {r["query"] for r in mine}
    ref = [r for r in _by(records, map_name, REFERENCE) if r["query"] in queries]
    if not mine or not ref:
        return math.nan
    same = [r for r in mine if r["query"] in {q["query"] for q in ref}]
    return _median_ms(same) / _median_ms(ref)


def _fmt(value: float, digits: int = 3) -> str:
    if not math.isfinite(value):
        return "–"
    if value == 0:
        return "0"
    magnitude = math.floor(math.log10(abs(value)))
    decimals = max(0, digits - 1 - magnitude)
    return f"{value:,.{decimals}f}"


def map_table(run: dict[str, Any], map_info: dict[str, Any]) -> str:
    """One row per method on one map."""
    records = run["records"]
    name = map_info["name"]
    rows = []
    for method in run["methods"]:
        mine = _by(records, name, method["name"])
        setup = map_info["setup_s"].get(method["name"])
        if not mine:
            continue
        ms = np.array([r["ms"] for r in mine])
        valid = [r for r in mine if r["valid"]]
        cut_paths = sum(1 for r in mine if r["corner_cuts"] > 0)
        cut_steps = sum(r["corner_cuts"] for r in mine)
        excess = [r["excess_pct"] for r in valid if r["excess_pct"] is not None]
        rows.append(
            [
                method["name"],
                f"{len(mine)}/{map_info['queries']}",
                f"{setup:.3f}" if setup is not None else "–",
                _fmt(float(np.median(ms))),
                _fmt(float(np.percentile(ms, 90))),
                _fmt(_ratio(records, name, method["name"])) + "×",
                f"{sum(r['match'] for r in mine)}/{len(mine)}",
                str(len(mine) - len(valid)),
                f"{cut_paths} ({cut_steps})",
                _fmt(float(np.mean(excess)), 2) if excess else "–",
                _fmt(float(np.max(excess)), 2) if excess else "–",
            ]
        )
    headers = [
        "method",
        "queries",
        "setup s",
        "median ms",
        "p90 ms",
        "× pyastar2d",
        "optimal",
        "invalid",
        "corner cuts: paths (steps)",
        "excess % mean",
        "excess % max",
    ]
    shape = "×".join(str(n) for n in map_info["shape"])
    title = f"#### {name} ({shape}, {map_info['free_cells']:,} free cells)"
    notes = [f"- {n}" for n in map_info["notes"]]
    return "\n".join([title, "", markdown_table(headers, rows), "", *notes])


def target_maps(run: dict[str, Any]) -> list[str]:
    """The maps the targets are stated on: the 1024² indoor floor and every MovingAI map."""
    out = []
    for m in run["maps"]:
        if m["kind"] == "indoor" and tuple(m["shape"]) == (1024, 1024):
            out.append(m["name"])
        elif m["kind"] == "movingai":
            out.append(m["name"])
    return out


def target_table(run: dict[str, Any]) -> str:
    """Each target on each of its maps: our median, pyastar2d's, the ratio, met or not."""
    records = run["records"]
    rows = []
    for method, bound, goal in [*TARGETS, *((m, math.nan, "–") for m in ALSO)]:
        for name in target_maps(run):
            mine = _by(records, name, method)
            ref = _by(records, name, REFERENCE)
            if not mine or not ref:
                continue
            ratio = _ratio(records, name, method)
            optimal = f"{sum(r['match'] for r in mine)}/{len(mine)}"
            met = "–" if math.isnan(bound) else ("yes" if ratio <= bound else "**no**")
            rows.append(
                [
                    method,
                    name,
                    _fmt(_median_ms(mine)),
                    _fmt(_median_ms(ref)),
                    _fmt(ratio) + "×",
                    goal,
                    met,
                    optimal,
                ]
            )
    if not rows:
        return "No target map (indoor 1024², MovingAI) in this run."
    headers = ["method", "map", "median ms", "pyastar2d ms", "ratio", "target", "met", "optimal"]
    return markdown_table(headers, rows)


def adjacent_table(run: dict[str, Any]) -> str:
    """The fixed cost: a query from a free cell to a free neighbour, per method, µs."""
    methods = [x["name"] for x in run["methods"]]
    maps = [m for m in run["maps"] if m.get("adjacent_us")]
    shown = [x for x in methods if any(x in m["adjacent_us"] for m in maps)]
    if not maps or not shown:
        return "No adjacent-cell queries in this run."
    rows = [
        [m["name"], *(_fmt(m["adjacent_us"][x]) if x in m["adjacent_us"] else "–" for x in shown)]
        for m in maps
    ]
    return markdown_table(["map", *[f"{x} µs" for x in shown]], rows)


def grid_search_table(run: dict[str, Any]) -> str:
    """GridSearch per map: build, memory, adjacent queries, median queries and ratios."""
    records = run["records"]
    rows = []
    for m in run["maps"]:
        gs = m.get("grid_search")
        if not gs:
            continue
        adj = m.get("adjacent_us", {})
        row = [
            m["name"],
            _fmt(gs["build_s"]),
            _fmt(gs["nbytes"] / 2**20),
            str(gs["landmarks"]),
        ]
        for method in ("GridSearch.astar", "GridSearch.jps"):
            met = adj.get(method, math.nan) <= ADJACENT_TARGET_US
            row.append(_fmt(adj.get(method, math.nan)) + ("" if met else " (**over 10**)"))
        for method in ("GridSearch.astar", "GridSearch.jps"):
            row.append(_fmt(_median_ms(_by(records, m["name"], method))))
            row.append(_fmt(_ratio(records, m["name"], method)) + "×")
        rows.append(row)
    if not rows:
        return "GridSearch did not run."
    headers = [
        "map",
        "build s",
        "MiB",
        "landmarks",
        "astar adjacent µs",
        "jps adjacent µs",
        "astar median ms",
        "astar × pyastar2d",
        "jps median ms",
        "jps × pyastar2d",
    ]
    return markdown_table(headers, rows)


def growth_rows(run: dict[str, Any]) -> tuple[list[dict[str, Any]], dict[str, float]]:
    """Per indoor map: cells and each growth method's median/p10/p90; fitted exponents."""
    records = run["records"]
    indoor = sorted((m for m in run["maps"] if m["kind"] == "indoor"), key=lambda m: m["cells"])
    rows = []
    for m in indoor:
        row: dict[str, Any] = {"map": m["name"], "cells": m["cells"], "free": m["free_cells"]}
        for method in GROWTH_METHODS:
            ms = [r["ms"] for r in _by(records, m["name"], method)]
            if ms:
                row[method] = tuple(float(np.percentile(ms, p)) for p in (50, 10, 90))
        rows.append(row)
    exponents = {}
    for method in GROWTH_METHODS:
        pts = [(r["cells"], r[method][0]) for r in rows if method in r]
        if len(pts) >= 2:
            exponents[method] = growth_exponent([p[0] for p in pts], [p[1] for p in pts])
    return rows, exponents


def growth_words(exponent: float) -> str:
    """A measured exponent of time against cells, in words.

    Examples
    --------
    >>> growth_words(1.04)
    'about linear in the number of cells'
    """
    if exponent < 0.8:
        return "sub-linear in the number of cells"
    if exponent <= 1.2:
        return "about linear in the number of cells"
    if exponent <= 1.6:
        return "faster than linear in the number of cells"
    return "close to quadratic in the number of cells, or worse"


def growth_table(run: dict[str, Any]) -> str:
    rows, exponents = growth_rows(run)
    methods = [m for m in GROWTH_METHODS if any(m in r for r in rows)]
    body = [
        [r["map"], f"{r['cells']:,}", f"{r['free']:,}"]
        + [_fmt(r[m][0]) if m in r else "–" for m in methods]
        for r in rows
    ]
    body.append(
        ["exponent k (time ∝ cells^k)", "", ""]
        + [f"{exponents[m]:.2f}" if m in exponents else "–" for m in methods]
    )
    headers = ["map", "cells", "free cells", *[f"{m} median ms" for m in methods]]
    words = [
        f"- {m}: median time grows as cells^{exponents[m]:.2f}, {growth_words(exponents[m])}."
        for m in methods
        if m in exponents
    ]
    caveat = (
        "- Query pairs lie at least a quarter of the map side apart, so the paths, and the "
        "area a search explores, grow with the map: these exponents are per query, against "
        "the map's cells."
    )
    return "\n".join([markdown_table(headers, body), "", *words, caveat])


def growth_plot(run: dict[str, Any], path: Path) -> bool:
    """Median time (bars: p10–p90) against cells on log-log axes; False with < 2 floors."""
    rows, exponents = growth_rows(run)
    if len(rows) < 2:
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5), layout="constrained")
    for method in GROWTH_METHODS:
        pts = [(r["cells"], *r[method]) for r in rows if method in r]
        if not pts:
            continue
        x, med, lo, hi = (np.array(v) for v in zip(*pts, strict=True))
        label = f"{method} (k = {exponents[method]:.2f})" if method in exponents else method
        style = "--" if method == REFERENCE else "-"
        ax.errorbar(x, med, yerr=[med - lo, hi - med], fmt="o" + style, capsize=3, label=label)
    if rows:
        x0 = rows[0]["cells"]
        firsts = [rows[0][m][0] for m in GROWTH_METHODS if m in rows[0]]
        if firsts:
            y0 = min(firsts)
            xs = np.array([x0, rows[-1]["cells"]])
            ax.plot(xs, y0 * xs / x0, ":", color="grey", label="∝ cells (k = 1)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks([r["cells"] for r in rows], [f"{r['map'].split('-')[-1]}²" for r in rows])
    ax.minorticks_off()
    ax.set_xlabel("cells in the map (indoor floors 128² … 2048²)")
    ax.set_ylabel("time per query, ms (median; bars p10–p90)")
    ax.set_title(f"Grid search time against map size\n{run['machine']['cpu']}", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return True


def report(run: dict[str, Any]) -> str:
    """The whole text report: machine, command, targets, GridSearch, fixed cost, maps."""
    m = run["machine"]
    load = run.get("load_average") or {}
    head = [
        "## Grid search benchmark",
        "",
        f"- machine: {m['cpu']}, {m['cores']} cores, {m['memory_gb']} GB, {m['platform']}",
        f"- load average (1, 5, 15 min) at start {load.get('start')}, at end {load.get('end')}",
        f"- python {m['python']}; " + ", ".join(f"{k} {v}" for k, v in m["packages"].items() if v),
        f"- command: `{run['command']}`",
        f"- iapf at {m['git']}",
        f"- timing: {run['timing']}",
        "",
        "Method notes:",
        *[f"- {x['name']}: {x['note']}" for x in run["methods"]],
        *[f"- {n}" for n in run["notes"]],
        "",
        "### Targets (medians over each map's queries, ratios to pyastar2d in this run)",
        "",
        target_table(run),
        "",
        "pyastar2d charges 1 per diagonal step and cuts corners, so it solves an easier "
        "problem than the optimal no-corner-cutting paths iapf returns; its costs are "
        "re-scored with sqrt(2) diagonals.",
        "",
        "### GridSearch: build once, query many times",
        "",
        grid_search_table(run),
        "",
        "### Fixed cost: a query to a neighbour cell (median µs)",
        "",
        adjacent_table(run),
        "",
    ]
    maps = [map_table(run, mi) + "\n" for mi in run["maps"]]
    tail = []
    if len(growth_rows(run)[0]) >= 2:
        tail = ["### Growth (indoor floors)", "", growth_table(run)]
    return "\n".join(head + maps + tail)
