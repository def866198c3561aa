"""The package's import graph has no cycle: module-level and function-level imports count (issue 30).

A function-level import hides a cycle from Python's start-up but not from a reader: the two modules still depend
on each other. The graph is read from the source with ``ast``, so it is the same whatever was imported first.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "hybridplan"


def _module(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module(p): p for p in PKG.rglob("*.py")}


def _targets(node, package: str) -> list[str]:
    """The package's modules an import statement loads (``from . import x`` loads ``x``, not the package)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names if a.name in MODULES]
    base = package.split(".")[: len(package.split(".")) - node.level + 1] if node.level else []
    target = ".".join(base + ([node.module] if node.module else []))
    subs = [f"{target}.{a.name}" for a in node.names if f"{target}.{a.name}" in MODULES]
    if subs and len(subs) == len(node.names):
        return subs
    return ([target] if target in MODULES else []) + subs


def _type_checking(test) -> bool:
    """``if TYPE_CHECKING:`` (or ``typing.TYPE_CHECKING``): imports for annotations only, never run."""
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def import_graph() -> dict[str, set[str]]:
    """Module -> the package's modules it imports anywhere in its source (annotation-only imports aside)."""
    graph = {}
    for name, path in MODULES.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        tree = ast.parse(path.read_text())
        typing_only = {id(n) for block in ast.walk(tree) if isinstance(block, ast.If) and _type_checking(block.test)
                       for stmt in block.body for n in ast.walk(stmt)}
        graph[name] = {t for node in ast.walk(tree) if isinstance(node, (ast.Import, ast.ImportFrom))
                       and id(node) not in typing_only for t in _targets(node, package) if t != name}
    return graph


def cycles(graph) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm, iteratively)."""
    index, low, on_stack, stack, out = {}, {}, set(), [], []
    counter = 0
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            v, children = work[-1]
            for w in children:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))
    return out


def test_the_cycle_finder_finds_a_cycle_and_nothing_else():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set(), "c": {"b"}}) == []


def test_the_graph_sees_function_level_and_relative_imports():
    graph = import_graph()
    assert "hybridplan.world.grid" in graph["hybridplan.world.scene"]          # from .grid import ...
    assert "hybridplan.planners.registry" in graph["hybridplan.planners"]      # the package's own __init__
    assert "hybridplan.world.raster" in graph["hybridplan.world.shapes"]        # from . import raster


def test_the_package_has_no_import_cycle():
    found = cycles(import_graph())
    assert not found, f"import cycles (function-level imports included): {found}"


def test_no_module_but_the_vehicles_compares_a_vehicle_model_name():
    """A vehicle knows what it can do (``can_turn_in_place``, ``max_curvature``, ``reverse``, its serialisations):
    nothing else branches on ``model == "ackermann"``."""
    from hybridplan.world.vehicle import MODELS

    found = []
    for name, path in MODULES.items():
        if name == "hybridplan.world.vehicle":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Compare):
                sides = [node.left, *node.comparators]
                names = [s for s in sides if isinstance(s, ast.Constant) and s.value in MODELS]
                model = [s for s in sides if isinstance(s, ast.Attribute) and s.attr == "model"]
                if names and model:
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert not found, found


@pytest.mark.parametrize("data", [
    {"model": "ackermann", "wheelbase": 2.5, "max_steer_deg": 35, "reverse": True, "length": 4.0, "width": 1.8,
     "rear_overhang": 0.9},
    {"model": "ackermann", "min_turning_radius": 3.0},
    {"model": "diff-drive", "footprint": [[-0.3, -0.2], [0.5, -0.2], [0.5, 0.2], [-0.3, 0.2]]},
    {},
])
def test_a_vehicle_written_for_a_scene_file_reads_back_the_same(data):
    from hybridplan.world.vehicle import Vehicle

    v = Vehicle.from_dict(data, radius=0.4)
    assert Vehicle.from_dict(v.to_scene_dict() or {}, radius=0.4) == v
