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

from .. import limits
from ..errors import MapError, ParameterError
from ..io.files import atomic_write, file_in_the_way, write_text
from ..io.ros import write_ros_map
from ..io.scenario_toml import scenario_to_toml
from ..scenarios.generate import check_floor_arguments, random_floor
from .suites import PAIRS_FILE, PAIRS_HEADER

__all__ = ["write_floors", "floor_files", "FORMATS"]

FORMATS = ("toml", "ros")


def floor_files(seeds: Iterable[int], pairs: int, layout: str) -> list[str]:
    """The names of the files :func:`write_floors` writes for ``seeds``, in order.

    Examples
    --------
    >>> floor_files([3], 2, "toml"), floor_files([3], 2, "ros")
    (['floor-3-0.toml', 'floor-3-1.toml'], ['floor-3.yaml', 'floor-3.pgm', 'pairs.csv'])
    """
    if layout == "toml":
        return [f"floor-{s}-{k}.toml" for s in seeds for k in range(pairs)]
    return [name for s in seeds for name in (f"floor-{s}.yaml", f"floor-{s}.pgm")] + [PAIRS_FILE]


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
    force: bool = False,
    names: list[int] | None = None,
) -> list[Path]:
    """Generate the floors of ``seeds`` (any iterable, a progress bar say) into ``folder``;
    returns the files written.

    Every argument is checked before anything is written, and so is every file name: a file
    of ``folder`` that would be replaced is an error unless ``force`` (``names``, the seeds
    as a list, lets the check see them when ``seeds`` is a progress bar). Every file is
    written atomically; ``pairs.csv`` last, once every map it names exists. When a floor
    fails, the files and the folder this call created are removed again.
    """
    if layout not in FORMATS:
        raise ParameterError(f"--format must be one of {FORMATS}, got {layout!r}")
    if not (math.isfinite(resolution) and resolution > 0):
        raise ParameterError(f"--resolution must be > 0, got {resolution}")
    seed_list = list(seeds) if names is None else names
    w, h = check_floor_arguments(
        seed_list[0] if seed_list else 0, size, robot_radius, pairs, furniture, 5.0
    )
    if layout == "ros":
        try:
            limits.check_grid_size(w, h, resolution, f"--resolution {resolution:g}")
        except MapError as exc:
            raise ParameterError(str(exc)) from None
    out = Path(folder)
    if (file := file_in_the_way(out)) is not None:
        what = "exists and is not a folder" if file == out else f"{file} is not a folder"
        raise ParameterError(f"--out {out}: {what}")
    if not force:
        existing = [n for n in floor_files(seed_list, pairs, layout) if (out / n).exists()]
        if existing:
            more = f" and {len(existing) - 1} more" if len(existing) > 1 else ""
            raise ParameterError(
                f"--out {out}: generating would replace {out / existing[0]}{more}; "
                "use --force to replace them"
            )
    created_folder = not out.exists()
    written: list[Path] = []  # what the caller is told: scenario files, or maps and pairs.csv
    touched: list[Path] = []  # every file, removed again if a floor fails
    try:
        out.mkdir(parents=True, exist_ok=True)
        _write(
            out,
            seed_list if names is None else seeds,
            written,
            touched,
            pairs=pairs,
            robot_radius=robot_radius,
            size=size,
            furniture=furniture,
            layout=layout,
            resolution=resolution,
        )
    except BaseException:
        for f in touched:
            f.unlink(missing_ok=True)
        if created_folder:
            _remove_empty(out)
        raise
    return written


def _remove_empty(folder: Path) -> None:
    try:
        folder.rmdir()
    except OSError:  # not empty: something else wrote there meanwhile
        pass


def _write(
    out: Path,
    seeds: Iterable[int],
    written: list[Path],
    touched: list[Path],
    *,
    pairs: int,
    robot_radius: float,
    size: tuple[float, float],
    furniture: int,
    layout: str,
    resolution: float,
) -> None:
    """Write the floors; each file goes to ``touched`` before it is written."""
    rows: list[list[str]] = []
    for seed in seeds:
        scenarios = random_floor(
            seed, size=size, robot_radius=robot_radius, pairs=pairs, furniture=furniture
        )
        if layout == "toml":
            for sc in scenarios:
                path = out / f"{sc.name}.toml"
                touched.append(path)
                written.append(write_text(path, scenario_to_toml(sc)))
        else:
            grid = scenarios[0].world.occupancy(resolution, 0.0)
            yaml_path = out / f"floor-{seed}.yaml"
            touched += [yaml_path.with_suffix(".pgm"), yaml_path]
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

        touched.append(out / PAIRS_FILE)
        written.append(atomic_write(out / PAIRS_FILE, body))
