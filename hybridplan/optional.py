"""Optional parts of hybridplan and the extra that installs each.

The core (grids, A*, potential fields, smoothing, the car) needs only what
``pip install hybridplan`` brings. OMPL's planners, sweeps and the notebooks'
stack are extras; using one without it raises :class:`MissingDependencyError`
naming the ``pip install`` line, which the command line prints as its one-line
error.

Examples
--------
>>> from hybridplan.optional import require
>>> require("math", "ompl", "a test").pi > 3
True
>>> require("no_such_module_here", "ompl", "the RRT baseline")
Traceback (most recent call last):
...
hybridplan.exceptions.MissingDependencyError: the RRT baseline needs no_such_module_here, which is not installed: pip install 'hybridplan[ompl]'
"""

from __future__ import annotations

import importlib

from .exceptions import MissingDependencyError

__all__ = ["require", "EXTRAS"]

#: extra -> the top-level modules it provides (as pyproject.toml declares them)
EXTRAS = {
    "ompl": ("ompl",),
    "sweep": ("papermill", "nbformat", "jupyter_client", "ipykernel", "dask", "distributed"),
    "parquet": ("pyarrow",),
    "notebooks": ("papermill", "nbformat", "nbclient", "jupyter_client", "ipykernel", "IPython", "jupyterlab",
                  "ipywidgets", "ipympl"),
}


def require(module: str, extra: str, purpose: str):
    """Import ``module``, or raise :class:`MissingDependencyError` saying which extra installs it."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        top = module.split(".")[0]
        if e.name is not None and e.name.split(".")[0] != top:
            raise  # the module is there but one of its own imports is broken: not ours to rename
        raise MissingDependencyError(f"{purpose} needs {top}, which is not installed: "
                                     f"pip install 'hybridplan[{extra}]'") from None
