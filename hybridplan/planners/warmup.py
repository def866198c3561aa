"""One registry of warm-ups for the compiled (numba) kernels.

A kernel module registers a function that runs its kernels once on a tiny
input (:func:`register_warmup`); a planner calls :func:`warm_up` with the
kernels it uses before its clock starts, so no measured time includes loading
or compiling code.  Each warm-up runs once per process.

Examples
--------
>>> from hybridplan.planners.warmup import warm_up, registered_warmups
>>> "grid search" in registered_warmups()
True
>>> warm_up("grid search")          # loads the A* kernel once; later calls return at once
"""

from __future__ import annotations

import threading
from typing import Callable

from ..exceptions import ParameterError

__all__ = ["register_warmup", "warm_up", "registered_warmups"]

_WARMUPS: dict[str, Callable[[], None]] = {}
_DONE: set[str] = set()
_LOCK = threading.RLock()


def register_warmup(name: str):
    """Decorator: ``fn()`` warms the kernels known as ``name``."""

    def deco(fn):
        _WARMUPS[name] = fn
        return fn

    return deco


def registered_warmups() -> list[str]:
    """Names of the kernels with a registered warm-up."""
    return sorted(_WARMUPS)


def warm_up(*names: str) -> None:
    """Run the named warm-ups (all of them without names), each at most once per process."""
    for name in names or tuple(_WARMUPS):
        if name in _DONE:
            continue
        if name not in _WARMUPS:
            raise ParameterError(f"no warm-up named {name!r}; registered: {registered_warmups()}")
        with _LOCK:
            if name not in _DONE:
                _DONE.add(name)  # first, so a warm-up that calls a planner does not recurse
                _WARMUPS[name]()
