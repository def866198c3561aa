"""What every planner returns: :class:`PlanResult`, with its typed :class:`PathMetrics`.

A planner that finds no path returns a result that says so (``reached=False``
and the reason in ``outcome``); it never raises for that.  The metrics are the
numbers every table in the project is built from (:meth:`PathMetrics.to_row`);
``info`` holds planner-specific extras only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..paths import min_clearance, start_turn_deg, turn_stats

__all__ = ["PlanResult", "PathMetrics", "measure_path", "METRIC_COLUMNS"]


@dataclass(frozen=True)
class PathMetrics:
    """The standard measurements of one planner run.

    Attributes
    ----------
    reached : bool
    outcome : str
    length : float
        Metres along the path found; ``nan`` when the goal was not reached
        (the length of what a failed run drove stays ``PlanResult.length``).
    turning_points : int
        Vertices where the heading changes (paper 001's inflection points).
    sharp_turns : int
        Vertices turning by more than ``sharp_deg`` (30 by default: the
        improved APF's steering limit per step, paper 000, eq. 7).
    max_turn_deg : float
        The largest heading change at one vertex (``nan`` without a path).
    heading_reversals : int
        Sign changes between successive turns above 10 degrees (weaving).
    start_turn_deg : float
        From the start pose's heading to the first move (``nan`` without a heading).
    min_clearance : float
        Metres from the path to the nearest *real* obstacle (``nan`` without a path).
    feasible : bool
        The problem's vehicle can drive the path (:func:`hybridplan.driving.feasibility`):
        curvature within its turning radius, no cusp or turn in place it cannot make,
        its footprint clear of the real obstacles.  False without a path.
    max_curvature : float
        The path's largest curvature (1/m; ``inf`` at a polyline's corner, ``nan`` without a path).
    expanded : int
        The planner's effort, counted in ``effort_unit``.
    effort_unit : str
        What ``expanded`` counts: ``"nodes"``, ``"states"`` (cell and heading),
        ``"steps"`` (potential-field steps), ``"validity checks"`` (OMPL), ...
    time_ms : float
        The planner's own wall-clock time.
    """

    reached: bool
    outcome: str
    length: float
    turning_points: int
    sharp_turns: int
    max_turn_deg: float
    heading_reversals: int
    start_turn_deg: float
    min_clearance: float
    feasible: bool
    max_curvature: float
    expanded: int
    effort_unit: str
    time_ms: float

    def to_row(self) -> dict:
        """The metrics as one table row (column name -> value), in :data:`METRIC_COLUMNS` order."""
        return {name: getattr(self, name) for name in METRIC_COLUMNS}


#: The columns :meth:`PathMetrics.to_row` gives, in order.
METRIC_COLUMNS = tuple(PathMetrics.__dataclass_fields__)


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
        World ``(x, y)`` of the path (or of what was driven), metres.
    length : float
        Length of ``points`` in metres (``nan`` when there are none).
    expanded : int
        The planner's effort count (nodes, states, steps, ...; the
        registry's spec names the unit, and ``metrics.effort_unit`` says it).
    time_ms : float
        Wall-clock time spent planning.
    info : dict
        Planner-specific extras (parameters, switch point, ...), serialised
        by :meth:`to_dict`.
    arrays : dict
        Large planner-specific arrays (the searched cells, a potential
        field, ...), kept for plots and not serialised.
    metrics : PathMetrics or None
        Set by :func:`hybridplan.plan` (which knows the real obstacles and the
        effort unit); ``None`` from the grid-level functions.
    feasibility : dict or None
        The drivability report under the problem's vehicle
        (:func:`hybridplan.driving.feasibility`), set by :func:`hybridplan.plan`
        when there is a path.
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
    metrics: PathMetrics | None = None
    feasibility: dict | None = None

    def __bool__(self) -> bool:
        return self.reached

    def __repr__(self):
        return (f"PlanResult(planner={self.planner!r}, reached={self.reached}, outcome={self.outcome!r}, "
                f"length={self.length:.4g}, cells={len(self.cells)}, expanded={self.expanded}, "
                f"time_ms={self.time_ms:.3g})")

    def to_dict(self, ndigits: int = 6) -> dict:
        """JSON-ready mapping (``nan`` becomes ``None``; numbers rounded to ``ndigits``).

        The metrics, when set, come at the top level beside the path.
        """

        def num(v):
            v = float(v)
            return None if not math.isfinite(v) else round(v, ndigits)

        out = {
            "planner": self.planner,
            "reached": bool(self.reached),
            "outcome": self.outcome,
            "length": num(self.length),
            "expanded": int(self.expanded),
            "time_ms": num(self.time_ms),
        }
        if self.metrics is not None:
            m = self.metrics.to_row()
            for k in ("reached", "outcome", "length", "expanded", "time_ms"):
                m.pop(k)
            out.update({k: _jsonable(v, num) for k, v in m.items()})
        out["path"] = [[num(x), num(y)] for x, y in np.asarray(self.points, dtype=float)]
        out["cells"] = [[int(r), int(c)] for r, c in np.asarray(self.cells)]
        out.update({k: _jsonable(v, num) for k, v in self.info.items()})
        return out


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


def measure_path(result: PlanResult, *, clearance_fn=None, step: float = 0.05, effort_unit: str = "",
                 start_heading: float | None = None, sharp_deg: float = 30.0,
                 feasibility: dict | None = None) -> PathMetrics:
    """The :class:`PathMetrics` of a result.

    ``clearance_fn`` maps ``(N, 2)`` world points to the distance to the real
    obstacles (``Scene.clearance``); the path is sampled every ``step``
    metres for ``min_clearance``.  ``feasibility`` is the path's drivability
    report, whose clearance (measured the same way) is taken when given.

    Examples
    --------
    >>> import numpy as np
    >>> from hybridplan.planners.result import PlanResult, measure_path
    >>> r = PlanResult("toy", True, "reached", points=np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]), length=2.0)
    >>> m = measure_path(r, effort_unit="nodes")
    >>> m.length, m.turning_points, m.max_turn_deg, m.sharp_turns
    (2.0, 1, 90.0, 1)
    """
    pts = np.asarray(result.points, dtype=float).reshape(-1, 2)
    moved = len(pts) > 0
    turns = turn_stats(pts, sharp_deg) if moved else {"turning_points": 0, "sharp_turns": 0,
                                                       "max_turn_deg": math.nan, "heading_reversals": 0}
    return PathMetrics(
        reached=bool(result.reached),
        outcome=str(result.outcome),
        length=float(result.length) if result.reached else math.nan,
        **turns,
        start_turn_deg=start_turn_deg(pts, start_heading),
        min_clearance=(feasibility["min_clearance"] if feasibility is not None
                       else min_clearance(pts, clearance_fn, step) if (moved and clearance_fn is not None) else math.nan),
        feasible=bool(feasibility["feasible"]) if (feasibility is not None and result.reached) else False,
        max_curvature=float(feasibility["max_curvature"]) if feasibility is not None else math.nan,
        expanded=int(result.expanded),
        effort_unit=effort_unit,
        time_ms=float(result.time_ms),
    )
