"""Contract tests of the registries: every registered planner, search and controller.

Adding a planner is one function and one :func:`~iapf.planners.register_planner` call;
adding a search is one function and one :func:`~iapf.search.registry.register_search` call;
adding a controller is one class and one :func:`~iapf.online.controllers.register_controller`
call. The fixtures below do exactly that for a planner, a search and a controller that exist
only here, and the tests then run them through the API, the command line, the experiments,
the summaries and the figures, touching no other file.
"""

from __future__ import annotations

import heapq
import json
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from iapf import APFConfig, IAPFConfig, PlanResult, Status, astar, plan
from iapf.errors import ParameterError
from iapf.field.simulate import Trajectory
from iapf.online.controllers import (
    CONTROLLERS,
    Controller,
    ControllerPlugin,
    default_controllers,
    make_controller,
    register_controller,
    unregister_controller,
)
from iapf.online.controllers.base import configure
from iapf.online.messages import Command, Twist
from iapf.online.robot import RobotModel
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


# --- a controller that exists only here: steer at a carrot on the plan -------------------


@dataclass(frozen=True)
class CarrotParams:
    lookahead: float = 0.6  # metres along the plan
    gain: float = 2.0  # rad/s per rad of heading error
    speed: float = 0.6  # m/s


class Carrot:
    """Turn towards the first point of the plan ``lookahead`` away, drive when facing it."""

    name = "carrot"

    def __init__(self, robot: RobotModel, dt: float, params: CarrotParams) -> None:
        self.robot, self.params = robot, params
        self.reset()

    def reset(self) -> None:
        self.path = np.empty((0, 2))
        self.target: np.ndarray | None = None

    def set_plan(self, path: np.ndarray) -> None:
        self.path = np.asarray(path, dtype=np.float64).reshape(-1, 2)

    def compute_velocity_commands(self, pose, velocity: Twist, scan, tracks=None) -> Command:
        if len(self.path) == 0:
            return Command(Twist())
        d = np.hypot(*(self.path - pose[:2]).T)
        i = int(np.argmin(d))
        ahead = np.nonzero(d[i:] >= self.params.lookahead)[0]
        self.target = self.path[i + ahead[0] if len(ahead) else -1]
        error = math.remainder(
            math.atan2(self.target[1] - pose[1], self.target[0] - pose[0]) - pose[2], math.tau
        )
        omega = max(-self.robot.omega_max, min(self.robot.omega_max, self.params.gain * error))
        v = min(self.params.speed, self.robot.v_max) * max(0.0, math.cos(error))
        return Command(Twist(v, 0.0, omega))


def make_carrot(robot: RobotModel, dt: float, overrides) -> Carrot:
    return Carrot(robot, dt, configure(CarrotParams(), overrides, "carrot"))


CARROT = ControllerPlugin("carrot", make_carrot, "Carrot", "steer at a carrot on the plan")
ROOM_TOML = "[world]\nsize = [6.0, 4.0]\n[task]\nstart = [1.0, 2.0]\ngoal = [5.0, 2.0]\n"


@pytest.fixture
def carrot():
    """The test's controller, registered for one test and removed after it."""
    register_controller(CARROT)
    yield CARROT
    unregister_controller("carrot")


def test_a_registered_controller_is_one_of_the_contract(carrot):
    assert list(CONTROLLERS)[-1] == "carrot" and default_controllers()[-1] == "carrot"
    c = make_controller("carrot", RobotModel(), 0.05, {"gain": 3})
    assert isinstance(c, Controller) and c.params == CarrotParams(gain=3.0) and c.target is None
    with pytest.raises(ParameterError, match="unknown carrot parameter 'gian'"):
        make_controller("carrot", RobotModel(), 0.05, {"gian": 3})
    with pytest.raises(ParameterError, match="controller 'carrot' is already registered"):
        register_controller(ControllerPlugin("carrot", make_carrot))
    with pytest.raises(TypeError):
        CONTROLLERS["x"] = CARROT  # type: ignore[index]
    with pytest.raises(ParameterError, match="takes a ControllerPlugin, got function"):
        register_controller(make_carrot)  # type: ignore[arg-type]


def test_a_registered_controller_drives(carrot, tmp_path, capsys):
    from iapf import drive
    from iapf.cli import main
    from iapf.online.result import DriveStatus

    room = tmp_path / "room.toml"
    room.write_text(ROOM_TOML)
    res = drive(room, "carrot")
    assert res.status is DriveStatus.REACHED and res.controller == "carrot"
    # the loop records the controller's target: on the plan, the carrot ahead of the robot
    targets = res.trajectory.target[:-1]
    assert np.isfinite(targets).all() and targets[0][0] == pytest.approx(1.6, abs=0.15)
    assert main(["drive", "--scenario", str(room), "--controller", "carrot", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["controller"], out["status"]) == ("carrot", "reached")
    assert out["time_s"] == pytest.approx(res.measures.time_s)
    assert (
        main(["drive", "--scenario", str(room), "--controller", "carrot", "--set", "gian=1"]) == 2
    )
    assert "unknown carrot parameter 'gian'" in capsys.readouterr().err


def test_a_registered_controller_runs_in_the_experiments_and_their_figures(
    carrot, tmp_path, capsys
):
    from iapf.cli import main
    from iapf.plots.drives import controller_color
    from iapf.plots.style import NAME_COLORS, name_color

    room = tmp_path / "room.toml"
    room.write_text(ROOM_TOML)
    out = tmp_path / "out"
    run = ["bench", "run", str(room), "--drive", "--workers", "0", "--out", str(out), "--json"]
    assert main([*run, "--methods", "carrot", "--grid", "gain=2,4"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["episodes"] == 2 and report["statuses"] == {"reached": 2}
    summary = tmp_path / "summary"
    assert main(["bench", "summarize", str(out), "--out", str(summary), "--json"]) == 0
    done = json.loads(capsys.readouterr().out)
    assert [g["label"] for g in done["groups"]] == ["Carrot gain=2", "Carrot gain=4"]
    assert sorted(done["files"]) == [
        "csv",
        "gallery_carrot_gain_2",  # its episodes replayed: the controller driven again
        "gallery_carrot_gain_4",
        "html",
        "json",
        "rates",
        "time_to_goal",
    ]
    assert all(Path(f).stat().st_size > 0 for f in done["files"].values())
    # a colour of its own, the same in every figure; the built-ins keep theirs
    assert (
        controller_color("carrot") == name_color("carrot")
        and controller_color("carrot") in NAME_COLORS
    )
    assert (
        controller_color("iapf"),
        controller_color("apf"),
        controller_color("dwa"),
        controller_color("rpp"),
    ) == (
        "#1f5fb4",
        "#d62728",
        "#ff7f00",
        "#33a02c",
    )


def test_a_registered_planner_takes_the_robots_parameters(registered, capsys):
    from iapf.cli import main

    cmd = ["plan", "--scenario", "wall", "--method", "straight", "--json"]
    assert main([*cmd, "--set", "robot.radius=0.2", "--set", "robot.step=0.1"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert (out["method"], out["status"]) == ("straight", "collided")
    # a robot parameter the planner does not use draws the warning, not a KeyError
    register_planner(replace(STRAIGHT, name="straight_radius", robot_parameters=("radius",)))
    try:
        cmd[4] = "straight_radius"
        assert main([*cmd, "--set", "robot.step=0.1"]) == 1
        err = capsys.readouterr().err
        assert "--method straight_radius does not use robot.step (--set)" in err
    finally:
        unregister_planner("straight_radius")


def test_a_registered_planner_runs_in_the_experiments_and_their_figures(
    registered, tmp_path, capsys
):
    from iapf.cli import main

    out, summary = tmp_path / "out", tmp_path / "summary"
    run = ["bench", "run", "builtin:wall,u-trap", "--workers", "0", "--out", str(out), "--json"]
    assert main([*run, "--methods", "straight,apf", "--grid", "robot.radius=0.2,0.3"]) == 0
    assert json.loads(capsys.readouterr().out)["episodes"] == 8
    assert main(["bench", "summarize", str(out), "--out", str(summary), "--json"]) == 0
    labels = [g["label"] for g in json.loads(capsys.readouterr().out)["groups"]]
    assert labels == [
        "Straight robot.radius=0.2",
        "Straight robot.radius=0.3",
        "Classic APF robot.radius=0.2",
        "Classic APF robot.radius=0.3",
    ]
    assert (summary / "report.html").stat().st_size > 0


def test_the_default_methods_come_from_the_registries(registered, carrot):
    from iapf.experiments import Design

    assert Design(("builtin:wall",)).methods == ("apf", "iapf", "straight")
    assert Design(("builtin:wall",), drive=True).methods == ("iapf", "apf", "dwa", "rpp", "carrot")


@pytest.mark.parametrize("name", every_search())
def test_every_search_is_a_planner_of_the_online_loop(registered, name, tmp_path, capsys):
    from iapf import drive
    from iapf.cli import main
    from iapf.online import OnlineScenario
    from iapf.online.planning import PlanningConfig
    from iapf.world.shapes import ShapeWorld

    room = ShapeWorld((8.0, 5.0), rectangles=[(3.5, 0.0, 4.5, 3.5)])
    sc = OnlineScenario("wall", room, room, (1.5, 1.0, 0.0), (6.5, 1.0))
    res = drive(sc, "rpp", planning=PlanningConfig(planner=name), time_limit=60.0)
    ref = drive(sc, "rpp", planning=PlanningConfig(planner="astar"), time_limit=60.0)
    assert res.status.value == "reached" and len(res.plans) >= 1
    first, first_ref = res.plans[0][1], ref.plans[0][1]
    length = lambda p: float(np.sum(np.hypot(*np.diff(p, axis=0).T)))  # noqa: E731
    # both optimal on the grid; the ends of a path are moved from cell centres onto the start
    # and the goal, so two optimal routes differ by at most a cell diagonal at each end
    assert length(first) == pytest.approx(length(first_ref), abs=2 * 0.1 * math.sqrt(2))
    toml = tmp_path / "wall.toml"
    toml.write_text(
        "[world]\nsize = [8.0, 5.0]\nrectangles = [[3.5, 0.0, 4.5, 3.5]]\n"
        "[task]\nstart = [1.5, 1.0]\ngoal = [6.5, 1.0]\n"
    )
    cmd = ["drive", "--scenario", str(toml), "--controller", "rpp", "--json"]
    assert main([*cmd, "--set", f'planning.planner="{name}"']) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "reached"
    with pytest.raises(ParameterError, match=r"planning.planner must be one of \('astar', 'jps'"):
        PlanningConfig(planner="bfs")
