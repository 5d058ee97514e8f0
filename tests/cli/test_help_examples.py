"""Every ``examples:`` block of ``iapf ... --help`` runs as written.

The test walks the argument parser (every command and subcommand), takes each example
line of its epilog and runs it with :func:`iapf.cli.main` in a fresh folder. The files an
example reads are made first from the project's own small data (tests/data, the built-in
scenarios); only paths are put in place of the names shown (and the address of a local
Dask scheduler in place of the one shown; a BARN folder of one world in place of BARN's 300),
never an option or a value. An example exits 0, unless its line ends in ``# exit N``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import shlex
import shutil
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from iapf.cli import main
from iapf.cli.parser import build_parser

DATA = Path(__file__).resolve().parents[1] / "data"
OUTPUTS = ("--out", "--plot", "--animate", "--bag")

# a 10 x 8 m room with a table and a cabinet: "my_room.toml" of the examples, and exported as
# the ROS map "floor.yaml"
ROOM = (
    'name = "my room"\n'
    "[world]\n"
    "size = [10.0, 8.0]\n"
    "rectangles = [[4.0, 3.5, 5.5, 5.0]]\n"
    "polygons = [[[7.0, 1.0], [8.5, 1.0], [7.5, 2.5]]]\n"
    "[task]\n"
    "start = [1.5, 2.0]\n"
    "goal = [8.0, 6.5]\n"
    "[robot]\n"
    "radius = 0.25\n"
)


def _copy(*names: str) -> Callable[[Path, str], None]:
    def make(folder: Path, name: str) -> None:
        for src in names:
            shutil.copy(DATA / src, folder / Path(src).name)
        if Path(names[0]).name != name:
            (folder / Path(names[0]).name).rename(folder / name)

    return make


def _room(folder: Path, name: str) -> None:
    (folder / name).write_text(ROOM)


def _floor(folder: Path, name: str) -> None:
    _room(folder, "_room.toml")
    _made(folder, ["export", "--scenario", "_room.toml", "--out", name])
    (folder / "_room.toml").unlink()


def _results(folder: Path, name: str) -> None:
    args = ["bench", "run", "builtin:gnron,u-trap", "--workers", "0", "--progress", "off"]
    _made(folder, [*args, "--out", name])


MAKERS: dict[str, Callable[[Path, str], None]] = {
    "my_room.toml": _room,
    "floor.yaml": _floor,
    "arena2.map": _copy("movingai/arena2.map"),
    "arena2.map.scen": _copy("movingai/arena2.map.scen", "movingai/arena2.map"),
    "8room_000.map": _copy("movingai/8room_000.map"),
    "8room_000.map.scen": _copy("movingai/8room_000.sample.scen", "movingai/8room_000.map"),
    "world.yaml": _copy("barn/world_4.yaml", "barn/world_4.pgm"),
    "results": _results,
}


def _barn(folder: Path) -> str:
    """A BARN folder of one of the worlds in tests/data/barn (the rows of its CSVs)."""
    out = folder / "barn"
    out.mkdir()
    worlds = ("world_4",)
    for name in ("barn.csv", "pairs.csv"):
        lines = (DATA / "barn" / name).read_text().splitlines(keepends=True)
        (out / name).write_text("".join([lines[0], *(ln for ln in lines if ln.startswith(worlds))]))
    for w in worlds:
        number = w.split("_")[1]
        for src in (f"{w}.yaml", f"{w}.pgm", f"cylinders_{number}.csv", f"ref_path_{number}.csv"):
            shutil.copy(DATA / "barn" / src, out / src)
    return str(out)


PATHS: dict[str, Callable[[Path], str]] = {"../data/barn": _barn}
# examples that fail for a reason another change is fixing: each must fail until then
# (strict), so that the mark goes when the fix comes
KNOWN: dict[str, str] = {}


def _run(folder: Path, args: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    os.chdir(folder)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(args)
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else 2
    finally:
        os.chdir(cwd)
    return code, out.getvalue(), err.getvalue()


def _made(folder: Path, args: list[str]) -> None:
    """Run a command that makes an example's input; it must succeed."""
    code, _, err = _run(folder, args)
    assert code == 0, f"making an input: iapf {' '.join(args)}: exit {code}\n{err}"


def _parsers(
    parser: argparse.ArgumentParser, prog: tuple[str, ...] = ("iapf",)
) -> Iterator[tuple[tuple[str, ...], argparse.ArgumentParser]]:
    yield prog, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _parsers(sub, (*prog, name))


def _examples(parser: argparse.ArgumentParser) -> list[str]:
    text = parser.epilog or ""
    if "examples:" not in text:
        return []
    block = text.split("examples:", 1)[1]
    return [ln.strip() for ln in block.splitlines() if ln.strip().startswith("iapf")]


@pytest.fixture
def scheduler(request: pytest.FixtureRequest) -> Callable[[], str]:
    """The address of a local Dask scheduler, started by the first example that names one."""
    return lambda: str(request.getfixturevalue("dask_scheduler"))


PARSERS = list(_parsers(build_parser()))
EXAMPLES = sorted({e for _, p in PARSERS for e in _examples(p)})


def test_every_command_shows_examples():
    missing = [" ".join(prog) for prog, p in PARSERS if not _examples(p)]
    assert missing == []
    assert len(PARSERS) == 14 and len(EXAMPLES) >= 30
    assert {" ".join(prog) for prog, _ in PARSERS} >= {"iapf bench run", "iapf drive"}


@pytest.mark.parametrize(
    "example",
    [
        pytest.param(e, marks=pytest.mark.xfail(reason=KNOWN[e], strict=True)) if e in KNOWN else e
        for e in EXAMPLES
    ],
)
def test_the_example_runs_as_written(example, tmp_path, scheduler):
    line, _, comment = example.partition("#")
    expected = int(comment.split()[-1]) if comment.strip().startswith("exit") else 0
    tokens = shlex.split(line)
    assert tokens[0] == "iapf"
    args, stdout = tokens[1:], None
    if ">" in args:
        args, stdout = args[: args.index(">")], args[args.index(">") + 1]
    if ".mp4" in line and not shutil.which("ffmpeg"):
        pytest.skip("an .mp4 needs ffmpeg, which this machine has not")
    for i, tok in enumerate(args):
        name = Path(tok).parts[0] if tok else tok
        if name in MAKERS and (i == 0 or args[i - 1] not in OUTPUTS):
            MAKERS[name](tmp_path, name)
        for shown, make in PATHS.items():
            if shown in args[i]:
                args[i] = args[i].replace(shown, make(tmp_path))
        if tok.startswith("tcp://"):
            args[i] = scheduler()
    code, out, err = _run(tmp_path, args)
    assert code == expected, f"{example}: exit {code}\n{err[-2000:]}"
    if stdout:
        (tmp_path / stdout).write_text(out)
