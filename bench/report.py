"""Write BENCHMARKS.md from the results the benchmark scripts stored in bench/results/*.json.

Each section is one script's last run: the command, the machine it ran on (CPU, cores,
memory, Python and package versions, the git revision), and its tables and figures, all read
from the JSON that the script wrote; nothing is measured here. What the figures mean and how
they were investigated is in docs/notes/ (linked from each section).

``python bench/report.py`` rewrites BENCHMARKS.md; ``--check`` only compares and exits 1 when
the file differs from what the stored results give (``make docs`` runs the check).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from grid_report import (  # noqa: E402
    adjacent_table,
    grid_search_table,
    growth_rows,
    growth_table,
    map_table,
    markdown_table,
    target_table,
)

ROOT = HERE.parent
RESULTS = HERE / "results"
OUT = ROOT / "BENCHMARKS.md"
Run = dict[str, Any]

# Scripts whose stored JSON predates their recording the command: the command as make bench runs it.
DEFAULT_COMMANDS = {
    "experiments.json": "python bench/experiments.py",
    "online.json": "python bench/online.py",
    "grid_allocator.json": "python bench/grid_allocator.py",
    "grid_allocator_mallopt.json": "python bench/grid_allocator.py --mallopt",
    "navigation.json": "python bench/navigation.py",
}


def fmt(value: object, digits: int = 3) -> str:
    """A number as a table shows it: ``digits`` significant figures, none for integers.

    Examples
    --------
    >>> fmt(3.14159), fmt(1234.5), fmt(7), fmt(None), fmt(float("inf"))
    ('3.14', '1,234', '7', '–', '–')
    """
    if value is None or isinstance(value, str):
        return "–" if value is None else value
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return f"{value:,}"
    v = float(value)  # type: ignore[arg-type]
    if not math.isfinite(v):
        return "–"
    if abs(v) >= 10 ** (digits - 1):
        return f"{v:,.0f}"
    return f"{v:.{digits}g}"


def load_text(load: object) -> str:
    """A load average triple as two decimals each.

    Examples
    --------
    >>> load_text([3.49072265625, 2.5864, 2.312]), load_text(None)
    ('3.49, 2.59, 2.31', 'not recorded')
    """
    if not isinstance(load, list | tuple):
        return "not recorded"
    return ", ".join(f"{x:.2f}" for x in load)


def machine_lines(run: Run, name: str) -> list[str]:
    """The command and the machine of one stored run, as a list of bullets."""
    command = run.get("command") or DEFAULT_COMMANDS.get(name, f"(not recorded in {name})")
    if command.startswith("python ") and not command.startswith("python bench/"):
        command = "python bench/" + command.removeprefix("python ")
    lines = [f"- command: `{command}`; results: `bench/results/{name}`"]
    m = run.get("machine")
    if m:
        packages = ", ".join(f"{k} {v}" for k, v in m.get("packages", {}).items() if v)
        lines.append(
            f"- machine: {m['cpu']}, {m['cores']} cores, {m['memory_gb']} GB, {m['platform']}; "
            f"Python {m['python']}; {packages}; iapf at {m['git']}"
        )
    else:
        lines.append("- machine: not recorded in this file (the script predates recording it)")
    return lines


def _figure(title: str, png: str) -> list[str]:
    if (RESULTS / png).exists():
        return [f"![{title}](bench/results/{png})", ""]
    return []


def experiments_section(run: Run) -> list[str]:
    rows = [
        [
            r["config"],
            fmt(r["episodes_per_second"], 4),
            f"{r['median_seconds']:.2f} ({', '.join(f'{s:.2f}' for s in r['seconds'])})",
            f"{r['one_episode_seconds']:.2f} s",
            fmt(r["same_records"]),
        ]
        for r in run["results"]
    ]
    return [
        f"Suite `{run['suite']}`, methods {', '.join(run['methods'])}, median of "
        f"{run['repeats']} runs; 2 workers against 1: {run['speedup_2_vs_1_workers']:.2f}×; "
        f"Dask against local processes: {run['dask_overhead_vs_local']:+.1%} time.",
        "",
        markdown_table(
            ["configuration", "episodes/s", "seconds (runs)", "a one-episode run", "same records"],
            rows,
        ),
    ]


def fields_section(run: Run) -> list[str]:
    whole = [
        [k, v["status"], v["steps"], fmt(v["rasterise_ms"]), fmt(v["run_field_ms"]),
         fmt(v["run_with_raster_ms"]), fmt(v["plan_ms"])]
        for k, v in run["whole_runs"].items()
    ]  # fmt: skip
    peer = run["against_pyastar2d"]
    vs = [
        [r["scenario"], r["cells"], fmt(r["ms"]["pyastar2d"]), fmt(r["ms"]["default"]),
         fmt(r["ms"]["octile"]), fmt(r["ms"]["jps"]), fmt(r["ms"]["new world"]),
         fmt(r["ratio"]["default"]), fmt(r["ratio"]["octile"]), fmt(r["ratio"]["jps"]),
         fmt(r["ratio"]["new world"]), fmt(r["cpu_ratio"]["default"])]
        for r in peer["rows"]
    ]  # fmt: skip
    med, med_cpu = peer["median_ratio"], peer["median_cpu_ratio"]
    floors = [r for r in peer["rows"] if r["scenario"] != "indoor"]
    floor_med = sorted(r["ratio"]["default"] for r in floors)[len(floors) // 2] if floors else None
    stage_names = list(peer["rows"][0]["stages_cpu_ms"])
    stages = [
        [r["scenario"], fmt(r["cpu_ms"]["pyastar2d"]), fmt(r["cpu_ms"]["default"]),
         *[fmt(r["stages_cpu_ms"][n]) for n in stage_names]]
        for r in peer["rows"]
    ]  # fmt: skip
    load = peer.get("load_average") or {}
    obstacles = [[r["rectangles"], fmt(r["us_per_eval"])] for r in run["per_step_vs_obstacles"]]
    cells = [[f"{r['side']}²", fmt(r["us_per_eval"])] for r in run["per_step_vs_cells"]]
    cold = run["cold_start"]
    return [
        f"Force evaluations on the indoor map: **{run['indoor_evals_per_second']:,.0f} per second**"
        " (one core).",
        "",
        "Whole IAPF run on the indoor map (medians, ms):",
        "",
        markdown_table(
            ["targets", "status", "steps", "raster", "run", "run + raster", "plan()"], whole
        ),
        "",
        "A whole `iapf.plan` beside one pyastar2d query on its planning grid, taking turns in "
        "one process (medians of wall time, ms; ratios to the query; *new world*: the default "
        "plan on a new copy of its world each time, its grids rasterised again; *× cpu*: the "
        "ratio of this thread's CPU time, which the other work on the machine does not "
        f"inflate). Load average {load_text(load.get('start'))} at the start, "
        f"{load_text(load.get('end'))} at the end:",
        "",
        markdown_table(
            [
                "scenario",
                "cells",
                "pyastar2d",
                "default",
                "octile",
                "jps",
                "new world",
                "× default",
                "× octile",
                "× jps",
                "× new world",
                "× cpu",
            ],
            vs,
        ),  # fmt: skip
        "",
        f"Median ratio: default (Euclidean A*) {med['default']:.2f}×, octile A* "
        f"{med['octile']:.2f}×, JPS {med['jps']:.2f}×, default on a new world "
        f"{med['new world']:.2f}×; in CPU time, default {med_cpu['default']:.2f}×. On the "
        f"random floors alone, default: median {fmt(floor_med)}×.",
        "",
        "Where a default plan's time goes (CPU time, ms; *rasterise*: its two grids, paid on a "
        "new world only; *shortest*: the octile A* of the shortest-length measure on the "
        "radius grid, then its string-pulling; *targets*: the Euclidean A* on the margin "
        "grid, then the turning points thinned and centred; *walk*: the field's steps; "
        "*rest*: the plan's checks and results, and what timing the stages apart misses):",
        "",
        markdown_table(["scenario", "pyastar2d", "plan", *stage_names], stages),
        "",
        "Per-step cost against the obstacles (100 × 100 m floor) and against the map's size "
        "(grid floors, 0.05 m cells):",
        "",
        markdown_table(["rectangles", "µs per force"], obstacles),
        "",
        markdown_table(["cells", "µs per force"], cells),
        "",
        *_figure("per-step cost", "per_step.png"),
        f"Cold start: `iapf demo` {cold['first_s']:.1f} s with an empty numba cache, "
        f"{cold['second_s']:.1f} s the second time.",
    ]


def first_run_section(run: Run) -> list[str]:
    def cell(r: Run | None) -> str:
        if r is None:
            return "–"
        cpu = r.get("cpu_seconds")
        return f"{r['seconds']:.1f} s" + ("" if cpu is None else f" ({cpu:.1f} s CPU)")

    rows = []
    for name, r in run["results"].items():
        if "cold" not in r:
            continue
        after = r.get("after_compile")
        added = "–" if after is None else fmt(after.get("new_cache_files"))
        rows.append(
            [name, cell(r["cold"]), fmt(r["cold"]["notice"]), cell(r["warm"]), cell(after), added]
        )  # fmt: skip
    out = [
        markdown_table(
            [
                "command",
                "cold (empty cache)",
                "notice",
                "warm",
                "after `iapf compile`",
                "cache files it added",
            ],
            rows,
        ),  # fmt: skip
        "",
    ]
    compile_s = run["results"].get("iapf compile", {}).get("seconds")
    if compile_s is not None:
        out.append(f"`iapf compile` itself took {fmt(compile_s)} s.")
    start = run.get("load_start")
    load = f"load average {load_text(run.get('load'))}"
    if start is not None:
        end = load_text(run.get("load"))
        load = f"load average at the start {load_text(start)}, at the end {end}"
    out.append(f"Wall clock (and the CPU seconds of the process); {load}.")
    return out


def grid_search_section(run: Run) -> list[str]:
    load = run.get("load_average") or {}
    out = [
        f"- load average (1, 5, 15 min) at the start {load_text(load.get('start'))}, at the end "
        f"{load_text(load.get('end'))}; wall time {run['wall_s']:.0f} s",
        f"- timing: {run['timing']}",
        "",
        "Methods:",
        "",
        *[f"- {x['name']}: {x['note']}" for x in run["methods"]],
        *[f"- {n}" for n in run["notes"]],
        "",
        "### Targets (medians over each map's queries, ratios to pyastar2d in this run)",
        "",
        target_table(run),
        "",
        "### GridSearch: build once, query many times",
        "",
        grid_search_table(run),
        "",
        "### Fixed cost: a query to a neighbour cell (median µs)",
        "",
        adjacent_table(run),
        "",
        "### Per map (every method)",
        "",
    ]
    for mi in run["maps"]:
        out += [map_table(run, mi), ""]
    if len(growth_rows(run)[0]) >= 2:
        out += ["### Growth (indoor floors)", "", growth_table(run), ""]
        out += _figure("growth with the map's size", "growth.png")
    else:
        out += [
            "Growth with the map's size is not part of this run: `python bench/grid_search.py "
            "--sizes 128 512 1024 2048` adds the indoor floors of those sizes, a growth table "
            "and its figure."
        ]
    return out


def jps_maps_section(run: Run) -> list[str]:
    from jps_maps import fixed_cost_table, summary_table

    load = run.get("load_average") or {}
    return [
        f"- load average (1, 5, 15 min) at the start {load_text(load.get('start'))}, at the end "
        f"{load_text(load.get('end'))}; wall time {run['wall_s']:.0f} s",
        f"- timing: {run['timing']}",
        *[f"- {x['name']}: {x['note']}" for x in run["methods"]],
        *[f"- {n}" for n in run["notes"]],
        "",
        "### Median query, and the ratio to pyastar2d in this run",
        "",
        summary_table(run),
        "",
        "### A query to a neighbour cell (median µs), the jump table, the answers",
        "",
        fixed_cost_table(run),
        "",
        "`table built at call`: the `iapf.jps` call on the map (counting its warm-up and "
        "timed queries) that built the map's jump table and used it first; "
        "`same cells as scans`: queries whose cells equal those of the search without a "
        f"table; sha256 of all `iapf.jps` costs: `{run['costs_sha256'][:16]}`; every "
        f"iapf cost optimal: {fmt(run['all_optimal'])}.",
    ]


def allocator_section(run: Run) -> list[str]:
    rows = []
    for phase in run["phases"]:
        for search in ("old", "old, arrays kept", "now", "pyastar2d"):
            r = phase[search]
            rows.append(
                [phase["state"], search, fmt(r["query_ms"]), f"{r['adjacent_ms']:.3f}",
                 fmt(r["faults_per_query"]), f"{r['sys_ms_per_query']:.2f}",
                 f"{r['huge_pages_per_query']:.1f}"]
            )  # fmt: skip
    notes = [
        f"- {p['state']}: old / old with arrays kept = {p['old_over_kept']:.2f}; an 8 MiB "
        f"np.zeros is {'a fresh mmap' if p['calloc_8MiB_is_mmap'] else 'taken from the heap'}"
        for p in run["phases"]
    ]
    head = ["state", "search", "query ms", "adjacent ms", "faults/query", "sys ms/query",
            "huge pages/query"]  # fmt: skip
    return [markdown_table(head, rows), "", *notes]


def navigation_section(run: Run) -> list[str]:
    out = []
    for key, title in (("barn", "BARN"), ("crowds", "Crowded floors")):
        r = run.get(key)
        if not r:
            continue
        lw = r.get("load_while") or {}
        out += [
            f"### {title}",
            "",
            f"```\n{r['command']}\n```",
            "",
            f"{r['run']['recorded']} episodes in {r['wall_s']:.1f} s wall, {r['cpu_s']:.1f} s of "
            f"CPU (the command and its workers), {r['run']['workers']} workers; load average "
            f"while it ran {lw.get('mean', float('nan')):.1f} (at most "
            f"{lw.get('max', float('nan')):.1f}). {r.get('note', '')}".rstrip(),
            "",
            f"```\n{r['table'].rstrip()}\n```",
            "",
        ]
        for fkey in r["summary"]["files"]:
            out += _figure(f"{title}: {fkey}", f"{key}_{fkey}.png")
    return out


def crowd_avoid_section(run: Run) -> list[str]:
    rows = [
        [
            r["controller"],
            r["robot"],
            r["safety"],
            str(r["cases"]),
            f"{r['success']:.2f}",
            f"{r['collision']:.2f}",
            f"{r['timeout']:.2f}",
            fmt(r["time_to_goal_s"]),
        ]
        for r in run["rows"]
    ]
    c = run["step_cpu"]
    load = run.get("load") or [None, None]
    return [
        f"CrowdNav's circle crossing, {run['people']} people who ignore the robot (`loop`), "
        "the oracle's tracks; robot (0, -4) to (0, 4), radius 0.3 m, 1 m/s, 25 s. Load "
        f"average at the start {load_text(load[0])}, at the end {load_text(load[1])}.",
        "",
        markdown_table(
            ["controller", "robot", "safety layer", "cases", "success", "collision",
             "timeout", "time to goal (s)"],
            rows,
        ),
        "",
        f"One `iapf` control step among {c['people']:.0f} people (CPU time over "
        f"{c['steps']:.0f} steps): the controller {fmt(c['controller_mean_ms'])} ms mean, "
        f"{fmt(c['controller_p99_ms'])} ms p99; the safety layer {fmt(c['safety_mean_ms'])} ms "
        f"mean, {fmt(c['safety_p99_ms'])} ms p99; both {fmt(c['both_p99_ms'])} ms p99.",
    ]  # fmt: skip


def online_section(run: Run) -> list[str]:
    c, rt = run["control_step"], run["real_time"]
    rows = [
        [r["scenario"], r["controller"], r["status"], f"{r['time_s']:.1f}",
         f"{r['clearance_static_m']:.2f} / {fmt(r['clearance_moving_m'], 2)}", r["replans"],
         f"{r['step_ms_p99']:.2f}", f"{r['step_cpu_ms_p99']:.2f}"]
        for r in run["table"]
    ]  # fmt: skip
    w, u = c["wall_ms"], c["cpu_ms"]
    return [
        f"Load average {load_text(run.get('load_average'))}. One `iapf` control step, "
        f"{c['beams']} beams, {c['steps']} steps of `{c['scenario']}` "
        f"({c['steps_with_replan']} with a replan, apart):",
        "",
        markdown_table(
            ["clock", "median ms", "mean ms", "p99 ms", "max ms"],
            [
                ["wall", fmt(w["median"]), fmt(w["mean"]), fmt(w["p99"]), fmt(w["max"])],
                ["CPU", fmt(u["median"]), fmt(u["mean"]), fmt(u["p99"]), fmt(u["max"])],
            ],
        ),  # fmt: skip
        "",
        f"`{rt['scenario']}` with {rt['people']} people: {rt['simulated_s']} s simulated in "
        f"{rt['wall_s']:.2f} s wall = {rt['times_real_time']:.0f}× real time "
        f"({rt['times_real_time_cpu']:.0f}× by CPU time; {rt['status']}).",
        "",
        "The four controllers on the four online scenarios (unicycle, seed 0):",
        "",
        markdown_table(
            [
                "scenario",
                "controller",
                "status",
                "time s",
                "clearance static / moving m",
                "replans",
                "step p99 ms",
                "step CPU p99 ms",
            ],
            rows,
        ),  # fmt: skip
    ]


def step_parts_section(run: Run) -> list[str]:
    before = run.get("before")
    head = ["part", "median µs", "mean µs"]
    if before:
        head += ["before: median µs", "mean µs"]
    rows = []
    for k, r in run["parts"].items():
        row = [k, fmt(r["median_us"]), fmt(r["mean_us"])]
        if before:
            b = before["parts"].get(k, {})
            row += [fmt(b.get("median_us")), fmt(b.get("mean_us"))]
        rows.append(row)
    s = run["step_us"]
    out = [
        f"Load average {load_text(run.get('load_average'))}. `{run['controller']}` on "
        f"`{run['scenario']}`, {run['steps']} steps, CPU time by part (`time.thread_time`); "
        f"the whole step timed without the per-part clocks: median {fmt(s['median'])} µs, "
        f"mean {fmt(s['mean'])} µs ({run['times_real_time_cpu']:.0f}× real time at 20 Hz; "
        f"the same poses as `drive`: {run['same_poses_as_drive']}).",
    ]
    if before:
        b = before["step_us"]
        out.append(
            f"Before (`{before.get('commit')}`, load average "
            f"{load_text(before.get('load_average'))}): median {fmt(b['median'])} µs, mean "
            f"{fmt(b['mean'])} µs."
        )
    return [*out, "", markdown_table(head, rows)]


def laser_section(run: Run) -> list[str]:
    las = run["laser"]
    rows = []
    for r in run["table"]:
        i = r.get("irsim") or {}
        rows.append(
            [r["world"], r["people"], r.get("parts", "–"), fmt(r["build_ms"]),
             fmt(r["old_ns_per_beam"]), fmt(r.get("cells_ns_per_beam")),
             fmt(r["new_ns_per_beam"]), fmt(r.get("kernel_ns_per_beam")),
             fmt(r.get("call_ns_per_beam")), f"{r['speedup']:.1f}×",
             "yes" if r["bit_identical"] and r["bit_identical_with_noise"] else "NO",
             fmt(i.get("irsim_ns_per_beam")), f"{i['ratio']:.0f}×" if i else "–",
             f"{i['beams_differing']} / {i['beams_compared']} "
             f"({fmt(i['max_abs_difference_m'], 2)} m)" if i else "–"]
        )  # fmt: skip
    irsim = run.get("irsim") or "not installed"
    return [
        f"Load average {load_text(run.get('load_average'))}. {las['beams']} beams over "
        f"{math.degrees(las['fov_rad']):.0f}°, {las['range_max_m']:g} m; CPU ns a beam of whole "
        "scans (best round): the bucket walk, the cell walk that came after it and the fan "
        "that casts the world part by part now, called from Python as `scan_ranges`; the "
        "fan's compiled loop alone (no Python, no dispatch); and `sense` as the simulator "
        "calls it, which ir-sim "
        f"{irsim} is timed against (its lidar2d, same worlds and poses, one process). All "
        "three casters and `sense` give the same ranges bit for bit. ir-sim draws a person "
        "as a polygon: with people, beams that meet one differ by up to a centimetre, and a "
        "beam that grazes one may miss it there.",
        "",
        markdown_table(
            [
                "world",
                "people",
                "parts",
                "index ms",
                "bucket walk ns",
                "cell walk ns",
                "fan ns",
                "fan kernel ns",
                "sense() ns",
                "fan / cell walk",
                "bit for bit",
                "ir-sim ns",
                "ir-sim / sense()",
                "beams differing (max)",
            ],
            rows,
        ),  # fmt: skip
    ]


def smoothness_section(run: Run) -> list[str]:
    rows = [
        [s["suite"], s["problems"], s["iapf_reached"],
         f"{s['iapf_turn']:.2f} / {s['iapf_jitter']:.1f}",
         f"{s['astar_turn']:.2f} / {s['astar_jitter']:.1f}", s["both_reached"],
         "–" if s["iapf_turn_both"] is None
         else f"{s['iapf_turn_both']:.2f} / {s['apf_turn_both']:.2f}",
         "–" if s["iapf_jitter_both"] is None
         else f"{s['iapf_jitter_both']:.1f} / {s['apf_jitter_both']:.1f}"]
        for s in run["summary"]
    ]  # fmt: skip
    steps = [
        [s["suite"], s["reached_at_all"], f"{s['turn_0.3']:.2f}", f"{s['turn_0.1']:.2f}",
         f"{s['turn_0.05']:.2f}", f"{s['turn_0.05_at_0.3']:.2f}"]
        for s in run["steps"]
    ]  # fmt: skip
    return [
        f"{len(run['problems'])} problems in {run['seconds']:.1f} s; turning is the sum of "
        "absolute heading changes (rad), jitter the sign changes of the heading change; "
        '"A*" is the A* path IAPF follows; IAPF / APF over the problems both reach.',
        "",
        markdown_table(
            [
                "suite",
                "problems",
                "IAPF reached",
                "IAPF turning / jitter",
                "A* turning / jitter",
                "both reached",
                "IAPF / APF turning",
                "IAPF / APF jitter",
            ],
            rows,
        ),  # fmt: skip
        "",
        "Against the step (problems reached at every step; turning in rad):",
        "",
        markdown_table(
            ["suite", "reached at all", "0.3 m", "0.1 m", "0.05 m", "0.05 m measured at 0.3 m"],
            steps,
        ),
    ]


def crowdnav_section(run: Run) -> list[str]:
    def f(v: Any) -> str:
        return "–" if v is None else f"{v:.2f}"

    published = [
        [f"{p['setting']}, circle, holonomic (CrowdNav's table)", p["method"], "500",
         f(p["success"]), f(p["collision"]), "–", f(p["time_s"]), "–", "–", "–"]
        for p in run["published"]
    ]  # fmt: skip
    rows = [
        [r["setting"], r["label"], r["n"], f(r["success"]), f(r["collision"]), f(r["timeout"]),
         f(r["time_s"]), f(r["discomfort"]), f(r["min_separation_m"]), f(r["length_m"])]
        for r in run["rows"]
    ]  # fmt: skip
    return [
        f"CrowdNav's crossing protocols (`crowdnav:circle`, `crowdnav:square`), "
        f"{run['people']} people, CrowdNav's test cases from seed 1000 "
        f"({run['cases']} per setting; {run['main_cases']} for circle, invisible, holonomic), "
        f'beside the figures Chen et al. publish for its 500 test cases ("Crowd-Robot '
        f'Interaction", ICRA 2019, the table of quantitative results). Our robot senses the '
        f"people with its laser; CrowdNav's is handed their positions and velocities. "
        f"{run['run']['recorded']} episodes in {run['wall_s']:.0f} s wall. People: "
        f"{run.get('people_kind', 'not recorded')}. Timeout counts every failure that is "
        f"not a collision (timeout, stuck, no path); discomfort is the share of steps with a "
        f"person within 0.2 m, pooled.",
        "",
        markdown_table(
            [
                "setting",
                "controller",
                "n",
                "success",
                "collision",
                "timeout",
                "time to goal s",
                "discomfort",
                "min separation m",
                "path m",
            ],
            published + rows,
        ),  # fmt: skip
    ]


def nav2_maps_section(run: Run) -> list[str]:
    rows = []
    for m in run["maps"]:
        ratios = sorted(
            r["iapf_length"] / r["astar_length"] for r in m["rows"] if r["iapf"] == "reached"
        )
        median = (
            ratios[len(ratios) // 2]
            if len(ratios) % 2
            else sum(ratios[len(ratios) // 2 - 1 : len(ratios) // 2 + 1]) / 2
        )
        rows.append(
            [m["map"], m["pairs"], m["astar_reached"], m["iapf_reached_where_astar_did"],
             m["iapf_collisions"], f"{median:.3f} ({ratios[-1]:.3f})"]
        )  # fmt: skip
    return [
        f"Nav2's maps in `tests/data/nav2` (read as map_server reads them, unknown cells "
        f"occupied), {run['maps'][0]['pairs']} seeded start/goal pairs each (seed {run['seed']}) "
        f"among free cells at least {run['radius'] + 0.05:g} m from every obstacle and 1 m "
        f"apart, a robot of radius {run['radius']:g} m, default parameters; every IAPF path "
        "checked for collision by the script's own `collides` (distances from points a quarter "
        f"cell apart to every occupied cell's square). {run['seconds']:.1f} s.",
        "",
        markdown_table(
            [
                "map",
                "pairs",
                "A* reached",
                "IAPF reached too",
                "IAPF collisions",
                "IAPF / A* length, median (max)",
            ],
            rows,
        ),  # fmt: skip
    ]


def _cpu(run: Run, what: str) -> str:
    cpu = run.get(f"{what}_cpu_seconds")
    return "" if cpu is None else f" ({cpu:.1f} s of CPU)"


def scale_section(run: Run) -> list[str]:
    lines = [
        f"`{run['run_command']}` ({run['executor']}): {run['episodes']:,} episodes in "
        f"{run['run_seconds']:.0f} s, {run['episodes_per_second']:.0f} episodes/s; the "
        f"driver's peak RSS {run['driver_peak_rss_mb']:.0f} MB; resuming the finished folder "
        f"{run['resume_seconds']:.1f} s{_cpu(run, 'resume')}; `iapf bench summarize` "
        f"{run['summarize_seconds']:.1f} s{_cpu(run, 'summarize')} at "
        f"{run['summarize_peak_rss_mb']:.0f} MB. Load average "
        f"{run['load_before'][0]:.1f} before, {run['load_after'][0]:.1f} after.",
        "",
        markdown_table(
            ["seconds", "records", "driver RSS MB"],
            [
                [f"{s['seconds']:.0f}", f"{s['records']:,}", f"{s['rss_mb']:.0f}"]
                for s in run["samples"][:: max(1, len(run["samples"]) // 8)]
            ],
        ),
        "",
    ]
    if "figure" in run:
        lines += _figure("the driver's memory against the records written", run["figure"])
    return lines


def scale_replicated_section(run: Run) -> list[str]:
    return [
        f"A folder of {run['records']:,} records of `{run['run_command']}` (each record's "
        f"measures those of a real record of `{run['measures_from']}`, in turn; see "
        "`bench/scale.py --replicate`):",
        "",
        markdown_table(
            ["records", "resume s", "resume peak RSS MB", "summarize s", "summarize peak RSS MB"],
            [
                [
                    f"{run['records']:,}",
                    f"{run['resume_seconds']:.1f}",
                    f"{run['resume_peak_rss_mb']:.0f}",
                    f"{run['summarize_seconds']:.1f}",
                    f"{run['summarize_peak_rss_mb']:.0f}",
                ]
            ],
        ),
    ]


def _spans(numbers: list[int]) -> str:
    """``[0, 1, 2, 5]`` as ``0-2, 5``."""
    out: list[str] = []
    for n in numbers:
        if out and out[-1].split("-")[-1] == str(n - 1):
            out[-1] = out[-1].split("-")[0] + f"-{n}"
        else:
            out.append(str(n))
    return ", ".join(out)


def dynabarn_section(run: Run) -> list[str]:
    pub = run.get("published") or {}
    out = []
    if pub:
        out += [
            f"Published (ROS 2 / Gazebo port, {pub['source']}): success Nav2 DWB "
            f"{pub['nav2_dwb']}, Nav2 MPPI {pub['nav2_mppi']}.",
            "",
        ]
    for r in run["runs"]:
        lw = r.get("load_while") or {}
        unpassed = r.get("unpassed", [])
        early = [u for u in unpassed if math.isfinite(u["start_hit_s"])]
        if r.get("merged"):
            runs = "; ".join(
                f"`{', '.join(m['methods'])}`: {m['episodes']} of {m['of']} episodes in "
                f"{m['wall_s']:.0f} s wall ({m['episode_s']:.0f} s of episodes summed, "
                f"{len(m['workers'])} worker{'s' if len(m['workers']) > 1 else ''})"
                for m in r["merged"]
            )
            timing = (
                "The records of separate runs of the same worlds and seeds, merged "
                f"(`bench/dynabarn.py --merge`): {runs}."
            )
        else:
            timing = (
                f"{r['run']['recorded']} episodes in {r['wall_s']:.1f} s wall, "
                f"{r['cpu_s']:.1f} s of CPU (the command and its workers), "
                f"{r['run']['workers']} workers; load average while it ran "
                f"{lw.get('mean', float('nan')):.1f} (at most {lw.get('max', float('nan')):.1f})."
            )
            if r.get("kept"):
                timing += (
                    " The records folder held other episodes of the design already (an "
                    "earlier run, added to with `--keep`): the times cover this command's "
                    "episodes only, the table all."
                )
        out += [
            f"### The cylinders {r['delay']:g} s ahead of the robot",
            "",
            f"```\n{r['command']}\n```",
            "",
            timing,
            "",
            f"```\n{r['table'].rstrip()}\n```",
            "",
        ]
        out += [
            "Worlds that no controller passed"
            + (
                " (of those that drove them: a merged run's runs stopped short)"
                if r.get("merged")
                else ""
            )  # fmt: skip
            + f": {len(unpassed)} of {len(r.get('worlds', {}))} ("
            + ", ".join(u["world"].rpartition("-")[2] for u in unpassed)
            + "). Of them, a cylinder touches a robot standing at the start (within 100 s) in "
            + (
                ", ".join(
                    f"{u['world'].rpartition('-')[2]} at {fmt(u['start_hit_s'])} s" for u in early
                )  # fmt: skip
                or "none"
            )
            + ".",
            "",
        ]
        both = r.get("common")
        if both and r.get("merged"):
            out += [
                f"On the {both['episodes']} episodes (world and seed) that every controller "
                "drove (worlds "
                + _spans(both["worlds"])
                + "): "
                + ", ".join(
                    f"{m} {k}/{both['episodes']} ({k / max(both['episodes'], 1):.3f})"
                    for m, k in both["success"].items()
                )
                + ".",
                "",
            ]
        parts = r.get("subsets") or {}
        if parts:
            methods = sorted({m for by in parts.values() for m in by})
            rows = [
                [part, *(f"{by[m][0]}/{by[m][1]} ({by[m][0] / by[m][1]:.3f})" if m in by
                         else "" for m in methods)]
                for part, by in sorted(parts.items(), key=lambda kv: kv[0] == "all")
            ]  # fmt: skip
            out += [
                "Success by worlds (the passage gate was shaped on worlds 20-39):",
                "",
                markdown_table(["worlds", *methods], rows),
                "",
            ]
        for fkey in r["summary"]["files"]:
            out += _figure(f"DynaBARN, {r['delay']:g} s: {fkey}", f"{r['figures']}_{fkey}.png")
    return out


def tracking_section(run: Run) -> list[str]:
    update = [
        [str(r["people"]), fmt(r["median_us"]), fmt(r["p99_us"]), fmt(r["mean_tracked"])]
        for r in run["update"]
    ]
    quality = [
        [r["scenario"], r["perception"], r["status"], fmt(r["position_error_m"]),
         fmt(r["velocity_error_mps"]), fmt(r["recall"]), fmt(r["false_per_step"])]
        for r in run["quality"]
    ]  # fmt: skip
    return [
        markdown_table(["people in view", "median µs", "p99 µs", "reported"], update),
        "",
        markdown_table(
            [
                "scenario",
                "perception",
                "status",
                "position error m",
                "velocity error m/s",
                "recall",
                "false tracks / step",
            ],
            quality,
        ),  # fmt: skip
    ]


SECTIONS: Sequence[tuple[str, str, Callable[[Run], list[str]], str]] = (
    ("experiments.json", "Experiments: episodes per second", experiments_section,
     "docs/notes/speed-targets.md"),
    ("fields.json", "Potential field", fields_section, "docs/notes/speed-targets.md"),
    ("first_run.json", "The first command", first_run_section, "docs/notes/speed-targets.md"),
    ("grid_search.json", "Grid search, as users call it", grid_search_section,
     "docs/notes/grid-search.md"),
    ("jps_maps.json", "Jump Point Search on MovingAI's city and room maps", jps_maps_section,
     "docs/notes/grid-search.md"),
    ("grid_allocator.json", "Grid search and the allocator (glibc's defaults)",
     allocator_section, "docs/notes/grid-search.md"),
    ("grid_allocator_mallopt.json", "Grid search and the allocator (fresh mmaps)",
     allocator_section, "docs/notes/grid-search.md"),
    ("smoothness.json", "Smoothness", smoothness_section, "docs/notes/results.md"),
    ("online.json", "Online driving", online_section, "docs/notes/navigation.md"),
    ("step_parts.json", "One control step by part", step_parts_section,
     "docs/guide/online.md"),
    ("step_parts_apf.json", "One control step by part: apf", step_parts_section,
     "docs/guide/online.md"),
    ("step_parts_dwa.json", "One control step by part: dwa", step_parts_section,
     "docs/guide/online.md"),
    ("step_parts_rpp.json", "One control step by part: rpp", step_parts_section,
     "docs/guide/online.md"),
    ("laser.json", "The laser", laser_section, "docs/guide/online.md"),
    ("navigation.json", "Online navigation: BARN and crowded floors", navigation_section,
     "docs/notes/navigation.md"),
    ("nav2_maps.json", "Planning on Nav2's maps", nav2_maps_section, "docs/guide/maps.md"),
    ("crowd_avoid.json", "Getting out of the way: circle crossing", crowd_avoid_section,
     "docs/guide/online.md"),
    ("scale.json", "Experiments at scale: the driver's memory", scale_section,
     "docs/guide/experiments.md"),
    ("scale_dask.json", "Experiments at scale: on a Dask cluster", scale_section,
     "docs/guide/experiments.md"),
    ("scale_replicated.json", "Experiments at scale: resume and summary at a million records",
     scale_replicated_section, "docs/guide/experiments.md"),
    ("dynabarn.json", "DynaBARN: moving cylinders", dynabarn_section, "docs/guide/online.md"),
    ("crowdnav.json", "CrowdNav's crossing protocols", crowdnav_section,
     "docs/guide/experiments.md"),
    ("tracking.json", "The laser people tracker", tracking_section, "docs/guide/online.md"),
)  # fmt: skip


def report(results: Path = RESULTS) -> str:
    """BENCHMARKS.md as the stored results in ``results`` give it."""
    out = [
        "# Benchmarks",
        "",
        "<!-- Generated by bench/report.py from bench/results/*.json: do not edit. -->",
        "",
        "Every table below is read from the JSON that a benchmark script wrote to "
        "`bench/results/` on its last run (`make bench` runs them all; `python bench/report.py` "
        "writes this file again). Each section names its command and the machine it ran on; "
        "figures of one run compare with each other, not with another run's, since the "
        "machine was shared and its speed drifted. What the figures mean, and the "
        "investigations behind them, are in the notes linked from each section.",
        "",
    ]
    for name, title, section, note in SECTIONS:
        path = results / name
        if not path.exists():
            continue
        run = json.loads(path.read_text(encoding="utf-8"))
        out += [f"## {title}", "", *machine_lines(run, name)]
        out += [f"- notes: [{Path(note).stem}]({note})", "", *section(run), ""]
    return "\n".join(out).rstrip() + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare only; exit 1 on a drift")
    args = ap.parse_args(argv)
    text = report()
    old = OUT.read_text(encoding="utf-8") if OUT.exists() else None
    if args.check:
        if old != text:
            print("BENCHMARKS.md differs from bench/results: run python bench/report.py")
            return 1
        return 0
    if old != text:
        OUT.write_text(text, encoding="utf-8")
        print("wrote BENCHMARKS.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
