"""Can the car drive what each planner plans?  Plan, smooth, check and track, one row per curve.

For every planner and query, the planned path and each smoothed curve of it
(polyline, Bezier, B-spline) are judged twice under the scene's vehicle:

* on paper, by :func:`hybridplan.driving.feasibility` (curvature against
  ``1 / min_turning_radius``, cusps, turns in place, the footprint against the
  real obstacles), plus the turn the car would have to make at the start from
  the query's heading onto the curve;
* in motion, by :func:`hybridplan.driving.track` (pure pursuit or Stanley on
  the kinematic bicycle model, from the query's start pose): reached,
  collided, or lost, and how far it ran off the curve.

This is the engine of ``notebooks/drivability.ipynb`` and of the drivability
columns of paper 000's reproductions.

Examples
--------
>>> from hybridplan import data_path, load_scene
>>> from hybridplan.analysis.drivability import drivability
>>> scene = load_scene(data_path("patrol-100x50.yaml"))          # paper 000's map and car
>>> t = drivability(scene, {"A*": "astar"}, smoothers=("bspline",))
>>> t[["curve", "planned", "feasible", "tracked"]].to_dict("records")   # grid corners: not on paper
[{'curve': 'raw', 'planned': 'reached', 'feasible': False, 'tracked': 'reached'}, \
{'curve': 'bspline', 'planned': 'reached', 'feasible': False, 'tracked': 'reached'}]
"""

from __future__ import annotations

import math

import pandas as pd

from ..checks import choice
from ..driving.feasibility import feasibility
from ..driving.tracking import CONTROLLERS, track
from ..paths import start_turn_deg
from ..planners.problem import Problem
from ..smoothing.report import smooth
from .comparison import compare

__all__ = ["drivability", "DRIVABILITY_COLUMNS", "SMOOTHERS"]

#: The smoothers of paper 000 (Figs. 13-16), in its order.
SMOOTHERS = ("polyline", "bezier", "bspline")

#: The columns of :func:`drivability`'s table (with ``key`` and ``result``/``tracking`` when kept).
DRIVABILITY_COLUMNS = ("query", "planner", "algorithm", "run", "seed", "planned", "curve", "length", "feasible",
                       "max_curvature", "curvature_limit", "violations", "first_violation", "cusps",
                       "turns_in_place", "footprint_collides", "start_turn_deg", "tracked", "track_collided",
                       "max_lateral_error", "mean_lateral_error", "track_time_s")


_REPORT_KEYS = ("feasible", "max_curvature", "curvature_limit", "violations", "first_violation", "cusps",
                "turns_in_place", "footprint_collides")


def _tracked(points, problem: Problem, controller, speed, dt, start_heading):
    t = track(points, problem.vehicle, controller=controller, speed=speed, dt=dt, clearance_fn=problem.clearance_fn,
              collision=problem.collision(), start_heading=start_heading)
    return t, {"tracked": t["outcome"], "track_collided": bool(t["collided"]),
               "max_lateral_error": t["max_lateral_error"], "mean_lateral_error": t["mean_lateral_error"],
               "track_time_s": t["time_s"]}


def drivability(scene, planners, *, queries=None, smoothers=SMOOTHERS, controller: str = "pure-pursuit",
                speed: float = 1.0, dt: float = 0.05, seeds=None, keep_results: bool = False, smoother_params=None) -> pd.DataFrame:
    """Plan once per query (seeded planners once per seed), smooth, check and track every curve.

    Parameters
    ----------
    scene : Scene or path
        Its ``vehicle`` is the car judged (``scene.vehicle``).
    planners : sequence of str, or mapping label -> name or (name, params)
        As in :func:`~hybridplan.analysis.comparison.compare`.
    queries : sequence of (start, goal), optional
        Default: the scene's own.  The start's heading is the car's at the start.
    smoothers : sequence of {"polyline", "bezier", "bspline", "poly"}
        Fitted to every path that reaches the goal (paper 000's three by default).
    controller : {"pure-pursuit", "stanley", "regulated-pure-pursuit"}
    speed, dt : float
        The tracked speed (m/s) and the tracker's time step (s).
    seeds : sequence of int, optional
        Of the seeded planners (default ``[1]``).
    keep_results : bool
        Keep the ``PlanResult`` (column ``result``), the fitted curve
        (``smoothed``) and the tracker's report (``tracking``), for figures.
    smoother_params : mapping, optional
        Smoother name -> parameters for :func:`~hybridplan.smoothing.smooth`.

    Returns
    -------
    DataFrame
        One row per (query, planner run, curve): ``curve`` is ``"raw"`` for
        the planned path (read as the planner's spec says: polyline or
        samples) or a smoother's name; the columns of
        :data:`DRIVABILITY_COLUMNS`.  A run that does not reach the goal has
        one ``raw`` row, judged as far as it went, and no tracking.
    """
    from ..world.scene import load_scene

    choice(controller, CONTROLLERS, "controller")
    for m in smoothers:
        choice(m, ("polyline", "bezier", "bspline", "poly"), "smoother")
    scene = scene if not isinstance(scene, str) and hasattr(scene, "vehicle") else load_scene(scene)
    base = Problem.from_scene(scene)
    table = compare(scene, planners, queries=queries, runs=1, seeds=list(seeds) if seeds is not None else [1],
                    keep_results=True, warm_up=True)
    sp = dict(smoother_params or {})
    qs = list(queries) if queries is not None else [(base.start.as_tuple(), base.goal.as_tuple())]
    rows = []
    for _, run in table.iterrows():
        res = run["result"]
        problem = base.with_endpoints(*qs[int(run["query"])])
        heading = problem.start_heading
        ident = {"query": int(run["query"]), "planner": run["planner"], "algorithm": run["algorithm"],
                 "run": int(run["run"]), "seed": run["seed"], "planned": run["outcome"]}
        if res is None or not len(res.points):
            rows.append({**ident, "curve": "raw", "length": math.nan, "result": res})
            continue
        raw = {**ident, "curve": "raw", "length": run["length"], "result": res,
               **{k: res.feasibility[k] for k in _REPORT_KEYS},
               "start_turn_deg": run["start_turn_deg"]}
        if res.reached:
            raw["tracking"], more = _tracked(res, problem, controller, speed, dt, heading)   # with its directions
            raw.update(more)
        rows.append(raw)
        if not res.reached:
            continue
        for m in smoothers:
            sm = smooth(res.points[:, :2], m, collision_grid=problem.grid, clearance_fn=problem.clearance_fn,
                        **sp.get(m, {}))
            # the fitted curve is judged exactly, from its derivatives
            f = feasibility(sm.fitted if sm.fitted is not None else sm.curve, problem.vehicle, kind="samples",
                            clearance_fn=problem.clearance_fn, collision=problem.collision())
            row = {**ident, "curve": m, "length": sm.report["length"], "result": res, "smoothed": sm,
                   **{k: f[k] for k in _REPORT_KEYS},
                   "start_turn_deg": start_turn_deg(sm.curve, heading)}
            row["tracking"], more = _tracked(sm.curve, problem, controller, speed, dt, heading)
            row.update(more)
            rows.append(row)
    keep = list(DRIVABILITY_COLUMNS) + (["result", "smoothed", "tracking"] if keep_results else [])
    return pd.DataFrame(rows).reindex(columns=keep)   # a column no row has (no run reached) is NaN
