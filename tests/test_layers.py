"""The package's layers (docs/architecture.md): no import goes up, sideways or in a circle.

Every ``import`` of every module of ``src/iapf`` is read from its source (also the imports
inside functions and under ``TYPE_CHECKING``), so the test needs nothing imported. A module
may import its own layer and the layers of a lower rank; two layers of the same rank may not
import each other. And every module is what its name says: ``import iapf.search.astar``
gives that module, not a function of the same name that its package binds.
"""

from __future__ import annotations

import ast
import importlib
import types
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"

# (layer, rank, module prefixes); a module belongs to the layer of its longest prefix
LAYERS: list[tuple[str, int, tuple[str, ...]]] = [
    (
        "foundation",
        0,
        (
            "iapf.errors",
            "iapf.checks",
            "iapf.limits",
            "iapf.nrtfree",
            "iapf.plugins",
            "iapf.status",
        ),
    ),
    ("world", 1, ("iapf.world",)),
    ("search", 1, ("iapf.search",)),
    ("field", 2, ("iapf.field",)),
    ("planning", 3, ("iapf.scenario", "iapf.metrics", "iapf.result", "iapf.planners")),
    ("problems", 4, ("iapf.scenarios", "iapf.warmup")),
    ("io", 5, ("iapf.io",)),
    ("online", 6, ("iapf.online",)),
    ("front", 7, ("iapf",)),  # iapf/__init__.py, the public surface
    ("experiments", 8, ("iapf.experiments",)),
    ("plots", 9, ("iapf.plots",)),
    ("cli", 10, ("iapf.cli",)),
]


def module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {module_name(p): p for p in sorted((SRC / "iapf").rglob("*.py"))}


def layer_of(module: str) -> tuple[str, int]:
    best: tuple[str, int, int] | None = None
    for name, rank, prefixes in LAYERS:
        for prefix in prefixes:
            exact = prefix == "iapf"  # the front is the package module alone
            if (
                (module == prefix)
                if exact
                else (module == prefix or module.startswith(prefix + "."))
            ):
                if best is None or len(prefix) > best[2]:
                    best = (name, rank, len(prefix))
    if best is None:
        raise AssertionError(f"{module} belongs to no layer: add it to LAYERS and the docs")
    return best[0], best[1]


def imports_of(module: str) -> set[str]:
    """The iapf modules that ``module`` imports (a name imported from a package counts as
    its submodule when there is one)."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "iapf"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "iapf":
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                found.add(sub if sub in MODULES else target)
    found.discard(module)
    return found


GRAPH = {m: imports_of(m) for m in MODULES}


@pytest.mark.parametrize("module", sorted(GRAPH))
def test_imports_follow_the_layers(module: str) -> None:
    layer, rank = layer_of(module)
    wrong = []
    for target in sorted(GRAPH[module]):
        if target not in MODULES:
            continue
        t_layer, t_rank = layer_of(target)
        if t_layer != layer and t_rank >= rank:
            wrong.append(f"{target} (layer {t_layer}, rank {t_rank})")
    assert not wrong, f"{module} (layer {layer}, rank {rank}) imports " + ", ".join(wrong)


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in graph:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return found


def test_no_import_cycle() -> None:
    # a package importing its own submodules is how packages work: those edges are left out
    graph = {
        m: {t for t in ts if not (MODULES[m].name == "__init__.py" and t.startswith(m + "."))}
        for m, ts in GRAPH.items()
    }
    assert _cycles(graph) == []


def test_a_wrong_import_is_caught() -> None:
    assert _cycles({"a": {"b"}, "b": {"a"}}) == [["a", "b"]]
    assert layer_of("iapf.world.shapes") == ("world", 1)
    assert layer_of("iapf") == ("front", 7)
    assert layer_of("iapf.search.jps")[1] == layer_of("iapf.world.grid")[1]  # no side-imports


@pytest.mark.parametrize("module", sorted(m for m in MODULES if not m.endswith("__main__")))
def test_a_module_name_gives_the_module(module: str) -> None:
    # ``import a.b as m`` reads attribute b of package a: a package that binds a function of
    # the same name as a submodule (from .astar import astar) would hand out the function
    scope: dict[str, object] = {}
    exec(f"import {module} as found", scope)
    found = scope["found"]
    assert isinstance(found, types.ModuleType) and found.__name__ == module, found
    assert importlib.import_module(module) is found


def test_the_flat_names_of_0_1_are_gone() -> None:
    for old in ("iapf.walk", "iapf.packed", "iapf.gridworld", "iapf.io.limits"):
        assert old not in MODULES
        with pytest.raises(ModuleNotFoundError):
            importlib.import_module(old)
