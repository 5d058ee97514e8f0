"""The tutorials' commands really run: every ``$`` line of the ``console`` blocks and every
``python`` block of each page marked ``<!-- runnable`` is run (a block with a
``title="FILE"`` is written to FILE first), in order, in one empty
folder per page (the repository's ``tests/`` linked into it, for the small data the
tutorials use), and must exit as the page says: 0, or the ``(exit N)`` line right after it.

``iapf`` commands run in this process (``iapf.cli.commands.main``), so the suite does not
pay a new interpreter and numba's imports per command. The Dask tutorial's scheduler address
is replaced by that of a ``LocalCluster`` of the tests (the page shows how to start one by
hand).
"""

from __future__ import annotations

import json
import re
import shlex
from pathlib import Path

import pytest

from iapf.cli.commands import main

ROOT = Path(__file__).resolve().parents[1]
TUTORIALS = ROOT / "docs" / "tutorials"
FENCE = re.compile(r"^```(\w+)([^\n]*)\n(.*?)^```", re.S | re.M)
SCHEDULER = "tcp://127.0.0.1:8786"


def runnable_pages() -> list[Path]:
    return sorted(p for p in TUTORIALS.glob("*.md") if "<!-- runnable" in p.read_text())


def steps(page: Path) -> list[tuple[str, str, int]]:
    """``(kind, text, expected exit)`` of every runnable step of ``page``, in order."""
    out: list[tuple[str, str, int]] = []
    for lang, attrs, body in FENCE.findall(page.read_text(encoding="utf-8")):
        if title := re.search(r'title="([^"]+)"', attrs):
            out.append(("file", f"{title.group(1)}\n{body}", 0))
        elif lang == "python":
            out.append(("python", body, 0))
        elif lang == "console":
            for line in body.splitlines():
                if line.startswith("$ "):
                    out.append(("shell", line[2:], 0))
                elif (m := re.fullmatch(r"\(exit (\d+)\)", line.strip())) and out:
                    kind, text, _ = out[-1]
                    out[-1] = (kind, text, int(m.group(1)))
    return out


def test_every_tutorial_page_is_runnable_and_has_steps():
    pages = runnable_pages()
    assert [p.name for p in pages] == ["dask.md", "driving.md", "ros-map.md"]
    for page in pages:
        assert len([s for s in steps(page) if s[0] == "shell"]) >= 3, page.name


def test_steps_reads_commands_and_their_exits(tmp_path):
    page = tmp_path / "p.md"
    page.write_text(
        "```console\n$ iapf a\n(exit 1)\n$ iapf b\noutput\n```\n```python\nx = 1\n```\n"
        '```toml title="f.toml"\na = 1\n```\n'
    )
    assert steps(page) == [
        ("shell", "iapf a", 1),
        ("shell", "iapf b", 0),
        ("python", "x = 1\n", 0),
        ("file", "f.toml\na = 1\n", 0),
    ]


def _run(kind: str, text: str, scheduler: str | None) -> int:
    if scheduler:
        text = text.replace(SCHEDULER, scheduler)
    if kind == "file":
        name, body = text.split("\n", 1)
        Path(name).write_text(body, encoding="utf-8")
        return 0
    if kind == "python":
        exec(compile(text, "<tutorial>", "exec"), {"__name__": "tutorial"})  # noqa: S102
        return 0
    argv = shlex.split(text)
    assert argv[0] == "iapf", f"a tutorial command must be an iapf command: {text}"
    return main(argv[1:])


@pytest.fixture
def folder(tmp_path, monkeypatch):
    (tmp_path / "tests").symlink_to(ROOT / "tests")
    monkeypatch.chdir(tmp_path)
    return tmp_path


# what each page says its commands write
WRITTEN = {
    "ros-map.md": ["indoor.yaml", "indoor.pgm", "indoor_map.png", "path.yaml", "plan.png",
                   "apf.json", "barn_path.csv"],
    "driving.md": ["hall.toml", "corridor.png", "run.csv"],
}  # fmt: skip


@pytest.mark.parametrize("name", ["ros-map.md", "driving.md"])
def test_tutorial_runs(name, folder, capsys):
    for kind, text, expected in steps(TUTORIALS / name):
        code = _run(kind, text, None)
        out = capsys.readouterr()
        assert code == expected, f"{text}\nexit {code}\n{out.out[-2000:]}\n{out.err[-2000:]}"
    for written in WRITTEN[name]:
        assert (folder / written).stat().st_size > 0, written
    if name == "ros-map.md":  # as the page says: the classic field is trapped on this map
        assert json.loads((folder / "apf.json").read_text())["status"] == "trapped"
        assert (folder / "barn_path.csv").read_text().startswith("x,y\n")


def test_dask_tutorial_runs(folder, capsys, dask_scheduler):
    for kind, text, expected in steps(TUTORIALS / "dask.md"):
        code = _run(kind, text, dask_scheduler)
        out = capsys.readouterr()
        assert code == expected, f"{text}\nexit {code}\n{out.out[-2000:]}\n{out.err[-2000:]}"
    for folder in ("rooms-results", "rooms-python", "barn-results"):
        assert len(Path(folder, "records.csv").read_text().splitlines()) > 1, folder
