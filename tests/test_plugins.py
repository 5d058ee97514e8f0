"""Plugins of other packages (iapf.plugins): entry points that fill the registries.

A small package is written here, installed with pip into a folder of its own and put on the
path of a fresh ``iapf`` process, which then drives with its controller, from the command
line and in an experiment's worker process. Loading is lazy and once; a broken plugin is
one error line naming it.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from iapf.errors import PluginError
from iapf.plugins import Registry, entry_points

PLUGIN = '''
"""A controller and a planner of another package: steer at a carrot on the plan."""

import math
from dataclasses import dataclass

import numpy as np

from iapf.online.controllers import ControllerPlugin
from iapf.online.controllers.base import configure
from iapf.online.messages import Command, Twist


@dataclass(frozen=True)
class CarrotParams:
    lookahead: float = 0.6
    gain: float = 2.0
    speed: float = 0.6


class Carrot:
    name = "carrot"

    def __init__(self, robot, dt, params):
        self.robot, self.params = robot, params
        self.reset()

    def reset(self):
        self.path, self.target = np.empty((0, 2)), None

    def set_plan(self, path):
        self.path = np.asarray(path, dtype=np.float64).reshape(-1, 2)

    def compute_velocity_commands(self, pose, velocity, scan, tracks=None):
        if len(self.path) == 0:
            return Command(Twist())
        d = np.hypot(*(self.path - pose[:2]).T)
        i = int(np.argmin(d))
        ahead = np.nonzero(d[i:] >= self.params.lookahead)[0]
        self.target = self.path[i + ahead[0] if len(ahead) else -1]
        bearing = math.atan2(self.target[1] - pose[1], self.target[0] - pose[0])
        error = math.remainder(bearing - pose[2], math.tau)
        omega = max(-self.robot.omega_max, min(self.robot.omega_max, self.params.gain * error))
        v = min(self.params.speed, self.robot.v_max) * max(0.0, math.cos(error))
        return Command(Twist(v, 0.0, omega))


def make_carrot(robot, dt, overrides):
    return Carrot(robot, dt, configure(CarrotParams(), overrides, "carrot"))


CARROT = ControllerPlugin("carrot", make_carrot, "Carrot", "steer at a carrot on the plan")


def register_straight():
    from iapf.field.config import APFConfig
    from iapf.field.simulate import Trajectory
    from iapf.planners import Planner, register_planner
    from iapf.status import Status

    def run(sc, cfg, grids=None):
        path = np.array([sc.start, sc.goal], dtype=np.float64)
        status = Status.REACHED
        if sc.world.segment_clearance(path[0], path[1]) <= sc.robot.radius:
            status, path = Status.COLLIDED, path[:1]
        empty = np.empty((0, 2))
        return Trajectory(status, path, empty, 0, (), None, np.zeros((len(path) - 1, 2)))

    register_planner(Planner("straight", "Straight", APFConfig, run, "straight at the goal"))


def register_octile():
    from iapf.search.astar import astar
    from iapf.search.registry import register_search

    def octile(occupied, start, goal, *, heuristic="octile"):
        return astar(occupied, start, goal, heuristic="octile")

    register_search("octile", octile)
'''

PYPROJECT = """
[build-system]
requires = ["setuptools>=61"]
build-backend = "setuptools.build_meta"

[project]
name = "iapf-carrot"
version = "0.1"

[project.entry-points."iapf.controllers"]
carrot = "iapf_carrot:CARROT"

[project.entry-points."iapf.planners"]
straight = "iapf_carrot:register_straight"

[project.entry-points."iapf.searches"]
octile = "iapf_carrot:register_octile"
"""

ROOM = "[world]\nsize = [6.0, 4.0]\n[task]\nstart = [1.0, 2.0]\ngoal = [5.0, 2.0]\n"


def write_dist(
    folder: Path, name: str, groups: dict[str, dict[str, str]], module: str = ""
) -> Path:
    """An installed distribution as pip leaves it: ``name.dist-info`` with its entry
    points (and a module ``name.py`` when given)."""
    info = folder / f"{name}-0.1.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    lines = [
        f"[{group}]\n" + "".join(f"{k} = {v}\n" for k, v in eps.items())
        for group, eps in groups.items()
    ]
    (info / "entry_points.txt").write_text("\n".join(lines))
    if module:
        (folder / f"{name}.py").write_text(module)
    return folder


def iapf(commands: list[list[str]], path: Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    """The ``iapf`` command lines ``commands`` one after the other in one fresh process
    (one start of the interpreter) with ``path`` first on its path; each exit status is
    printed on stderr, ``exit N``."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(path), env.get("PYTHONPATH")) if p)
    script = (
        "import sys\nfrom iapf.cli import main\n"
        f"for argv in {commands!r}:\n    print('exit', main(argv), file=sys.stderr)\n"
    )
    return subprocess.run(
        [sys.executable, "-c", script],
        env=env,
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
    )


# --- the loader ----------------------------------------------------------------------------


def test_a_group_is_loaded_once_on_the_first_read(tmp_path, monkeypatch):
    calls = tmp_path / "calls.txt"
    module = (
        f"def register():\n    open({str(calls)!r}, 'a').write('x')\n    REGISTRY.add('b', 2)\n"
    )
    write_dist(tmp_path, "iapf_demo", {"iapf.test-demo": {"b": "iapf_demo:register"}}, module)
    monkeypatch.syspath_prepend(str(tmp_path))
    assert [ep.name for ep in entry_points("iapf.test-demo")] == ["b"]
    registry: Registry[int] = Registry("iapf.test-demo", "demo")
    import iapf_demo  # type: ignore[import-not-found]

    iapf_demo.REGISTRY = registry
    registry.add("a", 1)
    assert not calls.exists()  # registering reads nothing
    assert dict(registry) == {"a": 1, "b": 2} and list(registry) == ["a", "b"]
    assert registry["b"] == 2 and len(registry) == 2
    assert calls.read_text() == "x"  # once


def test_an_entry_point_may_name_the_entry_itself(tmp_path, monkeypatch):
    module = "ENTRY = ('an entry', 3)\nNOT_ONE = 42\n"
    write_dist(tmp_path, "iapf_entry", {"iapf.test-entry": {"e": "iapf_entry:ENTRY"}}, module)
    monkeypatch.syspath_prepend(str(tmp_path))
    registry: Registry[tuple[str, int]] = Registry("iapf.test-entry", "entry")
    registry.accepts = lambda obj: isinstance(obj, tuple)
    registry.register = lambda obj: registry.add("e", obj)
    assert dict(registry) == {"e": ("an entry", 3)}


@pytest.mark.parametrize(
    ("value", "module", "why"),
    [
        ("iapf_broken_a:register", None, "ModuleNotFoundError: No module named 'iapf_broken_a'"),
        (
            "iapf_broken_b:register",
            "def register():\n    raise RuntimeError('no licence')\n",
            "RuntimeError: no licence",
        ),
        ("iapf_broken_c:NOT_ONE", "NOT_ONE = 42\n", "it names a int, not a function that"),
    ],
)
def test_a_broken_plugin_is_one_error_naming_it(tmp_path, monkeypatch, value, module, why):
    name = value.split(":")[0]
    write_dist(tmp_path, name, {f"iapf.test-{name}": {"bad": value}}, module or "")
    monkeypatch.syspath_prepend(str(tmp_path))
    registry: Registry[int] = Registry(f"iapf.test-{name}", "controller")
    registry.add("fine", 1)
    start = f"the controller plugin 'bad' ({value}, entry-point group iapf.test-{name}) failed"
    for _ in range(2):  # every read, until it is fixed
        with pytest.raises(PluginError, match="^" + start.replace("(", r"\(").replace(")", r"\)")):
            list(registry)
    with pytest.raises(PluginError) as info:
        registry["fine"]
    assert why in str(info.value) and "\n" not in str(info.value)


# --- a package installed with pip ------------------------------------------------------------


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """The package ``iapf-carrot`` built and installed by pip into a folder of its own."""
    if importlib.util.find_spec("pip") is None or importlib.util.find_spec("setuptools") is None:
        pytest.skip("pip and setuptools are needed to build and install the plugin package")
    root = tmp_path_factory.mktemp("plugin")
    source = root / "iapf-carrot"
    (source / "iapf_carrot").mkdir(parents=True)
    (source / "pyproject.toml").write_text(textwrap.dedent(PYPROJECT))
    (source / "iapf_carrot" / "__init__.py").write_text(PLUGIN)
    target = root / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-index"]
        + ["--no-build-isolation", "--target", str(target), str(source)],
        check=True,
        capture_output=True,
        timeout=300,
    )
    (root / "room.toml").write_text(ROOM)
    return target


def test_an_installed_plugin_drives_from_the_command_line(installed):
    drive = ["drive", "--scenario", "room.toml", "--controller", "carrot", "--json"]
    drive += ["--set", 'planning.planner="octile"']  # the plugin's search plans the drive
    run = ["bench", "run", "room.toml", "--drive", "--methods", "carrot", "--workers", "0"]
    run += ["--grid", "gain=2,3", "--out", "runs", "--json"]
    plan = ["plan", "--scenario", "wall", "--method", "straight", "--json"]
    plan += ["--set", "robot.radius=0.2", "--set", 'global_planner="octile"']
    done = iapf([drive, run, plan], installed, installed.parent)
    # (a first run may also say that it compiles the kernels)
    assert [line for line in done.stderr.splitlines() if "error" in line or "exit" in line] == [
        "exit 0",
        "exit 0",
        "exit 1",  # straight into the wall
    ], done.stderr
    first, second, third = (json.loads(line) for line in done.stdout.splitlines())
    assert (first["controller"], first["status"]) == ("carrot", "reached")
    assert second["episodes"] == 2 and second["statuses"] == {"reached": 2}
    assert (third["method"], third["status"]) == ("straight", "collided")


def test_a_broken_installed_plugin_is_one_error_line_of_the_command_line(tmp_path):
    site = tmp_path / "site"
    broken = write_dist(site, "iapf_gone", {"iapf.controllers": {"gone": "iapf_gone:X"}})
    done = iapf([["drive", "--scenario", "indoor-box", "--controller", "gone"]], broken, tmp_path)
    assert done.stdout == ""
    assert done.stderr == (
        "iapf: error: the controller plugin 'gone' (iapf_gone:X, entry-point group "
        "iapf.controllers) failed to load: ModuleNotFoundError: No module named 'iapf_gone'\n"
        "exit 2\n"
    )
