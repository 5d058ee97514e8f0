"""The offline commands shown in the README and the guides run as written.

Every ``iapf plan``, ``scen``, ``export``, ``show`` and ``field`` line of a ``sh`` or
``console`` block of README.md, docs/getting-started.md and docs/guide/*.md runs in a fresh
folder, with the inputs it names made from the project's own small data as for the help's
examples (``test_help_examples``). A line that shows a synopsis (``[--json]``), chains
commands, or reads a file the test cannot make from that data is left out (the list of what
runs is checked, so a new line is not left out silently). A line exits 0, unless its comment
or the line after it says ``(exit N)``.
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from .test_help_examples import MAKERS, OUTPUTS, _run

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", ROOT / "docs" / "getting-started.md"]
PAGES += sorted((ROOT / "docs" / "guide").glob("*.md"))
FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```", re.S | re.M)
COMMANDS = ("plan", "scen", "export", "show", "field")


def _lines() -> list[tuple[str, str]]:
    """``(page, line)`` of every ``iapf`` command line of the pages' shell blocks; an
    ``(exit N)`` line after a command goes into its comment, as in the tutorials."""
    out: list[tuple[str, str]] = []
    for page in PAGES:
        for lang, body in FENCE.findall(page.read_text(encoding="utf-8")):
            if lang not in ("sh", "console", "bash"):
                continue
            for line in body.splitlines():
                line = line.strip().removeprefix("$ ")
                if re.fullmatch(r"\(exit \d\)", line) and out:
                    out[-1] = (out[-1][0], f"{out[-1][1]}  # {line}")
                elif line.startswith("iapf "):
                    out.append((page.name, line))
    return out


def _runnable(line: str) -> bool:
    command, _, _ = line.partition("#")
    if any(c in command for c in "[;&\\|"):
        return False
    tokens = shlex.split(command)
    if len(tokens) < 2 or tokens[1] not in COMMANDS:
        return False
    inputs = [t for i, t in enumerate(tokens[2:], 2) if tokens[i - 1] not in OUTPUTS]
    files = [t for t in inputs if re.search(r"\.[a-z]\w*$", t) and not t.startswith("-")]
    return all(f in MAKERS for f in files)


EXAMPLES = [(page, line) for page, line in _lines() if _runnable(line)]


def test_the_offline_lines_of_the_guides_are_run():
    shown = {line.partition("#")[0].strip() for _, line in EXAMPLES}
    assert "iapf plan --map arena2.map --start 82.5,127.5 --goal 140.5,150.5" in shown
    assert len(EXAMPLES) >= 12


@pytest.mark.parametrize(("page", "line"), EXAMPLES, ids=[f"{p}: {ln}" for p, ln in EXAMPLES])
def test_the_guide_line_runs_as_written(page, line, tmp_path):
    command, _, comment = line.partition("#")
    m = re.search(r"\(exit (\d)\)", comment)
    expected = int(m.group(1)) if m else 0
    args = shlex.split(command)[1:]
    for i, tok in enumerate(args):
        if tok in MAKERS and args[i - 1] not in OUTPUTS:
            MAKERS[tok](tmp_path, tok)
    code, _, err = _run(tmp_path, args)
    assert code == expected, f"{page}: {line}: exit {code}\n{err[-2000:]}"
