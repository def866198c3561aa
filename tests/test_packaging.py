"""The package declares what it imports, ships its scenes, and works installed from its wheel."""

from __future__ import annotations

import ast
import os
import re
import importlib.util
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from hybridplan.exceptions import MissingDependencyError
from hybridplan.optional import EXTRAS, require

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "hybridplan"
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
# distribution name -> the module it installs, where they differ
MODULE_OF = {"pyyaml": "yaml", "pillow": "PIL", "ipython": "IPython", "scikit-image": "skimage"}


def _module(requirement: str) -> str | None:
    name = re.match(r"[A-Za-z0-9_.-]+", requirement).group(0).lower()
    return None if name == "hybridplan" else MODULE_OF.get(name, name.replace("-", "_"))


CORE = {_module(r) for r in PROJECT["dependencies"]}
OPTIONAL = {extra: {m for r in reqs if (m := _module(r))} for extra, reqs in PROJECT["optional-dependencies"].items()}


def _imports():
    """(file, line, top-level module, at module level?) of every import of another distribution."""
    local = set(sys.stdlib_module_names) | {"hybridplan"}
    for path in sorted(PKG.rglob("*.py")):
        tree = ast.parse(path.read_text())
        top_level = {id(n) for n in tree.body}
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names = [node.module]
            else:
                continue
            for name in names:
                top = name.split(".")[0]
                if top not in local:
                    yield path.relative_to(ROOT), node.lineno, top, id(node) in top_level


def test_every_import_is_a_core_dependency_and_extras_come_through_require():
    wrong = [f"{f}:{line}: {mod}" for f, line, mod, _ in _imports() if mod not in CORE]
    assert not wrong, ("imports of undeclared or optional modules (optional ones go through "
                       f"hybridplan.optional.require): {wrong}")


def test_every_required_module_is_declared_by_its_extra():
    for path in sorted(PKG.rglob("*.py")):
        if path.name == "optional.py":
            continue  # its doctest requires a stand-in module
        for module, extra in re.findall(r"require\(\s*\"([\w.]+)\",\s*\"(\w+)\"", path.read_text()):
            assert extra in OPTIONAL, f"{path}: no extra {extra!r} in pyproject.toml"
            assert module.split(".")[0] in OPTIONAL[extra], f"{path}: {module} is not in [{extra}]"
            assert module.split(".")[0] in EXTRAS[extra], f"{path}: optional.EXTRAS[{extra!r}] lacks {module}"


def test_all_brings_every_extra_a_user_needs():
    assert {"ompl", "sweep", "notebooks"} <= set(OPTIONAL)
    assert re.search(r"hybridplan\[ompl,sweep,notebooks\]", " ".join(PROJECT["optional-dependencies"]["all"]))


def test_the_set_up_compiles_every_registered_kernel_warm_up():
    # dev.py compiles the kernels once before the tests and notebooks start; a warm-up it does not name would be
    # compiled by every test worker and notebook kernel at once instead
    import hybridplan.planners  # noqa: F401  (registers the warm-ups)
    from hybridplan.planners.warmup import registered_warmups

    spec = importlib.util.spec_from_file_location("dev", ROOT / "dev.py")
    dev = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(dev)
    named = set(re.findall(r'"([a-z ]+)"', " ".join(dev.KERNEL_JOBS)))
    assert set(registered_warmups()) <= named, set(registered_warmups()) - named


def test_the_wheel_lists_every_subpackage_and_the_data():
    setuptools = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    found = {".".join(p.relative_to(ROOT).parts[:-1]) for p in PKG.rglob("__init__.py")}
    assert found | {"hybridplan.data", "hybridplan.data.maps"} == set(setuptools["packages"])
    shipped = {p.suffix for p in (ROOT / "data").rglob("*") if p.is_file()}
    globs = {g.lstrip("*") for gs in setuptools["package-data"].values() for g in gs}
    assert shipped <= globs, f"data/ has files of kinds the wheel leaves out: {shipped - globs}"


def test_a_missing_extra_is_named(monkeypatch):
    monkeypatch.setitem(sys.modules, "ompl", None)  # import of ompl now fails, as without the extra
    monkeypatch.setitem(sys.modules, "ompl.base", None)
    with pytest.raises(MissingDependencyError, match=r"pip install 'hybridplan\[ompl\]'"):
        require("ompl.base", "ompl", "RRT")


def test_the_command_line_names_a_missing_extra_in_one_line(tmp_path):
    code = ("import sys; sys.modules['ompl'] = sys.modules['ompl.base'] = None\n"
            "from hybridplan.cli import main\n"
            "sys.exit(main(['plan', 'patrol-100x50', '--planner', 'rrt']))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert r.returncode == 2 and r.stdout == "", r.stderr
    assert r.stderr.strip().splitlines() == [
        "hybridplan: error: the OMPL planner 'rrt' needs ompl, which is not installed: pip install 'hybridplan[ompl]'"]


def test_a_shipped_scene_is_named_without_a_path_and_listed(tmp_path):
    exe = Path(sys.executable).with_name("hybridplan")
    r = subprocess.run([exe, "scenes", "--json"], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "patrol-100x50" in r.stdout and "dynamic-12m" in r.stdout
    r = subprocess.run([exe, "plan", "no-such-scene"], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert r.returncode == 2 and "no shipped scene of that name" in r.stderr


RUN = dict(capture_output=True, text=True, timeout=1200)
needs_wheel = pytest.mark.skipif(os.environ.get("HYBRIDPLAN_SKIP_WHEEL") == "1", reason="HYBRIDPLAN_SKIP_WHEEL=1")


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """The package's wheel, built from a copy of what it is built from.

    setuptools writes its build/ and hybridplan.egg-info into the tree it builds, and an egg-info in the
    checkout, read by the other tests' processes there, is stale metadata.
    """
    tmp = tmp_path_factory.mktemp("wheel")
    source = tmp / "source"
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, source / name)
    for name in ("hybridplan", "data"):
        shutil.copytree(ROOT / name, source / name, ignore=shutil.ignore_patterns("__pycache__"))
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w",
                        tmp / "dist", source], **RUN)
    assert r.returncode == 0, r.stderr
    return next((tmp / "dist").glob("hybridplan-*.whl"))


def _venv_with(wheel, extras: str, venv: Path, compile_bytecode=False) -> Path:
    """A fresh venv with the wheel and ``extras`` installed from the pins; returns its python."""
    # uv (environment.txt pins it; dev.py installs with it, so its cache holds every pinned wheel) where it is
    # there, else pip: either resolves the wheel's declared requirements and extras against the pins
    uv = importlib.util.find_spec("uv") is not None
    # with uv the venv needs no pip of its own (ensurepip takes 8 s)
    assert subprocess.run([sys.executable, "-m", "venv", *(["--without-pip"] if uv else []), venv],
                          **RUN).returncode == 0
    py = venv / "bin" / "python"
    if uv:
        installer = [sys.executable, "-m", "uv", "pip", "install", "--python", py, "-q"]
        installer += ["--compile-bytecode"] if compile_bytecode else []   # uv compiles nothing unless asked
    else:
        installer = [py, "-m", "pip", "install", "-q", "--disable-pip-version-check"]
        installer += [] if compile_bytecode else ["--no-compile"]
    r = subprocess.run([*installer, f"{wheel}[{extras}]", "-c", ROOT / "environment.txt"], **RUN)
    assert r.returncode == 0, r.stderr
    return py


@needs_wheel
def test_the_all_environment_is_under_a_gigabyte(wheel, tmp_path):
    # what a user gets from pip install 'hybridplan[all]' (pip compiles the bytecode, so this does too)
    py = _venv_with(wheel, "all", tmp_path / "venv", compile_bytecode=True)
    size = sum(f.stat().st_size for f in (tmp_path / "venv").rglob("*") if f.is_file() and not f.is_symlink())
    assert size < 1e9, f"the [all] environment takes {size / 1e6:.0f} MB"
    r = subprocess.run([py, "-c", "import hybridplan, ompl, dask, papermill, jupyterlab, ipywidgets"], **RUN)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([py, "-c", "import pyarrow"], **RUN)
    assert r.returncode != 0, "pyarrow (the parquet extra) came with [all]"


@needs_wheel
def test_the_wheel_installs_from_the_pins_and_runs_outside_the_checkout(wheel, tmp_path):
    # install the wheel with the OMPL extra into a fresh venv (pins as constraints) and use it
    # from a folder that is not the checkout, so nothing can come from data/ or the source tree
    run = RUN
    venv = tmp_path / "venv"
    py, exe = _venv_with(wheel, "ompl", venv), venv / "bin" / "hybridplan"
    work = tmp_path / "elsewhere"
    work.mkdir()
    # without PYTHONDONTWRITEBYTECODE (this image sets it) the first call leaves the bytecode the next ones load
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONDONTWRITEBYTECODE")}

    def call(*args):
        r = subprocess.run([*map(str, args)], cwd=work, env=env, **run)
        assert r.returncode == 0, (args, r.stderr)
        return r.stdout

    site = call(py, "-c", "import hybridplan, hybridplan.world.catalog as c; print(hybridplan.__file__); "
                          "print(c.data_dir())").split()
    assert all(str(venv) in s for s in site), site
    assert '"reached": true' in call(exe, "plan", "patrol-100x50", "--json")
    assert '"planner": "rrt"' in call(exe, "plan", "patrol-100x50", "--planner", "rrt", "--json")
    call(exe, "sweep", "--planner", "astar", "--scenes", "patrol-100x50", "-p", "heuristic", "octile",
         "euclidean", "--out", work / "sweep", "--no-progress")
    table = (work / "sweep" / "results.csv").read_text().splitlines()
    assert len(table) == 3, table  # a header and two runs
