#!/usr/bin/env python3
"""Benchmark hybridplan's path smoothers and their report on paper 000's A* path.

Every smoother runs on the same waypoints: the eight-direction A* path of
paper 000's map (``patrol-100x50``: 100 x 50 cells at 1 m, start (3, 5), goal
(96, 45), obstacles grown by 2 m).  Each row is timed ``--repeats`` times
after one untimed warm-up call, and the table gives the median and the
fastest run, in one process, one row after the other.

    python benchmarks/bench_smoothing.py
    python benchmarks/bench_smoothing.py --repeats 50 --json smoothing.json

Rows
----
fit rows (``polyline``, ``bezier ...``, ``bspline ...``, ``poly ...``)
    :func:`hybridplan.smoothing.fit_curve` and sampling the curve at 400
    points: what the ``*_curve`` functions cost.
``poly numpy`` / ``poly normal``
    Paper 004's least-squares polynomials x(s), y(s) by ``numpy.polynomial``
    or by the normal equations (eq. 6), with 0 and 3 refits.
``curve_report``
    :func:`hybridplan.smoothing.curve_report` of the order-4 B-spline against
    the path, with the dilated map and the scene's exact clearance: exact
    curvature on at least 2001 parameter values, turning points, deviation
    both ways, clearance and the collision check.
``smooth (bspline k=4)``
    :func:`hybridplan.smoothing.smooth`: fit, report and sampling together.

Notes
-----
Times are wall-clock (``time.perf_counter``) of single calls in milliseconds.
The path has 109 waypoints, so the one Bezier through every waypoint has
degree 108; its cost is the Bernstein evaluation in ``scipy.interpolate.BPoly``.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import scipy

import hybridplan
from hybridplan import data_path, load_scene
from hybridplan import plan
from hybridplan.smoothing import curve_report, fit_curve, smooth

SCENE_FILE = "patrol-100x50.yaml"
SAMPLES = 400

#: Row name -> (method, parameters) for the fit rows.
FITS = {
    "polyline": ("polyline", {}),
    "bezier (every waypoint)": ("bezier", {}),
    "bezier (pieces of degree 3)": ("bezier", {"segment": 3}),
    "bspline k=4 control": ("bspline", {"order": 4, "fit": "control"}),
    "bspline k=4 lsq": ("bspline", {"order": 4, "fit": "lsq"}),
    "bspline k=6 control": ("bspline", {"order": 6, "fit": "control"}),
    "poly numpy d=9": ("poly", {"degree": 9, "solver": "numpy"}),
    "poly numpy d=9, 3 refits": ("poly", {"degree": 9, "solver": "numpy", "refits": 3}),
    "poly normal d=9": ("poly", {"degree": 9, "solver": "normal"}),
    "poly normal d=9, 3 refits": ("poly", {"degree": 9, "solver": "normal", "refits": 3}),
}


def time_call(fn, repeats: int) -> list[float]:
    """``repeats`` timings (ms) of ``fn()``, after one untimed call."""
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return times


def run(repeats: int) -> tuple[pd.DataFrame, dict]:
    """Time every row on the A* path of paper 000's map; the table and the set-up it ran on."""
    scene = load_scene(data_path(SCENE_FILE))
    grid = scene.planning_grid()
    path = plan(scene, "astar").points
    rows = {}
    for name, (method, params) in FITS.items():
        rows[name] = time_call(lambda m=method, p=params: fit_curve(path, m, **p).sample(SAMPLES), repeats)
    spline = fit_curve(path, "bspline", order=4)
    rows["curve_report"] = time_call(
        lambda: curve_report(spline, path, collision_grid=grid, clearance_fn=scene.clearance), repeats)
    rows["smooth (bspline k=4)"] = time_call(
        lambda: smooth(path, "bspline", order=4, collision_grid=grid, clearance_fn=scene.clearance), repeats)
    table = pd.DataFrame([{"row": name, "median ms": statistics.median(t), "min ms": min(t)}
                          for name, t in rows.items()])
    setup = {"scene": scene.name, "waypoints": len(path),
             "path_length_m": float(np.hypot(*np.diff(path, axis=0).T).sum()), "times_ms": rows}
    return table, setup


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=30, help="timed runs per row (default 30)")
    ap.add_argument("--json", help="also write the numbers to this JSON file")
    args = ap.parse_args(argv)
    if args.repeats < 1:
        ap.error("--repeats must be at least 1")

    table, setup = run(args.repeats)
    print(f"Smoothers on the A* path of {setup['scene']} ({setup['waypoints']} waypoints, "
          f"{setup['path_length_m']:.1f} m); median of {args.repeats} runs, curves sampled at {SAMPLES} points")
    print(table.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    if args.json:
        out = {**setup, "repeats": args.repeats, "samples": SAMPLES, "rows": table.to_dict(orient="records"),
               "versions": {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
                            "hybridplan": hybridplan.__version__}}
        Path(args.json).write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
