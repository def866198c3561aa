"""What the explorer computes, apart from its widgets: controls from planner specs, one replanning step, its metrics.

Everything here is plain data and plain functions, so the explorer's logic is
tested without a browser:

* :func:`controls_for` turns a :class:`~hybridplan.planners.registry.PlannerSpec`'s
  parameters into control descriptions (:class:`Control`: a slider over the
  parameter's typical range, a number box, a check box or a drop-down), so a
  newly registered planner gets its controls with no explorer code;
* a :class:`Query` is everything the user chose; :func:`replan` runs it (plan,
  smooth, track, force field) into a :class:`Run`, turning every bad choice
  into a one-line message instead of an exception;
* :func:`metrics_lines` and :func:`summary` are what the metrics panel and the
  explorer's text form show; :func:`compare_runs` is the compare mode's table;
* :class:`Throttle` keeps slider drags from replanning more often than a
  figure can be redrawn.

Examples
--------
>>> from hybridplan import data_path, load_scene, get_spec
>>> from hybridplan.viz.session import Query, controls_for, replan, metrics_lines
>>> scene = load_scene(data_path("u-trap.yaml"))
>>> [(c.name, c.widget) for c in controls_for(get_spec("astar"))][:3]
[('moves', 'choice'), ('heuristic', 'choice'), ('weight', 'float-slider')]
>>> run = replan(scene, Query("apf", goal=(85.0, 25.0)))
>>> run.error, run.result.outcome
(None, 'stalled')
>>> dict(metrics_lines(run))["outcome"]
'stalled (goal not reached)'
>>> replan(scene, Query("astar", goal=(51.0, 25.0))).error
'goal (51.0, 25.0) is inside an obstacle'
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..exceptions import HybridPlanError
from ..planners.problem import Problem
from ..planners.registry import PLANNERS, Param, PlannerSpec, get_spec, plan
from ..smoothing import SMOOTHERS, smooth
from ..world.collision import CollisionModel
from ..world.scene import Scene

__all__ = ["Control", "controls_for", "initial_values", "Query", "Run", "replan", "metrics_lines", "summary",
           "compare_runs", "compare_summary", "Throttle", "SMOOTHER_CHOICES", "FIELD_PARAMS",
           "RECORD_PARAM"]

#: The smoother drop-down: "none" and every registered smoother.
SMOOTHER_CHOICES = ("none", *SMOOTHERS)
#: A planner whose parameters include these has a potential field the explorer can draw as arrows.
FIELD_PARAMS = ("k_att", "k_rep", "rho0")
_FIELD_EXTRA = ("repulsion", "m_d", "theta")
#: A planner with this boolean parameter keeps the cells it searched (``arrays["searched"]``) when asked; the
#: explorer asks while the "cells searched" overlay is on and the user has not set it.
RECORD_PARAM = "record_searched"


@dataclass(frozen=True)
class Control:
    """How one planner parameter is edited.

    ``widget`` is ``"float-slider"`` / ``"int-slider"`` (over ``low``..``high``,
    the parameter's typical range, widened to hold ``value``), ``"float"`` /
    ``"int"`` (a number box: no finite range to slide over), ``"bool"``,
    ``"choice"`` (``options``) or ``"text"``.  Float sliders have no ``step``
    (any value in the range: a default such as 30 degrees in radians lies on
    no lattice), int sliders a step of 1.  ``nullable`` controls carry an
    "auto" switch meaning ``None``.
    """

    name: str
    widget: str
    value: object
    low: float | None = None
    high: float | None = None
    step: float | None = None
    options: tuple = ()
    nullable: bool = False
    label: str = ""
    doc: str = ""


def _slider_range(p: Param, value):
    lo, hi = p.typical if p.typical is not None else (p.low, p.high)
    if lo is None or hi is None or not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return None
    if p.typical is None and hi - lo > 1000:   # a safety bound (lengths up to 10 km), not a range to explore: a box
        return None
    if value is not None:
        lo, hi = min(lo, value), max(hi, value)
    # an open end is not a value: stop a thousandth of the range short of it
    if p.low_open and p.low is not None and lo <= p.low:
        lo = p.low + (hi - lo) / 1000
    if p.high_open and p.high is not None and hi >= p.high:
        hi = p.high - (hi - lo) / 1000
    return float(lo), float(hi)


def control_for(p: Param, value=None) -> Control:
    """The :class:`Control` of one parameter, starting at ``value`` (default: its default)."""
    value = p.default if value is None else value
    label = p.name + (f" ({p.unit})" if p.unit else "")
    common = dict(nullable=p.nullable, label=label, doc=p.doc)
    if p.kind in ("bool", "text"):
        return Control(p.name, p.kind, value, **common)
    if p.kind == "choice":
        return Control(p.name, "choice", value, options=tuple(p.choices), **common)
    rng = _slider_range(p, value)
    if rng is None:
        return Control(p.name, p.kind, value, low=p.low, high=p.high, **common)
    lo, hi = rng
    if p.kind == "int":
        return Control(p.name, "int-slider", value, low=int(math.floor(lo)), high=int(math.ceil(hi)), step=1,
                       **common)
    return Control(p.name, "float-slider", value, low=lo, high=hi, **common)   # no step: any value in the range


def initial_values(spec: PlannerSpec, scene: Scene | None = None) -> dict:
    """The spec's defaults, with the scene file's suggestions for this planner (its ``planner:`` mapping)."""
    values = spec.defaults()
    if scene is not None:
        values.update({k: v for k, v in scene.suggested_params(spec.name).items() if k in values})
    return values


def controls_for(spec: PlannerSpec, scene: Scene | None = None) -> list[Control]:
    """One :class:`Control` per parameter of ``spec``, starting at :func:`initial_values`."""
    values = initial_values(spec, scene)
    return [control_for(p, values[p.name]) for p in spec.params]


@dataclass(frozen=True)
class Query:
    """Everything the user chose: planner and parameters, endpoints, dilation, smoother, overlays."""

    planner: str = "astar"
    params: dict = field(default_factory=dict)
    start: tuple | None = None
    goal: tuple | None = None
    dilation: float | None = None
    smoother: str = "none"
    degree: int = 4
    overlays: frozenset = frozenset()

    def with_(self, **changes) -> "Query":
        return replace(self, **changes)


@dataclass
class Run:
    """What one :func:`replan` gave: the result, its smoothed curve, tracked run and force arrows, or the message why not."""

    query: Query
    result: object = None
    smoothed: object = None
    tracked: dict | None = None
    arrows: tuple | None = None
    error: str | None = None
    notes: list = field(default_factory=list)
    ms: float = 0.0


def _message(e: Exception) -> str:
    return str(e).splitlines()[0] if str(e) else type(e).__name__


def _smoother_params(smoother: str, degree: int) -> dict:
    if smoother == "poly":
        return {"degree": int(degree)}
    if smoother == "bspline":
        return {"order": int(degree)}
    return {}


def force_arrows(problem: Problem, params: dict, per_row: int = 25):
    """``(points, unit vectors)`` of the potential field's force on a lattice, for planners with :data:`FIELD_PARAMS`."""
    from ..planners.potential import force_field

    grid = problem.grid
    x0, x1, y0, y1 = grid.extent
    sp = (x1 - x0) / per_row
    xs, ys = np.meshgrid(np.arange(x0 + sp / 2, x1, sp), np.arange(y0 + sp / 2, y1, sp))
    pts = np.stack([xs.ravel(), ys.ravel()], axis=1)
    pts = pts[~grid.blocked(pts)]
    kw = {k: params[k] for k in FIELD_PARAMS + _FIELD_EXTRA if k in params}
    f = force_field(grid, problem.goal.xy, pts, **kw)
    n = np.hypot(f[:, 0], f[:, 1])
    n[n == 0] = 1.0
    return pts, f / n[:, None]


def replan(scene: Scene, query: Query) -> Run:
    """Run ``query`` on ``scene``: plan, then the smoother, the tracker and the field its overlays ask for.

    Never raises for a bad choice (an endpoint in an obstacle, a parameter out
    of range, an unknown planner): the :class:`Run` carries the message in
    ``error``.  A smoother or tracker that cannot run adds a note and keeps
    the planned path.
    """
    t0 = time.perf_counter()
    run = Run(query)
    try:
        spec = get_spec(query.planner)
        problem = Problem.from_scene(scene, dilation=query.dilation, start=query.start, goal=query.goal)
        params = dict(query.params)
        if "searched" in query.overlays and RECORD_PARAM in spec.param_names and params.get(RECORD_PARAM) is None:
            params[RECORD_PARAM] = True
        run.result = plan(problem, spec.name, **params)
    except HybridPlanError as e:
        run.error = _message(e)
        run.ms = (time.perf_counter() - t0) * 1e3
        return run
    res, overlays = run.result, query.overlays
    path = res.points
    if query.smoother != "none" and len(path) >= 2:
        try:
            with np.errstate(invalid="ignore", divide="ignore"):   # a path that doubles back bends by 0 / 0
                run.smoothed = smooth(path, query.smoother, collision_grid=problem.grid,
                                      clearance_fn=scene.clearance, **_smoother_params(query.smoother, query.degree))
        except HybridPlanError as e:
            run.notes.append(f"smoother: {_message(e)}")
    if "field" in overlays and all(k in res_params(run) for k in FIELD_PARAMS):
        run.arrows = force_arrows(problem, res_params(run))
    if "tracked" in overlays and len(path) >= 2:
        from ..driving.tracking import track

        along = run.smoothed.curve if run.smoothed is not None else res   # a result: its reverse pieces too
        try:
            run.tracked = track(along, scene.vehicle, clearance_fn=scene.clearance,
                                collision=CollisionModel.of_scene(scene),
                                start_heading=problem.start.heading)
        except HybridPlanError as e:
            run.notes.append(f"tracking: {_message(e)}")
    run.ms = (time.perf_counter() - t0) * 1e3
    return run


def res_params(run: Run) -> dict:
    """The parameters the run's planner was given (its defaults and the scene's suggestions included)."""
    spec = PLANNERS.get(run.query.planner)
    return {} if spec is None else {**spec.defaults(), **run.query.params}


def _fmt(v, digits=3, unit=""):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return f"{v:.{digits}g}{unit}" if isinstance(v, float) else f"{v}{unit}"


def metrics_lines(run: Run) -> list[tuple[str, str]]:
    """The metrics panel: (label, text) pairs, or one ``("message", ...)`` pair when the run could not plan."""
    if run.error is not None:
        return [("message", run.error)]
    m = run.result.metrics
    outcome = m.outcome if m.reached else f"{m.outcome} (goal not reached)"
    lines = [
        ("outcome", outcome),
        ("length", _fmt(m.length, 4, " m")),
        ("effort", f"{m.expanded} {m.effort_unit}"),
        ("time", f"{m.time_ms:.3g} ms"),
        ("clearance", _fmt(m.min_clearance, 3, " m")),
        ("turning points", str(m.turning_points)),
        ("largest turn", _fmt(round(m.max_turn_deg, 1), 4, "°")),
        ("drivable", _drivable(run.result.feasibility, m.feasible)),
    ]
    sm = run.smoothed
    if sm is not None:
        r = sm.report
        lines.append(("smoothed", f"{sm.method}: {_fmt(float(r['length']), 4, ' m')}, "
                                  + ("collides" if r["collides"] else "clear of the dilated map")))
    if run.tracked is not None:
        t = run.tracked
        lines.append(("tracked", f"{t['outcome']}, lateral error up to {t['max_lateral_error']:.2g} m"))
    lines.extend(("note", n) for n in run.notes)
    return lines


def _drivable(feas: dict | None, feasible: bool) -> str:
    if feas is None:
        return "no path"
    if feasible:
        return "yes"
    why = []
    if feas["violations"]:
        why.append(f"{feas['violations']} bends tighter than the turning radius")
    if feas["footprint_collides"]:
        why.append("footprint hits an obstacle")
    if feas["cusps"]:
        why.append(f"{feas['cusps']} cusps")
    if feas["turns_in_place"]:
        why.append(f"{feas['turns_in_place']} turns in place")
    return "no: " + ("; ".join(why) or "see the feasibility report")


def _pt(p) -> str:
    return "(" + ", ".join(f"{float(v):.4g}" for v in p) + ")"


def summary(scene: Scene, run: Run | None) -> str:
    """A plain, stable text form of the explorer's state (what ``repr`` and notebooks show)."""
    if run is None:
        return f"Explorer of {scene.name}: not planned yet"
    q = run.query
    start = q.start if q.start is not None else scene.start
    goal = q.goal if q.goal is not None else scene.goal
    head = f"Explorer of {scene.name}: {q.planner} from {_pt(start)} to {_pt(goal)}"
    if q.smoother != "none":
        head += f", smoothed by {q.smoother}"
    body = "; ".join(f"{k} {v}" for k, v in metrics_lines(run) if k != "time")
    return f"{head}\n  {body}"


def compare_runs(scene: Scene, query: Query, planners, params: dict | None = None):
    """Each planner on ``query``'s endpoints and map: ``(runs, table)``.

    ``params`` maps a planner to its parameters (default: its
    :func:`initial_values`); the table (a DataFrame, one row per planner) has
    the outcome, length, effort and its unit, clearance, turning points and
    largest turn, or the message for a planner that could not run.
    """
    import pandas as pd

    params = params or {}
    runs, rows = {}, []
    for name in planners:
        p = params.get(name)
        if p is None:
            p = initial_values(get_spec(name), scene) if name in PLANNERS else {}
        run = runs[name] = replan(scene, query.with_(planner=name, params=p, overlays=frozenset()))
        if run.error is not None:
            rows.append({"planner": name, "outcome": run.error})
            continue
        m = run.result.metrics
        rows.append({"planner": name, "outcome": m.outcome, "length (m)": round(m.length, 3),
                     "effort": m.expanded, "unit": m.effort_unit, "clearance (m)": round(m.min_clearance, 3),
                     "turning points": m.turning_points, "largest turn (°)": round(m.max_turn_deg, 1),
                     "drivable": m.feasible})
    return runs, pd.DataFrame(rows).set_index("planner")


def compare_summary(runs: dict) -> str:
    """One line for a comparison's runs: each planner's outcome and length, or its message."""
    out = []
    for name, run in runs.items():
        if run.error is not None:
            out.append(f"{name}: {run.error}")
        else:
            m = run.result.metrics
            out.append(f"{name} {m.outcome}" + (f" {m.length:.4g} m" if m.reached else ""))
    return "; ".join(out)


class Throttle:
    """Call ``fn`` at most once per ``interval`` seconds; a call in between is kept and made at the end of it.

    The first call of a burst runs at once (a click replans immediately);
    later ones within ``interval`` collapse into one trailing call, so a
    slider drag replans about as often as the figure can be redrawn.  Without
    a running asyncio loop (scripts, tests) every call runs at once.

    Examples
    --------
    >>> calls = []
    >>> t = Throttle(lambda: calls.append(1), interval=0.1)
    >>> t(); t(); len(calls)       # no event loop here: each call runs
    2
    """

    def __init__(self, fn, interval: float = 0.1, clock=time.monotonic):
        self.fn, self.interval, self.clock = fn, float(interval), clock
        self.last = -math.inf
        self.pending = None

    def __call__(self):
        import asyncio

        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:
            loop = None
        now = self.clock()
        if loop is None or (self.pending is None and now - self.last >= self.interval):
            self._fire()
        elif self.pending is None:
            self.pending = loop.call_later(max(self.last + self.interval - now, 0.0), self._fire)

    def _fire(self):
        self.pending = None
        self.last = self.clock()
        self.fn()
