"""The planners under test, each behind one small adapter, called with default arguments.

An adapter has three parts, so that the benchmark times only what a user pays per query:
``prepare(occupied)`` builds whatever the planner needs once per map (timed separately, as
"setup"); ``reset(state)`` undoes what a query left behind (not timed); ``solve(state,
start, goal)`` answers one query with a ``(K, 2)`` array of ``(row, col)`` cells or None.

Peers are imported inside their adapters; a peer that is not installed is reported as
skipped, not as an error.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from grid_scoring import corner_free_edges
from numpy.typing import NDArray

Cells = NDArray[np.int64] | None
Query = tuple[tuple[int, int], tuple[int, int]]


@dataclass(frozen=True)
class Method:
    """One planner as the benchmark sees it.

    Attributes
    ----------
    name : str
        Row label in the tables.
    package : str
        Distribution whose version is recorded.
    note : str
        What the planner actually solves, printed beside its numbers.
    slow : bool
        Pure-Python search: capped in queries and seconds per map.
    prepare, solve, reset
        See the module docstring.
    call : optional
        The bare call a user makes, ``(state, start, goal) -> whatever it returns``,
        timed for the fixed cost of a query (``solve`` also converts the answer to cells).
    """

    name: str
    package: str
    note: str
    slow: bool
    prepare: Callable[[NDArray[np.bool_]], Any]
    solve: Callable[[Any, tuple[int, int], tuple[int, int]], Cells]
    reset: Callable[[Any], None] | None = None
    call: Callable[[Any, tuple[int, int], tuple[int, int]], Any] | None = None


def _cells(path: Any) -> Cells:
    if path is None or len(path) == 0:
        return None
    return np.asarray(path, dtype=np.int64).reshape(-1, 2)


# --- iapf --------------------------------------------------------------------------------
# every iapf method is called with its default arguments, as a user calls it


def _iapf_astar() -> Method:
    import iapf

    def call(occ: NDArray[np.bool_], s: tuple[int, int], g: tuple[int, int]) -> Any:
        return iapf.astar(occ, s, g)

    def solve(occ: NDArray[np.bool_], s: tuple[int, int], g: tuple[int, int]) -> Cells:
        return _cells(call(occ, s, g).cells)

    note = "iapf.astar(grid, s, g): defaults (octile heuristic); optimal, no corner cutting"
    return Method("iapf.astar", "iapf", note, False, _same, solve, call=call)


def _iapf_astar_euclidean() -> Method:
    import iapf

    def call(occ: NDArray[np.bool_], s: tuple[int, int], g: tuple[int, int]) -> Any:
        return iapf.astar(occ, s, g, heuristic="euclidean")

    def solve(occ: NDArray[np.bool_], s: tuple[int, int], g: tuple[int, int]) -> Cells:
        return _cells(call(occ, s, g).cells)

    note = "iapf.astar(..., heuristic='euclidean'): the paper's heuristic, the planner's default"
    return Method("iapf.astar euclidean", "iapf", note, False, _same, solve, call=call)


def _iapf_jps() -> Method:
    import iapf

    def call(occ: NDArray[np.bool_], s: tuple[int, int], g: tuple[int, int]) -> Any:
        return iapf.jps(occ, s, g)

    def solve(occ: NDArray[np.bool_], s: tuple[int, int], g: tuple[int, int]) -> Cells:
        return _cells(call(occ, s, g).cells)

    note = "iapf.jps(grid, s, g): Jump Point Search, defaults; optimal, no corner cutting"
    return Method("iapf.jps", "iapf", note, False, _same, solve, call=call)


def _grid_search(kind: str) -> Method:
    import iapf

    def prepare(occ: NDArray[np.bool_]) -> Any:
        return iapf.GridSearch(occ)

    if kind == "astar":

        def call(gs: Any, s: tuple[int, int], g: tuple[int, int]) -> Any:
            return gs.astar(s, g)

        note = "GridSearch(grid).astar(s, g): A* on a grid built once (build = setup)"
    else:

        def call(gs: Any, s: tuple[int, int], g: tuple[int, int]) -> Any:
            return gs.jps(s, g)

        note = (
            "GridSearch(grid).jps(s, g): JPS on precomputed jump distances (JPS+) with "
            "landmark bounds (ALT), built once (build = setup)"
        )

    def solve(gs: Any, s: tuple[int, int], g: tuple[int, int]) -> Cells:
        return _cells(call(gs, s, g).cells)

    return Method(f"GridSearch.{kind}", "iapf", note, False, prepare, solve, call=call)


def _same(occ: NDArray[np.bool_]) -> NDArray[np.bool_]:
    return np.ascontiguousarray(occ, dtype=bool)


# --- peers -------------------------------------------------------------------------------


def _pyastar2d() -> Method:
    import pyastar2d

    def prepare(occ: NDArray[np.bool_]) -> NDArray[np.float32]:
        return np.where(occ, np.inf, 1.0).astype(np.float32)

    def call(weights: NDArray[np.float32], s: tuple[int, int], g: tuple[int, int]) -> Any:
        return pyastar2d.astar_path(weights, s, g, allow_diagonal=True)

    def solve(weights: NDArray[np.float32], s: tuple[int, int], g: tuple[int, int]) -> Cells:
        return _cells(call(weights, s, g))

    note = (
        "C++ A*; diagonal step costs 1 and may cut corners: an easier problem. Its wrapper "
        "copies the weights and checks their minimum on every call; that is timed, as a "
        "caller pays it"
    )
    return Method("pyastar2d", "pyastar2d", note, False, prepare, solve, call=call)


def _pathfinding() -> Method:
    from pathfinding.core.diagonal_movement import DiagonalMovement
    from pathfinding.core.grid import Grid
    from pathfinding.finder.a_star import AStarFinder

    finder = AStarFinder(diagonal_movement=DiagonalMovement.only_when_no_obstacle)

    def prepare(occ: NDArray[np.bool_]) -> Any:
        return Grid(matrix=(~occ).astype(np.int8).tolist())

    def reset(grid: Any) -> None:
        # find_path would clean every node of the grid first; done here, outside the clock
        grid.cleanup()
        grid.dirty = False

    def solve(grid: Any, s: tuple[int, int], g: tuple[int, int]) -> Cells:
        start, end = grid.node(s[1], s[0]), grid.node(g[1], g[0])
        path, _runs = finder.find_path(start, end, grid)
        return _cells([(node.y, node.x) for node in path])

    note = "pure-Python A*, only_when_no_obstacle (no corner cutting); grid cleanup untimed"
    return Method("pathfinding", "pathfinding", note, True, prepare, solve, reset)


def _networkx() -> Method:
    import networkx as nx

    def prepare(occ: NDArray[np.bool_]) -> Any:
        # the graph of grid_2d_graph less blocked nodes, plus the corner-free diagonals,
        # built from arrays rather than by deleting nodes one at a time
        cols = occ.shape[1]
        u, v, w = corner_free_edges(occ)
        graph = nx.Graph()
        free = np.argwhere(~occ)
        graph.add_nodes_from(zip(free[:, 0].tolist(), free[:, 1].tolist(), strict=True))
        ur, uc = np.divmod(u, cols)
        vr, vc = np.divmod(v, cols)
        graph.add_weighted_edges_from(
            zip(
                zip(ur.tolist(), uc.tolist(), strict=True),
                zip(vr.tolist(), vc.tolist(), strict=True),
                w.tolist(),
                strict=True,
            )
        )
        return graph

    def octile(a: tuple[int, int], b: tuple[int, int]) -> float:
        dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
        return max(dr, dc) + (math.sqrt(2.0) - 1.0) * min(dr, dc)

    def solve(graph: Any, s: tuple[int, int], g: tuple[int, int]) -> Cells:
        try:
            return _cells(nx.astar_path(graph, s, g, heuristic=octile, weight="weight"))
        except nx.NetworkXNoPath:
            return None

    note = "astar_path, octile heuristic, corner-free diagonals; graph build = setup"
    return Method("networkx", "networkx", note, True, prepare, solve)


def _skimage_mcp() -> Method:
    from skimage.graph import MCP_Geometric

    def prepare(occ: NDArray[np.bool_]) -> Any:
        return MCP_Geometric(np.where(occ, np.inf, 1.0), fully_connected=True)

    def solve(mcp: Any, s: tuple[int, int], g: tuple[int, int]) -> Cells:
        costs, _ = mcp.find_costs(starts=[s], ends=[g])
        if not np.isfinite(costs[g]):
            return None
        return _cells(mcp.traceback(g))

    note = "MCP_Geometric: Dijkstra, sqrt(2) diagonals, may cut corners"
    return Method("scikit-image MCP", "scikit-image", note, False, prepare, solve)


def _motion_planning() -> Method:
    from python_motion_planning.common import TYPES, Grid
    from python_motion_planning.path_planner.graph_search.a_star import AStar

    def prepare(occ: NDArray[np.bool_]) -> Any:
        rows, cols = occ.shape
        type_map = np.where(occ, TYPES.OBSTACLE, TYPES.FREE).astype(np.int8)
        grid = Grid(bounds=[[0, rows], [0, cols]], resolution=1.0, type_map=type_map)
        # the constructor computes the map's distance field (once per map, so in setup);
        # queries then only change start and goal
        return AStar(map_=grid, start=(0, 0), goal=(0, 0), diagonal=True)

    def solve(planner: Any, s: tuple[int, int], g: tuple[int, int]) -> Cells:
        planner.start, planner.goal = s, g
        path, info = planner.plan()
        return _cells(path) if info["success"] else None

    note = "pure-Python A* on its Grid (strict_collision: no corner cutting)"
    return Method("python-motion-planning", "python-motion-planning", note, True, prepare, solve)


FACTORIES: dict[str, Callable[[], Method | str]] = {
    "iapf.astar": _iapf_astar,
    "iapf.astar euclidean": _iapf_astar_euclidean,
    "iapf.jps": _iapf_jps,
    "GridSearch.astar": lambda: _grid_search("astar"),
    "GridSearch.jps": lambda: _grid_search("jps"),
    "pyastar2d": _pyastar2d,
    "pathfinding": _pathfinding,
    "networkx": _networkx,
    "scikit-image MCP": _skimage_mcp,
    "python-motion-planning": _motion_planning,
}


def load_methods(names: list[str] | None = None) -> tuple[list[Method], list[str]]:
    """The methods that can run here, and one note for each that cannot."""
    methods: list[Method] = []
    notes: list[str] = []
    for name, factory in FACTORIES.items():
        if names is not None and name not in names:
            continue
        try:
            made = factory()
        except ImportError as exc:
            notes.append(f"{name}: skipped, not installed ({exc.name}); pip install -e '.[bench]'")
            continue
        if isinstance(made, str):
            notes.append(made)
        else:
            methods.append(made)
    return methods, notes
