"""mkdocs hooks: the generated BENCHMARKS.md and its figures become pages of the site.

BENCHMARKS.md lives at the repository's root (``python bench/report.py`` writes it, and it
reads well on its own); its figures live in ``bench/results/``. The hooks add both to the
site as ``benchmarks.md`` and ``bench/results/*.png`` without copying them into ``docs/``,
and rewrite the page's links into ``docs/`` so that they resolve on the site too. The
numpydoc docstrings' Sphinx roles are shown as code.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parent.parent


def on_files(files: Files, config: Any) -> Files:
    """Add BENCHMARKS.md (as benchmarks.md) and the figures of bench/results."""
    site_dir = config["site_dir"]
    files.append(File.generated(config, "benchmarks.md", abs_src_path=str(ROOT / "BENCHMARKS.md")))
    for png in sorted((ROOT / "bench" / "results").glob("*.png")):
        files.append(File(f"bench/results/{png.name}", str(ROOT), site_dir, False))
    return files


ROLE = re.compile(r":(?:class|func|mod|meth|data|attr|exc|obj):<code>~?([^<]*)</code>")


def on_page_content(html: str, page: Any, config: Any, files: Files) -> str:
    """The docstrings' Sphinx roles (``:class:`~iapf.x.Y```) shown as code, not as text."""
    return ROLE.sub(lambda m: f"<code>{m.group(1)}</code>", html)


def on_page_markdown(markdown: str, page: Any, config: Any, files: Files) -> str:
    """On the benchmarks page, links into docs/ point at the site's pages."""
    if page.file.src_uri == "benchmarks.md":
        return markdown.replace("](docs/", "](")
    return markdown
