"""The layout shows the design: the guide's tree (docs/guide.md) is the package's, modules stay small, none reads another's privates."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PKG = ROOT / "hybridplan"
MODULES = sorted(p for p in PKG.rglob("*.py") if "__pycache__" not in p.parts)


def _readme_tree() -> str:
    text = (ROOT / "docs" / "guide.md").read_text()
    blocks = re.findall(r"```\n(hybridplan/\n.*?)```", text, flags=re.S)
    assert len(blocks) == 1, "the guide (docs/guide.md) has one package tree, starting with 'hybridplan/'"
    return blocks[0]


def test_the_readme_tree_names_every_module_and_nothing_else():
    tree = _readme_tree()
    named = set()
    current = None
    for line in tree.splitlines()[1:]:
        m = re.match(r"  (\w+)(/|\.py)\s", line + " ")
        if m:
            current = m.group(1) if m.group(2) == "/" else None
            if m.group(2) == ".py":
                named.add(f"{m.group(1)}.py")
        if current:
            for f in re.findall(r"([\w/]+)\.py", line):  # "criteria/fusion.py": a nested subpackage
                named.add(f"{current}/{f}.py")
    actual = {str(p.relative_to(PKG)) for p in MODULES if p.name != "__init__.py" or p.parent == PKG}
    assert named == actual, f"the guide lacks {sorted(actual - named)}; names missing files {sorted(named - actual)}"


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PKG)))
def test_no_library_file_is_over_500_lines(path):
    assert len(path.read_text().splitlines()) <= 500


def private_reads(source: str) -> list[str]:
    """Where ``source`` imports a private name from a hybridplan module or reads ``module._name``."""
    tree = ast.parse(source)
    found, modules = [], set()  # modules: local names bound to hybridplan modules
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("hybridplan")):
            for a in node.names:
                if a.name.startswith("_") and not a.name.startswith("__"):
                    found.append(f"line {node.lineno}: imports {a.name} from {node.module or '.'}")
                modules.add(a.asname or a.name)
        elif isinstance(node, ast.Import):
            modules.update((a.asname or a.name).split(".")[0] for a in node.names if a.name.startswith("hybridplan"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in modules \
                and node.attr.startswith("_") and not node.attr.startswith("__"):
            found.append(f"line {node.lineno}: reads {node.value.id}.{node.attr}")
    return found


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PKG)))
def test_no_module_reads_another_modules_private_names(path):
    assert private_reads(path.read_text()) == []


def test_the_private_name_check_finds_both_kinds():
    bad = "from .grid_search import _unflatten, astar\nfrom . import grid_search\nx = grid_search._local\ny = astar.__doc__\n"
    assert private_reads(bad) == ["line 1: imports _unflatten from grid_search", "line 3: reads grid_search._local"]


def test_the_readme_example_runs_and_says_what_its_comment_says(capsys):
    """The README's one Python example: the car parks, on a feasible path."""
    text = (ROOT / "README.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    exec(compile(code, "README.md", "exec"), {})
    assert capsys.readouterr().out.split()[0::2] == ["True", "True"]
