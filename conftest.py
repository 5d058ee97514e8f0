"""Test collection: the compatibility alias modules are not collected for doctests.

An alias (``src/iapf/walk.py`` and the like, see docs/architecture.md) replaces itself in
``sys.modules`` by the module it names, whose doctests run under their own path.
"""

from pathlib import Path

ALIAS_MARK = '"""Kept for compatibility:'

collect_ignore = [
    str(path)
    for path in Path(__file__).parent.glob("src/iapf/**/*.py")
    if path.read_text(encoding="utf-8").startswith(ALIAS_MARK)
]
