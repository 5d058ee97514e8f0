"""The documentation site: its generated pages agree with the code, every page is in the
navigation, and (where mkdocs is installed, as ``make docs`` does) the site builds with
``mkdocs build --strict``."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import gen_reference  # noqa: E402


def _nav_pages(node: object) -> list[str]:
    if isinstance(node, str):
        return [node]
    if isinstance(node, list):
        return [p for item in node for p in _nav_pages(item)]
    if isinstance(node, dict):
        return [p for v in node.values() for p in _nav_pages(v)]
    return []


def test_generated_pages_match_the_code():
    for path, text in gen_reference.pages().items():
        assert path.read_text(encoding="utf-8") == text, (
            f"{path.relative_to(ROOT)} differs from the code: run python tools/gen_reference.py"
        )


def test_the_cli_page_has_every_command_and_subcommand():
    from iapf.cli.parser import build_parser

    page = gen_reference.CLI_PAGE.read_text(encoding="utf-8")
    words = [" ".join(w) for w, _ in gen_reference._walk(build_parser(), ("iapf",))]
    assert "iapf bench run" in words and "iapf drive" in words and len(words) == 14
    for w in words:
        assert f"`{w}`" in page


def test_the_parameter_tables_have_every_range():
    from iapf.field.config import RANGES
    from iapf.online.controllers.dwa import DWAParams
    from iapf.online.ranges import DRIVE_RANGES
    from iapf.online.robot import RobotModel

    tables = gen_reference.parameter_tables()
    for name in RANGES:
        assert f"`{name}`" in tables["offline"] or f"`robot.{name}`" in tables["offline"]
    assert "| robot | `robot.v_max` | 1 | (0, 10] m/s |" in tables["online"]
    assert "| drive | `--seed` | 0 | [0, 2^63) |" in tables["online"]
    assert "| `rho0` | apf, iapf | 1.5 | [0.001, 20] |" in tables["offline"]
    n = len(RobotModel.RANGES) + len(DWAParams.RANGES) + len(DRIVE_RANGES)
    assert len(tables["online"].splitlines()) > n


def test_fill_refuses_a_page_without_its_block():
    with pytest.raises(KeyError, match="no block 'offline'"):
        gen_reference.fill("no markers here", {"offline": "x"})


def test_every_page_is_in_the_navigation():
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))
    nav = set(_nav_pages(config["nav"]))
    pages = {p.relative_to(ROOT / "docs").as_posix() for p in (ROOT / "docs").rglob("*.md")}
    assert pages | {"benchmarks.md"} == nav  # benchmarks.md: BENCHMARKS.md, added by the hook


@pytest.mark.skipif(importlib.util.find_spec("mkdocs") is None, reason="mkdocs not installed")
@pytest.mark.skipif(
    os.environ.get("IAPF_SITE_BUILT") == "1",
    reason="make check built the site strictly beside the lint just before (its docs step)",
)
def test_the_site_builds_strictly(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert (tmp_path / "reference" / "cli" / "index.html").exists()


def test_benchmarks_md_is_generated_from_the_stored_results():
    sys.path.insert(0, str(ROOT / "bench"))
    import report

    assert (ROOT / "BENCHMARKS.md").read_text(encoding="utf-8") == report.report(), (
        "BENCHMARKS.md differs from bench/results: run python bench/report.py"
    )


def test_benchmarks_md_names_each_command_and_machine_and_every_figure_exists():
    sys.path.insert(0, str(ROOT / "bench"))
    import report

    text = (ROOT / "BENCHMARKS.md").read_text(encoding="utf-8")
    sections = text.split("\n## ")[1:]
    stored = [name for name, *_ in report.SECTIONS if (ROOT / "bench/results" / name).exists()]
    assert len(sections) == len(stored) >= 12
    for section in sections:
        assert "- command: `python bench/" in section, section[:80]
        assert "- machine: " in section, section[:80]
    assert "- machine: Intel(R) Xeon(R) Processor, 2 cores, 23.5 GB" in text
    for page in [ROOT / "BENCHMARKS.md", ROOT / "README.md"]:
        for target in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", page.read_text(encoding="utf-8")):
            assert (ROOT / target).is_file(), f"{page.name} shows a missing figure {target}"


def test_the_readme_is_short_and_every_link_resolves():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 200
    assert "make demo" in text and "make test" in text
    links = re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", text)
    assert len(links) > 20
    for target in links:
        assert (ROOT / target).exists(), f"README.md links to a missing {target}"
