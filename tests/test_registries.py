"""Contract tests of the two registries: every registered planner and every registered search.

Adding a planner is one function and one :func:`~iapf.planners.register_planner` call;
adding a search is one function and one :func:`~iapf.search.registry.register_search` call.
The fixtures below do exactly that for a planner and a search that exist only here, and the
contract tests then run over every registered one, theirs included.
"""

from __future__ import annotations

import heapq
import json
import math

import numpy as np
import pytest

from iapf import APFConfig, IAPFConfig, PlanResult, Status, astar, plan
from iapf.errors import ParameterError
from iapf.field.simulate import Trajectory
from iapf.planners import PLANNERS, Planner, default_config, register_planner, unregister_planner
from iapf.scenarios.builtin import builtin, builtin_names
from iapf.search.common import GridPath, path_cost
from iapf.search.registry import SEARCHES, get_search, register_search, unregister_search

# --- a planner that exists only here: straight at the goal, in robot steps ---------------


def _run_straight(sc, cfg: APFConfig, grids=None) -> Trajectory:
    start, goal = np.array(sc.start), np.array(sc.goal)
    steps = max(1, math.ceil(np.hypot(*(goal - start)) / sc.robot.step))
    path = start + np.linspace(0.0, 1.0, steps + 1)[:, None] * (goal - start)
    for i in range(1, len(path)):
        if sc.world.segment_clearance(path[i - 1], path[i]) <= sc.robot.radius:
            path = path[: i + 1]
            status = Status.COLLIDED
            break
    else:
        status = Status.REACHED
    forces = np.zeros((len(path) - 1, 2))
    return Trajectory(status, path, np.empty((0, 2)), 0, (), None, forces)


STRAIGHT = Planner("straight", "Straight", APFConfig, _run_straight, "straight at the goal")


# --- a search that exists only here: Dijkstra in plain Python -----------------------------

MOVES = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)]


def dijkstra(occupied, start, goal, *, heuristic: str = "octile") -> GridPath:
    occ = np.asarray(occupied, dtype=bool)
    start, goal = tuple(map(int, start)), tuple(map(int, goal))
    if occ[start]:
        return GridPath(Status.INVALID_START, np.empty((0, 2), np.int64), math.inf)
    if occ[goal]:
        return GridPath(Status.INVALID_GOAL, np.empty((0, 2), np.int64), math.inf)
    rows, cols = occ.shape
    free = lambda r, c: 0 <= r < rows and 0 <= c < cols and not occ[r, c]  # noqa: E731
    dist, parent, todo, done = {start: 0.0}, {}, [(0.0, start)], 0
    while todo:
        d, (r, c) = heapq.heappop(todo)
        if d > dist[(r, c)]:
            continue
        done += 1
        if (r, c) == goal:
            cells = [goal]
            while cells[-1] != start:
                cells.append(parent[cells[-1]])
            cells_a = np.array(cells[::-1], dtype=np.int64)
            return GridPath(Status.REACHED, cells_a, path_cost(cells_a), done)
        for dr, dc in MOVES:
            n = (r + dr, c + dc)
            if not free(*n) or (dr and dc and not (free(r + dr, c) and free(r, c + dc))):
                continue  # blocked, or a diagonal that cuts a corner
            nd = d + (math.sqrt(2) if dr and dc else 1.0)
            if nd < dist.get(n, math.inf) - 1e-12:
                dist[n], parent[n] = nd, (r, c)
                heapq.heappush(todo, (nd, n))
    return GridPath(Status.NO_PATH, np.empty((0, 2), np.int64), math.inf, done)


@pytest.fixture
def registered():
    """The test's planner and search, registered for one test and removed after it."""
    register_planner(STRAIGHT)
    register_search("dijkstra", dijkstra)
    yield
    unregister_planner("straight")
    unregister_search("dijkstra")


def every_planner():
    return [*PLANNERS, "straight"]


def every_search():
    return [*SEARCHES, "dijkstra"]


# --- the planner contract ------------------------------------------------------------------


@pytest.mark.parametrize("name", every_planner())
@pytest.mark.parametrize("scenario", ["u-trap", "wall", "single-obstacle"])
def test_every_planner_keeps_the_contract(registered, name, scenario):
    sc = builtin(scenario)
    planner = PLANNERS[name]
    res = plan(sc, name)
    assert isinstance(res, PlanResult) and res.method == name
    assert isinstance(res.status, Status) and isinstance(res.config, planner.config_type)
    assert res.path.ndim == 2 and res.path.shape[1] == 2 and res.path.dtype == np.float64
    np.testing.assert_array_equal(res.path[0], sc.start)
    if res.status is Status.REACHED:
        assert np.hypot(*(res.path[-1] - sc.goal)) <= max(sc.robot.step, 1.0)
        assert res.metrics.path_length >= res.metrics.shortest_length - 1e-9
    assert res.metrics.steps == len(res.path) - 1
    json.dumps(res.as_dict(), default=str)
    # the config comes from the registry, with overrides checked by name
    assert isinstance(default_config(name), planner.config_type)
    with pytest.raises(ParameterError, match="no_such_parameter"):
        plan(sc, name, no_such_parameter=1)


@pytest.mark.parametrize("name", every_planner())
def test_every_planner_is_a_method_of_the_cli_and_the_experiments(registered, name, capsys):
    from iapf.cli import main
    from iapf.experiments.design import Episode
    from iapf.experiments.suites import parse_suite
    from iapf.experiments.worker import run_episode

    code = main(["plan", "--scenario", "wall", "--method", name, "--json"])
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == name and code == (0 if out["status"] == "reached" else 1)
    (problem,) = [p for p in parse_suite("builtin:wall")]
    record = run_episode(Episode(0, problem, name, (), 0))
    assert record["method"] == name and record["error"] is None


def test_the_registries_are_read_only_and_refuse_a_second_planner_of_a_name():
    with pytest.raises(TypeError):
        PLANNERS["x"] = STRAIGHT  # type: ignore[index]
    with pytest.raises(TypeError):
        SEARCHES["x"] = dijkstra  # type: ignore[index]
    with pytest.raises(ParameterError, match="already registered"):
        register_planner(Planner("iapf", "Other", IAPFConfig, _run_straight, "another"))
    with pytest.raises(ParameterError, match="already registered"):
        register_search("jps", dijkstra)
    assert "straight" not in PLANNERS and "dijkstra" not in SEARCHES


# --- the search contract -------------------------------------------------------------------


def random_grid(seed: int, shape=(14, 17), density=0.3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    occ = rng.random(shape) < density
    occ[0, 0] = occ[-1, -1] = False
    return occ


def valid_path(occ: np.ndarray, cells: np.ndarray) -> bool:
    for (r0, c0), (r1, c1) in zip(cells[:-1], cells[1:], strict=True):
        dr, dc = r1 - r0, c1 - c0
        if max(abs(dr), abs(dc)) != 1 or occ[r1, c1]:
            return False
        if dr and dc and (occ[r0 + dr, c0] or occ[r0, c0 + dc]):
            return False  # corner cutting
    return not occ[tuple(cells[0])]


@pytest.mark.parametrize("name", every_search())
@pytest.mark.parametrize("heuristic", ["euclidean", "octile"])
def test_every_search_finds_the_optimal_cost(registered, name, heuristic):
    search = get_search(name)
    for seed in range(25):
        occ = random_grid(seed)
        goal = (occ.shape[0] - 1, occ.shape[1] - 1)
        res = search(occ, (0, 0), goal, heuristic=heuristic)
        ref = dijkstra(occ, (0, 0), goal)
        assert isinstance(res, GridPath) and res.status is ref.status
        if ref:
            assert res.cost == pytest.approx(ref.cost, abs=1e-9)
            assert res.cost == pytest.approx(path_cost(res.cells), abs=1e-9)
            assert tuple(res.cells[0]) == (0, 0) and tuple(res.cells[-1]) == goal
            assert valid_path(occ, res.cells)
    blocked = np.zeros((5, 5), dtype=bool)
    blocked[2, :] = True
    assert search(blocked, (0, 0), (4, 4), heuristic=heuristic).status is Status.NO_PATH
    assert search(blocked, (2, 0), (4, 4), heuristic=heuristic).status is Status.INVALID_START
    assert search(blocked, (0, 0), (2, 4), heuristic=heuristic).status is Status.INVALID_GOAL


@pytest.mark.parametrize("name", every_search())
def test_every_search_is_a_global_planner_of_the_iapf(registered, name):
    res = plan(builtin("u-trap"), "iapf", global_planner=name)
    ref = plan(builtin("u-trap"), "iapf", global_planner="astar")
    assert res.status is Status.REACHED
    assert res.metrics.path_length == pytest.approx(ref.metrics.path_length, rel=0.05)


def test_an_unknown_search_is_named_with_the_choices():
    with pytest.raises(ParameterError, match=r"global_planner must be one of \('astar', 'jps'\)"):
        plan(builtin("u-trap"), "iapf", global_planner="bfs")


def test_astar_is_the_default_search():
    assert get_search(IAPFConfig().global_planner) is astar
    assert set(builtin_names()) >= {"u-trap", "wall"}
