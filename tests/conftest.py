"""Shared fixtures for the hybridplan test suite.

* ``shared_dir``: the project's ``shared/`` folder (``$HYBRIDPLAN_SHARED``, or
  ``../shared`` next to the repository root); tests that need it are skipped
  when it is absent.
* ``movingai_pair``: parametrised over every ``.map`` / ``.map.scen`` pair in
  ``shared/movingai/`` (one skipped case when there is none).
* The ``slow`` marker: tests marked with it are skipped unless ``--runslow`` is
  given, ``HYBRIDPLAN_RUN_SLOW=1`` is set, or they are selected with ``-m slow``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
from hypothesis import settings

# test modules import shared oracles from tests/oracles.py (the import mode keeps tests/ off the path)
sys.path.insert(0, str(Path(__file__).resolve().parent))

from hybridplan.repro.reproduce import shared_dir as shared_dir_lookup



# No example database: the suite writes nothing outside tests; deadline off for numba's first-call JIT.  The default
# profile is derandomized, so a run of the suite is repeatable (CI passes or fails on the code, not the draw);
# HYPOTHESIS_PROFILE=explore draws new examples on every run, to hunt for counterexamples.
settings.register_profile("hybridplan", database=None, deadline=None, derandomize=True)
settings.register_profile("explore", database=None, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "hybridplan"))


def find_shared_dir() -> Path | None:
    """The shared folder, or None when it does not exist (the library's own lookup)."""
    d = shared_dir_lookup()
    return d.resolve() if d is not None else None


def movingai_pairs() -> list[tuple[Path, Path]]:
    shared = find_shared_dir()
    if shared is None or not (shared / "movingai").is_dir():
        return []
    out = []
    for m in sorted((shared / "movingai").glob("*.map")):
        scen = m.with_name(m.name + ".scen")
        if scen.is_file():
            out.append((m, scen))
    return out


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False,
                     help="also run tests marked slow (e.g. every row of every MovingAI scenario file)")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long-running test, skipped unless --runslow (or -m slow)")
    if getattr(config.option, "nbval_kernel_name", None) == "hybridplan-preloaded":
        _provide_preloaded_kernel(config)


def _provide_preloaded_kernel(config) -> None:
    """Make the kernel spec ``--nbval-kernel-name hybridplan-preloaded`` names findable (dev.py test passes it).

    nbval then runs each notebook in this interpreter's kernel, forked from a process that has imported the
    scientific stack once (hybridplan/repro/kernels.py) instead of importing it again in every notebook.
    """
    import shutil
    import tempfile

    from hybridplan.repro.kernels import provisioner_registered, write_kernel_spec

    if not provisioner_registered():  # the notebooks still run, each in a kernel of its own
        config.issue_config_time_warning(pytest.PytestConfigWarning(
            "the hybridplan-preloaded kernel provisioner is not registered here; nbval runs each notebook in a "
            "kernel of its own (reinstall the package to fix)"), stacklevel=2)
        config.option.nbval_kernel_name, config.option.nbval_current_env = None, True
        return
    folder = tempfile.mkdtemp(prefix="hybridplan-kernels-")
    write_kernel_spec(folder)
    os.environ["JUPYTER_PATH"] = os.pathsep.join(filter(None, [folder, os.environ.get("JUPYTER_PATH")]))
    config.add_cleanup(lambda: shutil.rmtree(folder, ignore_errors=True))


#: Files and notebooks by how long they ran (``--durations=0`` summed per file, 2 workers), longest first.  xdist
#: (``--dist loadscope --no-loadscope-reorder``, as dev.py runs it) hands each file whole to the next free worker in
#: collection order: starting the long ones first keeps a worker from being left with one at the end (on its own
#: order, by item count, the browser and wheel tests came last, and one worker idled for half a minute).  A stale
#: list costs only balance.
LONGEST_FIRST = ("tests/test_sweep.py", "tests/test_search.py", "tests/test_browser.py", "tests/test_packaging.py",
                 "notebooks/T003_2m_world.ipynb", "notebooks/T000-T1_comparison.ipynb", "notebooks/drivability.ipynb",
                 "notebooks/sweeps.ipynb", "notebooks/T001-F2_astar_directions.ipynb",
                 "notebooks/T000-F7_baselines.ipynb", "notebooks/T004-F1_polynomial.ipynb",
                 "notebooks/T001-E12_fusion.ipynb", "notebooks/T000-F2_apf_traps.ipynb",
                 "notebooks/T000-F13_curve_fitting.ipynb", "notebooks/T000-F4_improved_apf.ipynb",
                 "notebooks/T000-F1_dilation.ipynb", "tests/test_report.py", "tests/test_car_sampling.py")


def _run_order(item) -> int:
    path = item.nodeid.split("::")[0]
    return LONGEST_FIRST.index(path) if path in LONGEST_FIRST else len(LONGEST_FIRST)


def pytest_collection_modifyitems(config, items):
    items.sort(key=_run_order)  # stable: a file's own items keep their order
    if config.getoption("--runslow") or os.environ.get("HYBRIDPLAN_RUN_SLOW") == "1":
        return
    if "slow" in (config.getoption("-m") or "") and "not slow" not in config.getoption("-m"):
        return
    skip = pytest.mark.skip(reason="slow test: run with --runslow, HYBRIDPLAN_RUN_SLOW=1 or -m slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


def pytest_generate_tests(metafunc):
    if "movingai_pair" in metafunc.fixturenames:
        pairs = movingai_pairs()
        if pairs:
            metafunc.parametrize("movingai_pair", pairs, ids=[m.name for m, _ in pairs])
        else:
            metafunc.parametrize("movingai_pair", [pytest.param(
                None, marks=pytest.mark.skip(reason="no shared/movingai/*.map + .map.scen pairs found"))])


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    d = find_shared_dir()
    if d is None:
        pytest.skip("shared folder not found (set HYBRIDPLAN_SHARED or place it at ../shared)")
    return d

