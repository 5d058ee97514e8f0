"""One command, one outcome: a repeated option is refused (or, for --grid, adds up), and
the outputs of one command are all written or none, an error naming the file."""

from __future__ import annotations

import os
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from iapf.cli import main
from iapf.cli.parser import build_parser

SRC = str(Path(__file__).resolve().parents[2] / "src")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["bench", "run", "builtin:wall", "--seeds", "0-1", "--seeds", "5"],
            "argument --seeds: given twice ('0-1', then '5'): give it once (a list takes "
            "commas: 0-1,5)",
        ),
        (
            ["bench", "run", "builtin:wall", "--methods", "iapf", "--methods", "apf"],
            "argument --methods: given twice ('iapf', then 'apf'): give it once (a list takes "
            "commas: iapf,apf)",
        ),
        (
            ["drive", "--scenario", "u-trap", "--controller", "iapf", "--controller", "apf"],
            "argument --controller: given twice ('iapf', then 'apf'): give it once\n",
        ),
        (
            ["plan", "--scenario", "u-trap", "--out", "a.json", "--out", "b.json"],
            "argument --out: given twice ('a.json', then 'b.json'): give it once\n",
        ),
    ],
)
def test_an_option_given_twice_is_refused(capsys, argv, message):
    with pytest.raises(SystemExit) as stop:
        main(argv)
    err = capsys.readouterr().err
    assert stop.value.code == 2 and message in err and err.count("\n") == 1, err


def test_grid_options_add_up_and_a_key_given_twice_is_refused(capsys, tmp_path):
    args = build_parser().parse_args(
        ["bench", "run", "builtin:wall", "--grid", "eta=4", "--grid", "rho0=1,2", "builtin:gnron"]
    )
    assert args.grid == ["eta=4", "rho0=1,2", "builtin:gnron"]
    assert not hasattr(args, "_given_once")
    code = main(["bench", "run", "builtin:wall", "--grid", "eta=4", "--grid", "eta=8",
                 "--out", str(tmp_path / "r")])  # fmt: skip
    assert code == 2 and "iapf: error: --grid: eta is given twice" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def _limited(argv: list[str], cwd: Path, limit: int) -> subprocess.CompletedProcess[str]:
    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run(
        [sys.executable, "-m", "iapf.cli", *argv],
        cwd=cwd,
        env=env,
        preexec_fn=cap,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_plan_writes_all_its_outputs_or_none(tmp_path):
    # the JSON fits under the file-size limit, the figure does not
    done = _limited(
        ["plan", "--scenario", "u-trap", "--out", "p.json", "--plot", "big.png"], tmp_path, 20_000
    )
    assert (done.returncode, done.stderr) == (2, "iapf: error: big.png: File too large\n")
    assert sorted(os.listdir(tmp_path)) == []
    assert main(["plan", "--scenario", "u-trap", "--out", str(tmp_path / "p.json")]) in (0, 1)
    assert sorted(os.listdir(tmp_path)) == ["p.json"]


def test_drive_writes_all_its_outputs_or_none_and_names_the_bag(tmp_path):
    pytest.importorskip("rosbags")
    argv = ["drive", "--scenario", "corridor-people", "--set", "drive.time_limit=3", "--out",
            "t.csv", "--bag", "b.mcap"]  # fmt: skip
    # first without the limit, elsewhere: a kernel numba compiles on first use (one that
    # iapf compile does not fill) is cached in a file bigger than the limit
    warm = tmp_path / "warm"
    warm.mkdir()
    assert _limited(argv, warm, 2**40).returncode == 1  # a timeout: the outputs written
    shutil.rmtree(warm)
    done = _limited(argv, tmp_path, 30_000)
    assert (done.returncode, done.stderr) == (2, "iapf: error: b.mcap: File too large\n")
    assert sorted(os.listdir(tmp_path)) == []


@pytest.mark.parametrize(
    ("argv", "out", "shown"),
    [
        (["plan", "--scenario", "u-trap", "--out"], "a_file/p.csv", "{out}"),
        (["plan", "--scenario", "u-trap", "--out"], "a_file/deeper/p.csv", "{out}"),
        (["bench", "run", "builtin:gnron", "--workers", "0", "--out"], "a_file/r", "--out {out}"),
        (["generate", "--seeds", "0-1", "--out"], "a_file/floors", "--out {out}"),
    ],
)
def test_an_output_under_a_file_is_refused_naming_the_file(capsys, tmp_path, argv, out, shown):
    (tmp_path / "a_file").write_text("keep")
    code = main([*argv, str(tmp_path / out)])
    err = capsys.readouterr().err
    assert code == 2
    named = shown.format(out=tmp_path / out)
    assert err == f"iapf: error: {named}: {tmp_path / 'a_file'} is not a folder\n"
    assert os.listdir(tmp_path) == ["a_file"] and (tmp_path / "a_file").read_text() == "keep"
