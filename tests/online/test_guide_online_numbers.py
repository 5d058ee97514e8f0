"""The numbers the online guide shows are the numbers the tool gives.

docs/guide/online.md opens with a drive and its outcome in a comment; the drive runs here
and must give what the page says (its time to one decimal, as shown), so a change of the
controllers that changes the outcome changes the page with it.
"""

from __future__ import annotations

import re
from pathlib import Path

import iapf

PAGE = Path(__file__).resolve().parents[2] / "docs" / "guide" / "online.md"


def test_the_first_drive_of_the_guide_gives_the_time_it_shows():
    text = PAGE.read_text(encoding="utf-8")
    assert 'res = iapf.drive("indoor-box", controller="iapf")' in text
    m = re.search(r"res\.measures\.time_s\s+# True, 'reached', (\d+\.\d)\n", text)
    assert m is not None, "the page no longer shows the drive's outcome"
    res = iapf.drive("indoor-box", controller="iapf")
    assert (bool(res), res.status.value) == (True, "reached")
    assert f"{res.measures.time_s:.1f}" == m.group(1)
