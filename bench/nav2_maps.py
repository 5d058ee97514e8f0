"""Planning on Nav2's own maps: IAPF reaches every pair A* reaches, and never collides.

For each map carried in ``tests/data/nav2`` (read as map_server reads it, unknown cells
occupied), ``--pairs`` seeded start/goal pairs are drawn among the free cells at least
``radius + 0.05`` m from every obstacle and at least 1 m apart. Each pair is planned with A*
and with IAPF (``iapf.plan``, default parameters, robot radius 0.1 m: a TurtleBot3 Burger).
Every IAPF path is checked by :func:`collides`, which knows nothing of the planner: it walks
each segment in steps of a quarter cell and measures the distance from the point to every
occupied cell's square.

Usage::

    python bench/nav2_maps.py             # 30 pairs a map
    python bench/nav2_maps.py --pairs 5
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
from grid_search import machine
from numpy.typing import NDArray

import iapf
from iapf.errors import IapfWarning
from iapf.field.config import Robot
from iapf.io.files import write_json
from iapf.io.ros import read_ros_map
from iapf.world.grid import OccupancyGrid
from iapf.world.gridworld import GridWorld

ROOT = Path(__file__).resolve().parents[1]
NAV2 = ROOT / "tests" / "data" / "nav2"
MAPS = ("map_circular", "tb3_sandbox")
RADIUS = 0.1  # TurtleBot3 Burger, metres
SEED = 2026


def _cell_boxes(grid: OccupancyGrid) -> NDArray[np.float64]:
    """The occupied cells' squares as ``(K, 4)`` rows ``x0, y0, x1, y1``, metres."""
    res, rows = grid.resolution, grid.occupied.shape[0]
    rc = np.argwhere(grid.occupied)
    # cell (r, c) spans x in origin_x + [c, c+1] res, y in origin_y + [rows-1-r, rows-r] res
    x0 = grid.origin[0] + rc[:, 1] * res
    y0 = grid.origin[1] + (rows - 1 - rc[:, 0]) * res
    return np.column_stack([x0, y0, x0 + res, y0 + res])


def clearances(
    grid: OccupancyGrid, boxes: NDArray[np.float64], points: NDArray[np.float64], reach: float
) -> NDArray[np.float64]:
    """Distance from each point ``(N, 2)`` to the nearest occupied cell's square or the map's
    edge, metres, exact up to ``reach`` (farther, ``reach`` is returned); measured over the
    cells themselves, not with the planner's fields."""
    lo, hi = points.min(axis=0) - reach, points.max(axis=0) + reach
    near = boxes[
        (boxes[:, 2] >= lo[0])
        & (boxes[:, 0] <= hi[0])
        & (boxes[:, 3] >= lo[1])
        & (boxes[:, 1] <= hi[1])
    ]
    out = np.full(len(points), reach)
    if len(near):
        px, py = points[:, :1], points[:, 1:]
        dx = np.maximum(np.maximum(near[:, 0] - px, px - near[:, 2]), 0.0)
        dy = np.maximum(np.maximum(near[:, 1] - py, py - near[:, 3]), 0.0)
        out = np.minimum(out, np.hypot(dx, dy).min(axis=1))
    bx0, by0, bx1, by1 = grid.bounds
    edge = np.minimum.reduce(
        [points[:, 0] - bx0, bx1 - points[:, 0], points[:, 1] - by0, by1 - points[:, 1]]
    )
    return np.minimum(out, edge)


def collides(grid: OccupancyGrid, path: NDArray[np.float64], radius: float) -> bool:
    """True when a disc of ``radius`` along ``path`` (walked in quarter cells) overlaps an
    occupied cell or leaves the map."""
    boxes = _cell_boxes(grid)
    step = grid.resolution / 4
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = max(1, math.ceil(float(np.hypot(*(b - a))) / step))
        points = a + np.linspace(0.0, 1.0, n + 1)[:, None] * (b - a)
        near = clearances(grid, boxes, points, radius + step)
        if ((near < radius - 1e-9) | (near <= 0.0)).any():  # a point in a cell: 0
            return True
    return False


def pairs(grid: OccupancyGrid, count: int, seed: int) -> list[tuple[tuple[float, ...], ...]]:
    """``count`` seeded (start, goal) world points, clear of obstacles and 1 m apart."""
    rng = np.random.default_rng(seed)
    boxes = _cell_boxes(grid)
    free = np.argwhere(~grid.occupied)
    out: list[tuple[tuple[float, ...], ...]] = []
    while len(out) < count:
        a, b = (grid.rc_to_xy(free[i]) for i in rng.integers(len(free), size=2))
        if np.hypot(*(b - a)) < 1.0:
            continue
        if clearances(grid, boxes, np.array([a, b]), 1.0).min() < RADIUS + 0.05:
            continue
        out.append((tuple(map(float, a)), tuple(map(float, b))))
    return out


def run_map(name: str, count: int) -> dict[str, Any]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IapfWarning)  # map_circular's map_type
        grid = read_ros_map(NAV2 / f"{name}.yaml")
    world = GridWorld(grid)
    rows = []
    for k, (start, goal) in enumerate(pairs(grid, count, SEED)):
        scen = iapf.Scenario(f"{name}-{k}", world, start, goal, robot=Robot(radius=RADIUS))
        t = time.perf_counter()
        astar = iapf.plan(scen, "astar")
        iapf_res = iapf.plan(scen, "iapf")
        rows.append(
            {
                "pair": k,
                "start": start,
                "goal": goal,
                "astar": astar.status.value,
                "iapf": iapf_res.status.value,
                "iapf_collides": collides(grid, iapf_res.path, RADIUS),
                "iapf_length": float(iapf_res.metrics.path_length),
                "astar_length": float(astar.metrics.path_length),
                "seconds": time.perf_counter() - t,
            }
        )
    reached_by_astar = [r for r in rows if r["astar"] == "reached"]
    return {
        "map": name,
        "pairs": len(rows),
        "astar_reached": len(reached_by_astar),
        "iapf_reached_where_astar_did": sum(r["iapf"] == "reached" for r in reached_by_astar),
        "iapf_collisions": sum(r["iapf_collides"] for r in rows),
        "rows": rows,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--pairs", type=int, default=30)
    args = parser.parse_args()
    t0 = time.perf_counter()
    results = [run_map(name, args.pairs) for name in MAPS]
    seconds = time.perf_counter() - t0
    print(f"{'map':14} {'pairs':>5} {'A* reached':>10} {'IAPF too':>9} {'collisions':>10}")
    for r in results:
        print(
            f"{r['map']:14} {r['pairs']:5} {r['astar_reached']:10} "
            f"{r['iapf_reached_where_astar_did']:9} {r['iapf_collisions']:10}"
        )
        for row in r["rows"]:
            if row["astar"] == "reached" and row["iapf"] != "reached" or row["iapf_collides"]:
                print(f"  pair {row['pair']}: {row['start']} -> {row['goal']}: IAPF {row['iapf']}")
    record = {
        "machine": machine(),
        "command": " ".join(["python", *sys.argv]),
        "seconds": seconds,
        "radius": RADIUS,
        "seed": SEED,
        "maps": results,
    }
    write_json(ROOT / "bench" / "results" / "nav2_maps.json", record)


if __name__ == "__main__":
    main()
