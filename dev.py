#!/usr/bin/env python3
"""Set up hybridplan's environment and run its tasks, with nothing but Python 3.11+.

    python3 dev.py reproduce   # create .venv, install, execute every notebook, write figures/
    python3 dev.py test        # create .venv, install, run the unit tests and nbval on the notebooks
    python3 dev.py bench       # create .venv, install, add the benchmark peers, run the benchmark scripts
    python3 dev.py setup       # only create .venv and install

The virtual environment is ``.venv`` beside this file (``$HYBRIDPLAN_VENV``
overrides it); it is reinstalled only when ``environment.txt`` changes.  The benchmarks' peer libraries
(``benchmarks/requirements.txt``) are added to it only by ``bench``.
Extra arguments after the task go to the tool it runs (pytest, hybridplan).
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import time
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = Path(os.environ.get("HYBRIDPLAN_VENV", ROOT / ".venv"))
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
PY = BIN / ("python.exe" if os.name == "nt" else "python")

# The test command: unit tests and doctests, then the committed notebooks re-executed by nbval.
# One pytest-xdist worker per core and one more: the browser, packaging and sweep tests spend part of their time
# waiting on a browser, an installer or Dask workers, and the extra worker fills it (on two cores, two pairs of
# runs took 2 and 8 % less time than with one worker per core).  Each test file and each notebook stays on one
# worker, in order, and the files start longest first (tests/conftest.py, LONGEST_FIRST).
PYTEST_ARGS = [
    "-m", "pytest", "-p", "no:cacheprovider", "-n", str((os.cpu_count() or 1) + 1), "--dist", "loadscope",
    "--no-loadscope-reorder",
    "tests", "hybridplan",
    # nbval runs each notebook in this environment's kernel, forked from a process that has imported the
    # scientific stack once (hybridplan/repro/kernels.py; tests/conftest.py provides the kernel spec)
    "--nbval", "notebooks", "--nbval-kernel-name", "hybridplan-preloaded",
    "--nbval-sanitize-with", "tests/nbval_sanitize.cfg",
    "--durations=25",  # the slowest tests and notebooks, for keeping the suite within its time
]


def run(cmd, **kw):
    print("+", " ".join(map(str, cmd)), flush=True)
    return subprocess.run([str(c) for c in cmd], cwd=ROOT, **kw).returncode


def setup() -> None:
    if sys.version_info < (3, 11):  # noqa: UP036  (dev.py runs on whatever python3 there is, to say so)
        sys.exit(f"hybridplan needs Python 3.11 or newer; this is {sys.version.split()[0]}")
    req = ROOT / "environment.txt"
    digest = hashlib.sha256(req.read_bytes() + (ROOT / "pyproject.toml").read_bytes()).hexdigest()
    stamp = VENV / ".hybridplan-installed"
    if stamp.exists() and stamp.read_text() == digest and PY.exists():
        return
    if not PY.exists():
        print(f"creating {VENV}", flush=True)
        venv.EnvBuilder(with_pip=True).create(VENV)
    # the pins first, then the package with its declared dependencies held to those pins: a dependency
    # pyproject.toml declares but environment.txt lacks is fetched unpinned and `pip check`, or the
    # packaging test, reports it; an import pyproject.toml does not declare fails tests/test_packaging.py
    install = _installer(req)
    uv = install[1:3] == ["-m", "uv"]
    steps = [
        [*install, "-r", req],
        # built afresh: uv would reuse its cached build of the same version, with the old entry points
        [*install, "--no-build-isolation", *(["--reinstall-package", "hybridplan"] if uv else []), "-c", req,
         "-e", f"{ROOT}[test]"],
        # the same check of every installed distribution's requirements; uv's takes 0.1 s, pip's 4
        ([PY, "-m", "uv", "pip", "check", "--python", PY] if uv
         else [PY, "-m", "pip", "check", "--disable-pip-version-check"]),
    ]
    for cmd in steps:
        if run(cmd) != 0:
            sys.exit("installation failed")
    # bytecode for the environment without the installed packages' own test suites (a third of the files; nothing
    # here imports them): 22-30 s on two cores where uv's --compile-bytecode of every file took 45.  Not lazily by
    # the tasks alone: their first processes start at once and would compile the same modules each.  The exit
    # status is not read: a file that does not compile fails where it is imported, with its own message.
    run([PY, "-m", "compileall", "-q", "-j", "0", "-x", r"[/\\](tests?|testing)[/\\]",
         VENV / ("Lib" if os.name == "nt" else "lib")])
    stamp.write_text(digest)


def _installer(req: Path) -> list:
    """``uv pip install`` into the venv, uv itself pinned in ``req``; plain pip where uv cannot be had.

    uv fetches and unpacks in parallel.  Neither compiles to bytecode: :func:`setup` runs compileall afterwards,
    without the installed packages' own test suites.
    """
    pin = next((line.split("#")[0].strip() for line in req.read_text().splitlines()
                if line.replace(" ", "").lower().startswith("uv==")), None)
    if pin and run([PY, "-m", "pip", "install", "--disable-pip-version-check", "-q", pin]) == 0:
        return [PY, "-m", "uv", "pip", "install", "--python", PY, "-q"]
    print("uv is not available here: installing with pip", flush=True)
    return [PY, "-m", "pip", "install", "--disable-pip-version-check", "-q", "--no-compile"]


def task_env() -> dict:
    """The environment of the tasks' processes: Agg, a fixed hash seed, and bytecode written as modules are imported.

    The set-up compiles the installed packages but not their test suites, nor hybridplan itself (editable), so
    PYTHONDONTWRITEBYTECODE (set on CI) is dropped here: with it every process would compile those from source
    again; without it the first process to import one leaves its bytecode beside it and the others load that.
    """
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONHASHSEED="0")
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def setup_bench() -> None:
    """Add the benchmark peers (``benchmarks/requirements.txt``) to the environment, pinned as environment.txt."""
    req = ROOT / "benchmarks" / "requirements.txt"
    digest = hashlib.sha256(req.read_bytes() + (ROOT / "environment.txt").read_bytes()).hexdigest()
    stamp = VENV / ".hybridplan-bench-installed"
    if stamp.exists() and stamp.read_text() == digest:
        return
    cmd = [*_installer(ROOT / "environment.txt"), "-r", req, "-c", ROOT / "environment.txt"]
    if run(cmd) != 0:
        sys.exit("installation of the benchmark peers failed")
    stamp.write_text(digest)


# numba compiles a kernel on its first call and caches it beside its source (``cache=True``).  On a fresh clone
# every test worker and notebook kernel would compile the same kernels at the same time; compiling them first,
# once, in two processes of about equal work (the Hybrid A* kernels take 20 s, D* Lite's 4 s and the potential field's
# 5 s; the rest as long, 12 s of it astar_many's loops, which LLVM optimises again with the search kernels they
# call), leaves them all a cache to load.  Two runs from an empty cache took 26-35 s so, 39 s with the potential
# field in the second process.
_WARM = "import hybridplan.planners; from hybridplan.planners.warmup import warm_up; warm_up({groups})"
KERNEL_JOBS = (
    _WARM.format(groups='"hybrid astar", "dstar", "potential field"'),
    # with the other searches: the paths, tracking, Bezier and shape-distance kernels (polyline sampling on a
    # writable and a read-only array, which numba compiles apart), and matplotlib's font cache, which every fresh
    # kernel would otherwise start on
    _WARM.format(groups='"grid search", "grid search heap", "grid batch", "grid descent", "motion check"')
    + "; import matplotlib.pyplot; from hybridplan.paths import point_to_polyline_distance; "
      "point_to_polyline_distance([[0.0, 1.0]], [[0.0, 0.0], [1.0, 0.0]]); "
      "from hybridplan.paths import sample_polyline; import numpy as np; line = np.zeros((2, 2)); "
      "sample_polyline(line, 0.5); line.setflags(write=False); sample_polyline(line, 0.5); "
      "from hybridplan.driving import track; from hybridplan.world.vehicle import Vehicle; "
      "track([[0.0, 0.0], [3.0, 0.0]], Vehicle(radius=0.5)); "
      "from hybridplan.smoothing.bezier import Bezier; Bezier([[0.0, 0.0], [1.0, 1.0]])([0.2, 0.8]); "
      "from hybridplan.world.shapes import Rect, shapes_distance; shapes_distance([Rect(0, 0, 1, 1)], [[2.0, 2.0]])",
)


def compile_kernels(env) -> int:
    print("+ compiling the numba kernels (loaded from the cache when they are there)", flush=True)
    t0 = time.monotonic()
    procs = [subprocess.Popen([str(PY), "-c", code], cwd=ROOT, env=env) for code in KERNEL_JOBS]
    code = max(p.wait() for p in procs)
    print(f"  kernels ready in {time.monotonic() - t0:.0f} s", flush=True)
    return code


def main(argv) -> int:
    task, rest = (argv[0], argv[1:]) if argv else ("help", [])
    if task in ("help", "-h", "--help"):
        print(__doc__)
        return 0
    if task not in ("setup", "test", "reproduce", "bench"):
        print(f"unknown task {task!r}\n{__doc__}", file=sys.stderr)
        return 2
    setup()
    env = task_env()
    if task in ("test", "reproduce") and compile_kernels(env) != 0:
        return 1
    if task == "test":
        code = run([PY, *PYTEST_ARGS, *rest], env=env)
        return 0 if code in (0,) else code
    if task == "reproduce":
        return run([BIN / "hybridplan", "reproduce", *rest], env=env)
    if task == "bench":
        setup_bench()
        # bench_astar.py takes the extra arguments; the others run with their defaults
        code = run([PY, "benchmarks/bench_astar.py", *rest], env=env)
        for script in ("bench_apf.py", "bench_smoothing.py", "bench_ompl.py", "bench_sweep.py", "bench_car.py",
                       "bench_explorer.py"):
            if not code and (ROOT / "benchmarks" / script).exists():
                code = run([PY, f"benchmarks/{script}"], env=env)
        return code
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
