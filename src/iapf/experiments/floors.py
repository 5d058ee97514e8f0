"""``iapf generate``: seeded random indoor floors written as files that a suite reads back.

Two layouts, both read by the folder suite (``iapf bench run DIR``):

- ``toml``: one scenario file per start/goal pair, ``floor-<seed>-<k>.toml``, the floor's
  rectangles exact;
- ``ros``: one ROS map_server map per floor (``floor-<seed>.yaml`` + ``.pgm``, the floor
  rasterised at ``resolution``) and one ``pairs.csv`` row per pair.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable
from pathlib import Path
from typing import IO

from ..errors import ParameterError
from ..io.files import atomic_write, write_text
from ..io.ros import write_ros_map
from ..io.scenario_toml import scenario_to_toml
from ..scenarios.generate import random_floor
from .suites import PAIRS_FILE, PAIRS_HEADER

__all__ = ["write_floors", "FORMATS"]

FORMATS = ("toml", "ros")


def write_floors(
    folder: str | Path,
    seeds: Iterable[int],
    *,
    pairs: int = 1,
    robot_radius: float = 0.25,
    size: tuple[float, float] = (20.0, 20.0),
    furniture: int = 3,
    layout: str = "toml",
    resolution: float = 0.05,
) -> list[Path]:
    """Generate the floors of ``seeds`` (any iterable, a progress bar say) into ``folder``;
    returns the files written.

    Every file is written atomically; ``pairs.csv`` last, once every map it names exists.
    """
    if layout not in FORMATS:
        raise ParameterError(f"--format must be one of {FORMATS}, got {layout!r}")
    if not (math.isfinite(resolution) and resolution > 0):
        raise ParameterError(f"--resolution must be > 0, got {resolution}")
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    rows: list[list[str]] = []
    for seed in seeds:
        scenarios = random_floor(
            seed, size=size, robot_radius=robot_radius, pairs=pairs, furniture=furniture
        )
        if layout == "toml":
            for sc in scenarios:
                written.append(write_text(out / f"{sc.name}.toml", scenario_to_toml(sc)))
        else:
            grid = scenarios[0].world.occupancy(resolution, 0.0)
            yaml_path = out / f"floor-{seed}.yaml"
            written.append(write_ros_map(grid, yaml_path))
            for sc in scenarios:
                rows.append(
                    [
                        sc.name,
                        yaml_path.name,
                        *(repr(v) for v in (*sc.start, *sc.goal)),
                        repr(sc.robot.radius),
                    ]
                )
    if layout == "ros":

        def body(fh: IO[str]) -> None:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(PAIRS_HEADER)
            w.writerows(rows)

        written.append(atomic_write(out / PAIRS_FILE, body))
    return written
