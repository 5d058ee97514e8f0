"""``iapf bench run``, ``iapf bench summarize`` and ``iapf generate``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import IapfError, ParameterError
from ..io.files import file_in_the_way, json_text

if TYPE_CHECKING:
    import pyarrow as pa

EXIT_OK, EXIT_INTERRUPTED = 0, 130


def _progress_flag(args: argparse.Namespace) -> bool | None:
    return {"auto": None, "on": True, "off": False}[args.progress]


def bench_run(args: argparse.Namespace) -> int:
    from ..experiments import Design, Interrupted, make_executor, parse_grid, run_experiment
    from ..experiments.suites import parse_int_list

    # --grid takes several values, so suites written after it land in it: take them back
    suites = list(args.suites) + [g for g in args.grid if "=" not in g]
    args.grid = [g for g in args.grid if "=" in g]
    if args.robot is not None:  # --robot NAME: the grid key robot.preset, one value
        if not args.drive:
            raise ParameterError("--robot goes with --drive (planning takes --grid robot.radius)")
        if any(g.split("=", 1)[0].strip() == "robot.preset" for g in args.grid):
            raise ParameterError("--robot and --grid robot.preset name the robot twice")
        args.grid.append(f"robot.preset={args.robot}")
    methods = None  # the registries' defaults
    if args.methods:
        methods = tuple(m.strip() for m in args.methods.split(",") if m.strip())
    design = Design(
        suites=tuple(suites),
        methods=methods,  # type: ignore[arg-type]
        grid=parse_grid(args.grid, drive=args.drive),
        seeds=tuple(parse_int_list(args.seeds, "--seeds")),
        perturb=args.perturb,
        limit=args.limit,
        drive=args.drive,
    )
    executor = make_executor(args.workers, args.scheduler, args.chunk)

    def notify(msg: str) -> None:
        from .problem import one_line

        print(f"iapf: {one_line(msg)}", file=sys.stderr)

    try:
        report = run_experiment(
            design,
            args.out,
            executor,
            notify=notify,
            progress=_progress_flag(args),
            retry_errors=args.retry_errors,
        )
    except Interrupted as stop:
        r = stop.report
        print(
            f"iapf: interrupted: {r.already + r.recorded} of {r.total} episodes are recorded in "
            f"{r.folder}; run the same command to resume",
            file=sys.stderr,
        )
        return stop.status
    finally:
        executor.close()
    from .output import emit

    if args.json:
        emit(json_text(report.as_dict()))
    else:
        statuses = ", ".join(f"{n} {s}" for s, n in sorted(report.statuses.items()))
        resumed = f" ({report.already} were recorded before)" if report.already else ""
        where = {
            "in-process": "in this process",
            "local processes": f"on {report.workers} local worker process"
            + ("es" if report.workers > 1 else ""),
            "dask": f"on {report.workers} Dask worker threads",
        }[report.executor]
        rate = (
            f" in {report.seconds:.1f} s, {report.episodes_per_second:.1f} episodes/s {where}"
            if report.recorded
            else ""
        )
        emit(
            f"recorded {report.recorded} of {report.total} episodes{resumed}{rate}"
            + (f": {statuses}" if statuses else "")
        )
        emit(f"records: {Path(args.out) / 'records.csv'} and {Path(args.out) / 'records.parquet'}")
        if args.drive and report.already + report.recorded:
            from ..experiments import load_records

            _emit_barn(load_records(args.out, notes=[]))
        emit(f"summary: iapf bench summarize {args.out}")
    return EXIT_OK


def bench_summarize(args: argparse.Namespace) -> int:
    from ..experiments import load_records
    from ..experiments.summary import format_paired, format_table, paired, summarize
    from ..plots.report import write_report
    from .problem import one_line

    if args.out and (file := file_in_the_way(args.out)) is not None:  # before the reading
        what = "exists and is not a folder" if file == Path(args.out) else f"{file} is not a folder"
        raise ParameterError(f"--out {args.out}: {what}")
    notes: list[str] = []
    table = load_records(args.results, notes=notes)
    for note in notes:
        print(f"iapf: note: {one_line(note)}", file=sys.stderr)
    from ..experiments.drive_summary import is_drive_records

    if is_drive_records(table):
        return _summarize_drives(args, table)
    try:
        groups = summarize(table, by_suite=args.by_suite)
    except IapfError as exc:  # not records, or none: name what was read
        raise IapfError(f"{args.results}: {exc}") from None
    pairs = paired(table, groups, args.baseline)
    src = Path(args.results)
    out = Path(args.out) if args.out else (src if src.is_dir() else src.parent) / "summary"
    paths = {} if args.no_report else write_report(table, groups, out, str(src), pairs)
    from .output import emit

    if args.json:
        emit(
            json_text(
                {
                    "records": table.num_rows,
                    "groups": [g.as_dict() for g in groups],
                    "paired": [p.as_dict() for p in pairs],
                    "files": {k: str(v) for k, v in paths.items()},
                }
            )
        )
    else:
        emit(f"{table.num_rows} records of {args.results}; 95% intervals in brackets")
        emit(format_table(groups))
        if pairs:
            emit(
                "\nthe same problems and seeds, each method against the baseline "
                "(McNemar's exact test of the success difference):"
            )
            emit(format_paired(pairs))
        if paths:
            emit(f"report: {paths['html']} (figures and tables: {out})")
    return EXIT_OK


def _emit_barn(table: pa.Table) -> None:
    """BARN's evaluation of the BARN records (iapf.experiments.barn), when there are any."""
    from ..experiments.barn import barn_evaluation, format_barn_evaluation
    from .output import emit

    rows = barn_evaluation(table)
    if rows:
        emit(
            "\nBARN's evaluation (report_test.py): each measure averaged over a world's runs, "
            "then over the worlds; the challenge's 50 worlds 0, 6, ..., 294 and all present"
        )
        emit(format_barn_evaluation(rows))


def _summarize_drives(args: argparse.Namespace, table: pa.Table) -> int:
    """``iapf bench summarize`` of online records: rates, score, figures, the gallery."""
    from ..experiments.barn import barn_evaluation
    from ..experiments.drive_summary import format_drive_table, summarize_drives
    from ..experiments.gallery import replay_worst
    from ..experiments.summary import format_paired, paired
    from ..plots.report import write_drive_report
    from .problem import one_line

    groups = summarize_drives(table, by_suite=args.by_suite)
    pairs = paired(table, groups, args.baseline)
    src = Path(args.results)
    out = Path(args.out) if args.out else (src if src.is_dir() else src.parent) / "summary"
    paths: dict[str, Path] = {}
    notes: list[str] = []
    if not args.no_report:
        if args.gallery < 0:
            raise ParameterError(f"--gallery must be >= 0, got {args.gallery}")
        gallery, notes = replay_worst(src, table, groups, args.gallery)
        paths = write_drive_report(table, groups, out, str(src), pairs, gallery, notes)
    from .output import emit

    if args.json:
        emit(
            json_text(
                {
                    "records": table.num_rows,
                    "groups": [g.as_dict() for g in groups],
                    "paired": [p.as_dict() for p in pairs],
                    "barn": [e.as_dict() for e in barn_evaluation(table)],
                    "files": {k: str(v) for k, v in paths.items()},
                    "notes": notes,
                }
            )
        )
        return EXIT_OK
    emit(f"{table.num_rows} online records of {args.results}; 95% intervals in brackets")
    emit(format_drive_table(groups))
    _emit_barn(table)
    if pairs:
        emit(
            "\nthe same problems and seeds, each controller against the baseline "
            "(McNemar's exact test of the success difference):"
        )
        emit(format_paired(pairs))
    for note in notes:
        print(f"iapf: note: {one_line(note)}", file=sys.stderr)
    if paths:
        emit(f"report: {paths['html']} (figures and tables: {out})")
    return EXIT_OK


def generate(args: argparse.Namespace) -> int:
    from ..experiments.floors import write_floors
    from ..experiments.suites import parse_int_list, parse_size
    from .output import emit
    from .problem import progress_bar

    if args.resolution is not None and args.format != "ros":
        raise ParameterError("--resolution applies to --format ros (a TOML floor is exact)")
    from ..experiments.design import check_count

    seeds = parse_int_list(args.seeds, "--seeds")
    check_count(len(seeds) * args.pairs, "--seeds times --pairs", "scenarios")
    files = write_floors(
        args.out,
        progress_bar(seeds, len(seeds), "floors"),
        pairs=args.pairs,
        robot_radius=args.robot_radius,
        size=parse_size(args.size, "--size"),
        furniture=args.furniture,
        layout=args.format,
        resolution=0.05 if args.resolution is None else args.resolution,
        force=args.force,
        names=seeds,
    )
    if args.json:
        emit(
            json_text({"folder": args.out, "floors": len(seeds), "files": [str(f) for f in files]})
        )
    else:
        emit(
            f"wrote {len(seeds)} floors x {args.pairs} pairs to {args.out} ({len(files)} files); "
            f"run them with: iapf bench run {args.out}"
        )
    return EXIT_OK
