"""The worst episodes of an online experiment, replayed so that a figure can show why.

A record holds the outcome, not the run; but a drive is a pure function of its episode
(the simulator and the laser's noise are seeded), so the episode rebuilt from the results
folder's manifest and driven again with everything recorded is the run that was
recorded. :func:`worst_rows` chooses, per controller and parameter set, the collisions
first, then the robots that got stuck or found no path, then the timeouts, then the
reached episodes with the lowest score (the longest time); :func:`replay_worst` drives
them again and says where a replay does not end as its record did (other code).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Collection, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa

from ..errors import IapfError
from .design import Design, Episode
from .runner import MANIFEST
from .summary import group_rows

__all__ = ["worst_rows", "replay_worst", "episodes_of"]

SEVERITY = {"collided": 0, "stuck": 1, "no_path": 1, "timeout": 2, "reached": 3}


def worst_rows(table: pa.Table, group: Any, count: int) -> list[dict[str, Any]]:
    """The ``count`` worst records of ``group`` (see the module docstring)."""
    rows = [r for r in group_rows(table, group).to_pylist() if r["status"] in SEVERITY]

    def badness(r: dict[str, Any]) -> tuple[float, ...]:
        score = r.get("score")
        score = score if isinstance(score, float) and math.isfinite(score) else 0.0
        return (SEVERITY[r["status"]], score, -float(r.get("time_s") or 0.0), r["episode"])

    rows.sort(key=badness)
    return rows[: max(count, 0)]


def episodes_of(
    results: str | Path, keys: Collection[tuple[Any, ...]] | None = None
) -> dict[tuple[Any, ...], Episode] | None:
    """The episodes of the design in ``results``'s manifest by key (None without one): all
    of them, or those of ``keys`` alone (the design streamed, never listed)."""
    p = Path(results)
    folder = p if p.is_dir() else p.parent
    path = folder / MANIFEST
    if not path.exists():
        return None
    try:
        design = Design.from_dict(json.loads(path.read_text(encoding="utf-8"))["design"])
        return {ep.key: ep for ep in design.iter_episodes() if keys is None or ep.key in keys}
    except (OSError, KeyError, TypeError, ValueError, json.JSONDecodeError):
        return None


def replay_worst(
    results: str | Path,
    table: pa.Table,
    groups: Sequence[Any],
    count: int,
    notify: Callable[[str], None] | None = None,
) -> tuple[list[tuple[str, list[tuple[str, Any, Any]]]], list[str]]:
    """Per group, its ``count`` worst episodes replayed as ``(caption, scenario, drive)``,
    and notes on what could not be replayed or replayed differently."""
    from .driving import replay

    if count <= 0:
        return [], []
    worst: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for g in groups:
        worst.setdefault((g.method, g.params), worst_rows(table, g, count))
    wanted = {_key(r) for rows in worst.values() for r in rows}
    episodes = episodes_of(results, wanted)
    if episodes is None:
        return [], [
            f"no gallery: {results} has no readable {MANIFEST} whose suites can be read from "
            "here (run the summary where the experiment ran)"
        ]
    out: list[tuple[str, list[tuple[str, Any, Any]]]] = []
    notes: list[str] = []
    seen: set[tuple[str, str]] = set()
    for g in groups:
        if (g.method, g.params) in seen:
            continue
        seen.add((g.method, g.params))
        items = []
        for r in worst[(g.method, g.params)]:
            ep = episodes.get(_key(r))
            if ep is None:
                notes.append(f"{r['scenario']} ({r['method']}): not in the manifest's design")
                continue
            if notify is not None:
                notify(f"replaying {r['scenario']} with {r['method']} (seed {r['seed']})")
            try:
                sc, res = replay(ep)
            except IapfError as exc:
                notes.append(f"{r['scenario']} ({r['method']}): cannot replay: {exc}")
                continue
            recorded = r.get("drive_time_s")  # the whole drive (BARN's clock starts later)
            recorded = r["time_s"] if recorded is None else recorded
            if res.status.value != r["status"] or abs(res.measures.time_s - recorded) > 1e-6:
                notes.append(
                    f"{r['scenario']} ({r['method']}): recorded {r['status']} at "
                    f"{recorded:.2f} s, replayed {res.status.value} at "
                    f"{res.measures.time_s:.2f} s (recorded by {r.get('git_revision')})"
                )
            caption = f"{r['scenario']} — {g.label.split(' [')[0]}, seed {r['seed']}"
            items.append((caption, sc, res))
        name = "_".join(filter(None, [g.method, _slug(g.params)]))
        out.append((name, items))
    return out, notes


def _key(r: dict[str, Any]) -> tuple[Any, ...]:
    return (r["suite"], r["scenario"], r["method"], r["params"] or "", r["seed"])


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() or c in ".-" else "_" for c in text)[:60]
