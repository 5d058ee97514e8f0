"""The package's layers (docs/architecture.md): no import goes up, sideways or in a circle.

Every ``import`` of every module of ``src/iapf`` is read from its source (also the imports
inside functions and under ``TYPE_CHECKING``), so the test needs nothing imported. A module
may import its own layer and the layers of a lower rank; two layers of the same rank may not
import each other. The compatibility aliases (old module names) are not part of any layer:
no module of the package may import them but the front (``iapf/__init__.py``), which keeps
them attributes of the package as they were.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
ALIAS_MARK = '"""Kept for compatibility:'

# (layer, rank, module prefixes); a module belongs to the layer of its longest prefix
LAYERS: list[tuple[str, int, tuple[str, ...]]] = [
    ("foundation", 0, ("iapf.errors", "iapf.checks", "iapf.limits", "iapf.nrtfree", "iapf.status")),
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


def is_alias(path: Path) -> bool:
    return path.read_text(encoding="utf-8").startswith(ALIAS_MARK)


MODULES = {module_name(p): p for p in sorted((SRC / "iapf").rglob("*.py"))}
ALIASES = {m for m, p in MODULES.items() if is_alias(p)}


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


GRAPH = {m: imports_of(m) for m in MODULES if m not in ALIASES}


def test_the_aliases_are_the_old_names() -> None:
    assert {"iapf.walk", "iapf.packed", "iapf.astar", "iapf.fields"} <= ALIASES


@pytest.mark.parametrize("module", sorted(GRAPH))
def test_imports_follow_the_layers(module: str) -> None:
    layer, rank = layer_of(module)
    wrong = []
    for target in sorted(GRAPH[module]):
        if target in ALIASES:
            if module == "iapf":
                continue  # the front imports them so that they stay attributes of the package
            wrong.append(f"{target} (an alias kept for old code: import the module it names)")
            continue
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
