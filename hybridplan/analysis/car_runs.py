"""The car in motion over many instances: plans tracked by each controller, and closed-loop drives.

Two tables, one row per run, for ``notebooks/drivability.ipynb`` and the benchmarks:

* :func:`tracked_plans`: each (instance, planner variant) is planned once, judged by the drivability report
  (feasible, the body's clearance along the path) and driven by every controller from the start pose, so the
  variants and the controllers are compared on the same instances (paired);
* :func:`closed_loop_runs`: each (query, planner) is driven in the closed loop
  (:func:`hybridplan.driving.closed_loop.drive`) with an obstacle that appears on that planner's own first path,
  so every planner meets the same surprise at the same point of its own route.

Examples
--------
>>> from hybridplan import data_path, load_scene
>>> from hybridplan.analysis.car_runs import tracked_plans
>>> lot = load_scene(data_path("parking-lot.yaml"))
>>> t = tracked_plans([("lot", lot, lot.start, lot.goal)], {"Hybrid A*": "hybrid-astar"},
...                   controllers=("regulated-pure-pursuit",))
>>> t[["planned", "feasible", "regulated-pure-pursuit"]].to_dict("records")
[{'planned': 'reached', 'feasible': True, 'regulated-pure-pursuit': 'reached'}]
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pandas as pd

from ..checks import number
from ..exceptions import ParameterError
from ..driving.closed_loop import drive
from ..driving.tracking import CONTROLLERS, track
from ..planners.problem import Problem
from ..planners.registry import plan
from ..world.shapes import Circle
from ..text import excerpt

__all__ = ["tracked_plans", "closed_loop_runs", "planner_entries", "on_path_point"]


def planner_entries(planners) -> list[tuple[str, str, dict]]:
    """``(label, name, params)`` from a mapping label -> name or (name, params), or a sequence of names."""
    items = planners.items() if isinstance(planners, dict) else ((p, p) for p in planners)
    out = []
    for label, p in items:
        name, params = (p, {}) if isinstance(p, str) else (p[0], dict(p[1]))
        out.append((str(label), name, params))
    return out


def tracked_plans(instances, planners, *, controllers=CONTROLLERS, speed: float = 1.0, dt: float = 0.05,
                  keep_results: bool = False) -> pd.DataFrame:
    """Plan each instance with each planner variant, judge the plan, and drive it with each controller.

    Parameters
    ----------
    instances : sequence of (label, Scene, start, goal)
        The start a pose ``(x, y, heading)``, the goal ``(x, y)`` or a pose; each scene's vehicle is the car.
    planners : mapping label -> name or (name, params)
        The planner variants (the same planner with other parameters is a variant).
    controllers : sequence of str
        :data:`hybridplan.driving.tracking.CONTROLLERS`; each gets a column of its outcome.
    speed, dt : float
        The cruise speed (m/s) and the tracker's step (s).
    keep_results : bool
        Keep the :class:`~hybridplan.planners.result.PlanResult` in column ``result``.

    Returns
    -------
    DataFrame
        One row per (instance, variant): ``instance``, ``planner``, ``planned`` (its outcome), ``feasible``,
        ``length``, ``planning_ms``, ``min_clearance`` and ``p10_clearance`` (the body's smallest and
        10th-percentile clearance along the path, m), ``cusps``, then one column per controller with the tracked
        outcome (empty where nothing was planned) and ``<controller> lateral`` (its largest lateral error, m).
    """
    entries = planner_entries(planners)
    ctrl = [c for c in controllers]
    for c in ctrl:
        if c not in CONTROLLERS:
            raise ParameterError(f"controller must be one of {', '.join(CONTROLLERS)}, got {excerpt(c)}")
    rows = []
    for label, scene, start, goal in instances:
        problem = Problem.from_scene(scene, start=start, goal=goal)
        model = problem.collision()
        for name_label, name, params in entries:
            res = plan(problem, name, **params)
            report = res.feasibility or {}   # none when nothing was planned
            row = {"instance": label, "planner": name_label, "planned": res.outcome, "length": res.length,
                   "planning_ms": res.time_ms, "feasible": bool(res.reached and report.get("feasible", False)),
                   "cusps": report.get("cusps", 0)}
            if res.reached and len(res.points) > 1:
                poses = _poses(res)
                d = model.clearance(poses)
                row.update(min_clearance=float(d.min()), p10_clearance=float(np.percentile(d, 10)))
                for c in ctrl:
                    t = track(res, scene.vehicle, controller=c, speed=speed, dt=dt, collision=model,
                              start_heading=problem.start_heading)
                    row[c], row[f"{c} lateral"] = t["outcome"], t["max_lateral_error"]
            else:
                row.update(min_clearance=math.nan, p10_clearance=math.nan)
            if keep_results:
                row["result"] = res
            rows.append(row)
    return pd.DataFrame(rows)


def _poses(res) -> np.ndarray:
    pts = np.asarray(res.points, dtype=float)
    if pts.shape[1] >= 3:
        return pts[:, :3]
    h = res.arrays.get("heading")
    if h is None:
        seg = np.diff(pts[:, :2], axis=0)
        h = np.r_[np.arctan2(seg[:, 1], seg[:, 0]), math.atan2(seg[-1, 1], seg[-1, 0])]
    return np.column_stack([pts[:, :2], np.asarray(h, dtype=float)[: len(pts)]])


def on_path_point(points, fraction: float) -> tuple[float, float]:
    """The point ``fraction`` of the way along a polyline, by length.

    >>> on_path_point([[0, 0], [10, 0], [10, 10]], 0.75)
    (10.0, 5.0)
    """
    f = number(fraction, "fraction", low=0, high=1)
    pts = np.asarray(points, dtype=float)[:, :2]
    d = np.r_[0.0, np.cumsum(np.hypot(*np.diff(pts, axis=0).T))]
    s = f * d[-1]
    i = int(np.clip(np.searchsorted(d, s, side="right") - 1, 0, len(pts) - 2))
    u = 0.0 if d[i + 1] == d[i] else (s - d[i]) / (d[i + 1] - d[i])
    x, y = pts[i] + u * (pts[i + 1] - pts[i])
    return float(x), float(y)


def closed_loop_runs(scene, planners, *, queries=None, block_at: float = 0.4, block_radius: float = 1.0,
                     appear_s: float = 0.0, controller: str = "regulated-pure-pursuit", **drive_kw) -> pd.DataFrame:
    """Drive every (query, planner) in the closed loop, an obstacle appearing on the planner's own first path.

    Parameters
    ----------
    scene : Scene
        The map, the car and (by default) the query.
    planners : mapping label -> name or (name, params)
    queries : sequence of (start, goal), optional
        Default: the scene's own.
    block_at, block_radius : float
        The disc that appears: centred ``block_at`` of the way along the planner's first plan, of this radius
        (m), there from ``appear_s`` seconds on; the car sees it within ``sensor_range`` (``drive_kw``).
    controller : str
        The tracker's controller.
    **drive_kw
        More arguments of :func:`~hybridplan.driving.closed_loop.drive` (``speed``, ``sensor_range``,
        ``max_deviation``, ``max_replans``).

    Returns
    -------
    DataFrame
        One row per (query, planner): ``outcome``, ``plans`` (the first included), ``reasons`` (why each replan,
        joined by ``+``), ``planning_ms`` (all plans), ``driven_m``, ``time_s``, ``min_clearance`` (the body's,
        over the drive, appeared obstacle included), ``first_plan`` (its outcome; a failed first plan is driven no
        further).
    """
    qs = list(queries) if queries is not None else [(tuple(scene.start), tuple(scene.goal))]
    rows = []
    for qi, (start, goal) in enumerate(qs):
        base = replace(scene, start=tuple(start), goal=tuple(goal), appearing=[])
        base.source = scene.source
        for label, name, params in planner_entries(planners):
            first = plan(Problem.from_scene(base), name, **params)
            row = {"query": qi, "planner": label, "first_plan": first.outcome}
            if not first.reached:
                rows.append({**row, "outcome": "plan_failed", "plans": 1, "reasons": "start",
                             "planning_ms": first.time_ms, "driven_m": 0.0, "time_s": 0.0,
                             "min_clearance": math.nan})
                continue
            x, y = on_path_point(first.points, block_at)
            world = replace(base, appearing=[(float(appear_s), Circle(x, y, float(block_radius)))])
            world.source = scene.source
            run = drive(world, planner=name, planner_params=params, controller=controller, **drive_kw)
            rows.append({**row, "outcome": run["outcome"], "plans": len(run["replans"]),
                         "reasons": "+".join(r["reason"] for r in run["replans"]),
                         "planning_ms": run["planning_ms"], "driven_m": run["driven_m"], "time_s": run["time_s"],
                         "min_clearance": run["min_footprint_clearance"]})
    return pd.DataFrame(rows)
