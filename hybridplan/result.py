"""The result every planner returns."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["PlanResult", "polyline_length"]


def polyline_length(points) -> float:
    """Sum of the segment lengths of an ``(N, 2)`` polyline (0 for fewer than two points)."""
    p = np.asarray(points, dtype=float)
    if len(p) < 2:
        return 0.0
    return float(np.hypot(*np.diff(p, axis=0).T).sum())


@dataclass
class PlanResult:
    """What a planner did.

    A planner that finds no path returns a result with ``reached=False`` and
    says why in ``outcome``; it does not raise.

    Attributes
    ----------
    planner : str
        Name of the planner (``"astar"``, ...).
    reached : bool
        True only if the path ends at the goal.
    outcome : str
        ``"reached"``, ``"no_path"``, or a planner-specific reason.
    cells : ndarray of int, shape (N, 2)
        ``(row, col)`` of each path cell, start first (grid planners).
    points : ndarray of float, shape (N, 2)
        World ``(x, y)`` of the path, metres.
    length : float
        Path length in metres (``nan`` when no path).
    expanded : int
        Nodes expanded (grid search) or steps taken.
    time_ms : float
        Wall-clock time spent planning.
    info : dict
        Planner-specific extras (parameters, switch point, ...), serialised
        by :meth:`to_dict`.
    arrays : dict
        Large planner-specific arrays (the searched cells, a potential
        field, ...), kept for plots and not serialised.
    """

    planner: str
    reached: bool
    outcome: str
    cells: np.ndarray = field(default_factory=lambda: np.empty((0, 2), dtype=np.int64))
    points: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    length: float = math.nan
    expanded: int = 0
    time_ms: float = 0.0
    info: dict = field(default_factory=dict)
    arrays: dict = field(default_factory=dict, repr=False)

    def __bool__(self) -> bool:
        return self.reached

    def __repr__(self):
        return (f"PlanResult(planner={self.planner!r}, reached={self.reached}, outcome={self.outcome!r}, "
                f"length={self.length:.4g}, cells={len(self.cells)}, expanded={self.expanded}, "
                f"time_ms={self.time_ms:.3g})")

    def to_dict(self, ndigits: int = 6) -> dict:
        """JSON-ready mapping (``nan`` becomes ``None``; numbers rounded to ``ndigits``)."""

        def num(v):
            v = float(v)
            return None if not math.isfinite(v) else round(v, ndigits)

        return {
            "planner": self.planner,
            "reached": bool(self.reached),
            "outcome": self.outcome,
            "length": num(self.length),
            "expanded": int(self.expanded),
            "time_ms": num(self.time_ms),
            "path": [[num(x), num(y)] for x, y in np.asarray(self.points, dtype=float)],
            "cells": [[int(r), int(c)] for r, c in np.asarray(self.cells)],
            **{k: _jsonable(v, num) for k, v in self.info.items()},
        }


def _jsonable(v, num):
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return num(v)
    if isinstance(v, np.ndarray):
        return _jsonable(v.tolist(), num)
    if isinstance(v, (list, tuple)):
        return [_jsonable(x, num) for x in v]
    if isinstance(v, dict):
        return {str(k): _jsonable(x, num) for k, x in v.items()}
    return v
