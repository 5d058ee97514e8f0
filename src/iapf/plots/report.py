"""What ``iapf bench summarize`` writes: the summary as CSV and JSON, two figures, and one
self-contained HTML report (figures embedded, no external files or scripts)."""

from __future__ import annotations

import base64
import csv
import html
import time
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

import pyarrow as pa

from ..experiments.summary import (
    EXCLUDED,
    HEADERS,
    PAIRED_HEADERS,
    GroupSummary,
    Paired,
    paired_rows,
    table_rows,
)
from ..io.files import atomic_write, json_safe, write_json, write_text

__all__ = ["write_report", "write_drive_report"]

_CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1100px; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em; }
table { border-collapse: collapse; font-size: 0.9em; margin: 0.6em 0; }
th, td { border-bottom: 1px solid #ddd; padding: 0.3em 0.7em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
th { background: #f3f3f3; } img { max-width: 100%; } .note { color: #555; font-size: 0.9em; }
"""


def _distinct(table: pa.Table, column: str) -> list[str]:
    if column not in table.column_names:
        return []
    return sorted({str(v) for v in table.column(column).to_pylist() if v is not None})


def _html_table(headers: Sequence[str], rows: Sequence[tuple[str, ...]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in headers)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _png(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}">'


def _status_rows(groups: Sequence[Any]) -> tuple[list[str], list[tuple[str, ...]]]:
    names = sorted({s for g in groups for s in g.statuses}, key=lambda s: (s in EXCLUDED, s))
    rows = [(g.label, *(str(g.statuses.get(s, 0)) for s in names)) for g in groups]
    return ["method", *names], rows


def _facts(table: pa.Table, source: str) -> list[tuple[str, str]]:
    hosts = (
        Counter(str(h) for h in table.column("host").to_pylist())
        if ("host" in table.column_names)
        else Counter()
    )
    return [
        ("records", source),
        ("episodes", str(table.num_rows)),
        ("suites", ", ".join(_distinct(table, "suite"))),
        ("iapf versions", ", ".join(_distinct(table, "version"))),
        ("git revisions", ", ".join(_distinct(table, "git_revision"))),
        ("hosts", ", ".join(f"{h} ({n})" for h, n in sorted(hosts.items()))),
        ("written", time.strftime("%Y-%m-%d %H:%M:%S %Z")),
    ]


def _html(
    table: pa.Table,
    groups: list[GroupSummary],
    figures: dict[str, Path],
    source: str,
    pairs: list[Paired],
) -> str:
    facts = _facts(table, source)
    status_head, status_rows = _status_rows(groups)
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<title>iapf experiment report</title>",
        f"<style>{_CSS}</style></head><body>",
        "<h1>iapf experiment report</h1>",
        _html_table(["", ""], [(k, v) for k, v in facts]),
        "<h2>Summary</h2>",
        _html_table(HEADERS, table_rows(groups)),
        "<p class='note'>Rates are over the valid episodes (statuses "
        + ", ".join(EXCLUDED)
        + " excluded); brackets are 95% intervals: Wilson's score interval for rates, "
        "Student's t interval of the mean for the length ratio (to the shortest "
        "collision-free path), smoothness (sum of absolute heading changes), jitter "
        "(sign changes of the heading change) over the reached episodes, and for the "
        "planning time over the valid ones.</p>",
        *(
            [
                "<h2>Paired with the baseline</h2>",
                "<p class='note'>The episodes both ran (same suite, scenario and seed, valid for "
                "both): where both reached the goal, where only one did, and McNemar's exact "
                "test of the difference (two-sided).</p>",
                _html_table(PAIRED_HEADERS, paired_rows(pairs)),
            ]
            if pairs
            else []
        ),
        "<h2>Outcomes</h2>",
        _html_table(status_head, status_rows),
        "<h2>Success and collision rates</h2>",
        _png(figures["rates"]),
        "<h2>Distributions</h2>",
        _png(figures["distributions"]),
        "</body></html>",
    ]
    return "\n".join(parts)


def write_report(
    table: pa.Table,
    groups: list[GroupSummary],
    out: str | Path,
    source: str,
    pairs: list[Paired] | None = None,
) -> dict[str, Path]:
    """Write ``summary.csv``, ``summary.json``, ``rates.png``, ``distributions.png`` and
    ``report.html`` into ``out``; returns their paths by name."""
    from .experiments import distributions_figure, rates_figure
    from .style import save_figure

    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    paths["rates"] = save_figure(rates_figure(groups), folder / "rates.png")
    paths["distributions"] = save_figure(
        distributions_figure(table, groups), folder / "distributions.png"
    )

    def body(fh: IO[str]) -> None:
        w = csv.writer(fh)
        w.writerow(
            [
                "label",
                "method",
                "params",
                "suite",
                "episodes",
                "valid",
                *(
                    f"{m}{s}"
                    for m in (
                        "success",
                        "collision",
                        "length_ratio",
                        "smoothness",
                        "jitter",
                        "time_ms",
                    )
                    for s in ("", "_low", "_high")
                ),
            ]
        )
        for g in groups:
            ests = (g.success, g.collision, g.length_ratio, g.smoothness, g.jitter, g.time_ms)
            w.writerow(
                [
                    g.label,
                    g.method,
                    g.params,
                    g.suite or "",
                    g.episodes,
                    g.valid,
                    *(repr(v) for e in ests for v in (e.value, e.low, e.high)),
                ]
            )

    paths["csv"] = atomic_write(folder / "summary.csv", body)
    summary: dict[str, Any] = {
        "groups": [g.as_dict() for g in groups],
        "paired": [p.as_dict() for p in pairs or []],
    }
    paths["json"] = write_json(folder / "summary.json", json_safe(summary))
    page = _html(table, groups, paths, source, pairs or [])
    paths["html"] = write_text(folder / "report.html", page)
    return paths


def _drive_html(
    table: pa.Table,
    groups: Sequence[Any],
    figures: dict[str, Path],
    source: str,
    pairs: list[Paired],
    gallery_notes: Sequence[str],
) -> str:
    from ..experiments.drive_summary import DRIVE_HEADERS, FAILED_OTHERWISE, drive_table_rows

    status_head, status_rows = _status_rows(groups)
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<title>iapf online experiment report</title>",
        f"<style>{_CSS}</style></head><body>",
        "<h1>iapf online experiment report</h1>",
        _html_table(["", ""], _facts(table, source)),
        "<h2>Summary</h2>",
        _html_table(DRIVE_HEADERS, drive_table_rows(list(groups))),
        "<p class='note'>Rates over the valid episodes (all but error), with Wilson's 95% "
        "interval; collisions split into static and moving (people); timeout counts, as "
        "BARN does, every failure that is not a collision ("
        + ", ".join(FAILED_OTHERWISE)
        + "). Score: BARN's, success x t_opt / clip(t, 2 t_opt, 8 t_opt), the mean over the "
        "valid episodes with Student's t 95% interval (BARN worlds only). Time to goal over "
        "the reached episodes. Step: the robot's compute time per control step, the mean "
        "of the episodes' means and the median of their 99th percentiles (ms).</p>",
        *(
            [
                "<h2>Paired with the baseline</h2>",
                "<p class='note'>The episodes both ran (same suite, scenario and seed): where "
                "both reached the goal, where only one did, and McNemar's exact test.</p>",
                _html_table(PAIRED_HEADERS, paired_rows(pairs)),
            ]
            if pairs
            else []
        ),
        "<h2>Outcomes</h2>",
        _html_table(status_head, status_rows),
        "<h2>Success, collisions, timeouts and score</h2>",
        _png(figures["rates"]),
        "<h2>Time to goal</h2>",
        _png(figures["time_to_goal"]),
    ]
    if "density" in figures:
        parts += ["<h2>Success against crowd density</h2>", _png(figures["density"])]
    galleries = [k for k in figures if k.startswith("gallery")]
    if galleries or gallery_notes:
        parts.append("<h2>The worst episodes: first frame and last frame</h2>")
        parts.append(
            "<p class='note'>Each episode replayed (a drive is a pure function of its "
            "episode): the true obstacles dark, the robot's map blue where it believes an "
            "obstacle and grey where it has seen nothing, the laser's hits red, the plan "
            "dashed, the current target green, people orange.</p>"
        )
        parts += [f"<p class='note'>{html.escape(n)}</p>" for n in gallery_notes]
        parts += [_png(figures[k]) for k in galleries]
    parts.append("</body></html>")
    return "\n".join(parts)


def write_drive_report(
    table: pa.Table,
    groups: Sequence[Any],
    out: str | Path,
    source: str,
    pairs: list[Paired] | None = None,
    gallery: Sequence[tuple[str, list[tuple[str, Any, Any]]]] = (),
    gallery_notes: Sequence[str] = (),
) -> dict[str, Path]:
    """Write an online experiment's ``summary.csv``, ``summary.json``, ``rates.png``,
    ``time_to_goal.png``, ``density.png`` (when the records hold several crowd sizes),
    ``gallery_<controller>.png`` (``gallery``: per group, its replayed episodes) and
    ``report.html`` into ``out``; returns their paths by name."""
    from .drives import (
        density_figure,
        drive_rates_figure,
        gallery_figure,
        time_to_goal_figure,
    )
    from .style import save_figure

    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    paths["rates"] = save_figure(drive_rates_figure(list(groups)), folder / "rates.png")
    paths["time_to_goal"] = save_figure(
        time_to_goal_figure(table, groups), folder / "time_to_goal.png"
    )
    people = {v for v in table.column("people").to_pylist() if v is not None}
    if len(people) > 1:
        paths["density"] = save_figure(density_figure(table, groups), folder / "density.png")
    for name, items in gallery:
        if items:
            paths[f"gallery_{name}"] = save_figure(
                gallery_figure(items), folder / f"gallery_{name}.png"
            )
    estimates = (
        "success",
        "collision",
        "collision_static",
        "collision_moving",
        "timeout",
        "score",
        "time_s",
        "step_ms",
    )

    def body(fh: IO[str]) -> None:
        w = csv.writer(fh)
        w.writerow(
            [
                "label",
                "method",
                "params",
                "suite",
                "episodes",
                "valid",
                *(f"{m}{s}" for m in estimates for s in ("", "_low", "_high")),
                "median_time_s",
                "step_ms_p99",
            ]
        )
        for g in groups:
            w.writerow(
                [
                    g.label,
                    g.method,
                    g.params,
                    g.suite or "",
                    g.episodes,
                    g.valid,
                    *(
                        repr(v)
                        for e in (getattr(g, m) for m in estimates)
                        for v in (e.value, e.low, e.high)
                    ),
                    repr(g.median_time_s),
                    repr(g.step_ms_p99),
                ]
            )

    paths["csv"] = atomic_write(folder / "summary.csv", body)
    summary: dict[str, Any] = {
        "groups": [g.as_dict() for g in groups],
        "paired": [p.as_dict() for p in pairs or []],
    }
    paths["json"] = write_json(folder / "summary.json", json_safe(summary))
    page = _drive_html(table, groups, paths, source, pairs or [], gallery_notes)
    paths["html"] = write_text(folder / "report.html", page)
    return paths
