"""Truth and belief apart: no robot-side module imports the truth (by import inspection)."""

import ast
import sys
from pathlib import Path

import iapf.online

ONLINE = Path(iapf.online.__file__).parent
ROBOT_SIDE = [
    "navigator",
    "belief",
    "planning",
    "messages",
    "robot",
    "result",
    "core_robot",
    "safety",
    "orca",  # shared by the truth's people and the robot's controller: it imports neither
    "tracking",
    "assignment",
    "footprint",
    *(f"controllers.{p.stem}" for p in (ONLINE / "controllers").glob("*.py")),
]
TRUTH_SIDE = {
    "sim",
    "laser",
    "raycast",
    "pedestrians",
    "scenarios",
    "scenario_toml",
    "sources",
    "drive",
    "bag",
    "core_world",
    "crowdnav",
    "sweep",
    "presets",
}
# through core_robot only
CORE_ALLOWED = (
    "iapf.nrtfree",
    "iapf.search.astar",
    "iapf.search.jps",
    "iapf.search.registry",
    "iapf.plugins",
    "iapf.field.forces",
    "iapf.world.grid",
    "iapf.world.gridworld",
    "iapf.errors",
)


def _imports(module: str) -> set[str]:
    """Modules imported by ``iapf.online.<module>``, as dotted names."""
    path = ONLINE / (module.replace(".", "/") + ".py")
    package = ["iapf", "online", *module.split(".")[:-1]]
    if path.name == "__init__.py":
        package.append(module.split(".")[-1])
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            name = ".".join([*base, *(node.module.split(".") if node.module else [])])
            out.add(name)
            out.update(f"{name}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


def _closure(start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        for name in _imports(m):
            if name.startswith("iapf.online."):
                rest = name[len("iapf.online.") :]
                for cand in (rest, rest.rsplit(".", 1)[0]):
                    if (ONLINE / (cand.replace(".", "/") + ".py")).exists():
                        todo.append(cand)
                        break
                    if (ONLINE / cand.replace(".", "/") / "__init__.py").exists():
                        todo.append(f"{cand}.__init__" if "." not in cand else cand)
                        break
    return seen


def test_the_robot_side_never_reaches_the_truth():
    for module in ROBOT_SIDE:
        reached = _closure(module)
        assert not reached & TRUTH_SIDE, (module, reached & TRUTH_SIDE)
        for m in reached:
            for name in _imports(m):
                if name.startswith("iapf.") and not name.startswith("iapf.online"):
                    allowed = any(name == a or name.startswith(a + ".") for a in CORE_ALLOWED)
                    assert m == "core_robot" and allowed, (m, name)


def test_the_check_would_catch_a_controller_that_imports_the_simulator(tmp_path, monkeypatch):
    fake = tmp_path / "controllers"
    fake.mkdir()
    (fake / "cheat.py").write_text("from ..sim import Truth\n")
    monkeypatch.setattr(sys.modules[__name__], "ONLINE", tmp_path)
    (tmp_path / "sim.py").write_text("")
    assert "sim" in _closure("controllers.cheat")
