"""Benchmark records as strict JSON: a NaN or an infinity (a measure with nothing to
measure) is written as null, so any JSON reader takes the file."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any


def finite(value: Any) -> Any:
    """``value`` with every non-finite float inside it replaced by None."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite(v) for v in value]
    return value


def write_json(path: Path, record: Any, indent: int = 2) -> None:
    """Write ``record`` to ``path`` as strict JSON, with a final newline."""
    Path(path).write_text(json.dumps(finite(record), indent=indent, allow_nan=False) + "\n")
