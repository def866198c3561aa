#!/usr/bin/env python3
"""Benchmark the explorer's responsiveness, kernel side: from a change to a redrawn figure.

The explorer (``hybridplan.explore``) of paper 000's map (``patrol-100x50``) is
built as in a notebook, on its ipympl canvas; each row changes one thing the way
a widget does (``slider.value = ...``, a goal click, a brush stroke) and times
until the explorer has replanned, updated the metrics panel and the figure has
been redrawn and encoded as the PNG the browser receives.  The target (issue
12) is a median of at most 100 ms for a parameter change with A* and with the
APF.  No browser is attached: the frame goes to a comm with no front end, so
what is timed is all the kernel does; the browser's decoding is not included.

    python benchmarks/bench_explorer.py
    python benchmarks/bench_explorer.py --repeats 40 --json explorer.json

Rows
----
``A*: weight``, ``APF: k_rep``
    A planner parameter's slider moved (the target rows).
``A*: goal click``, ``APF: goal click``
    The goal moved, as a click on the map does.
``A*: dilation``
    The dilation slider: the map's dilated layer changes, so the background is drawn again.
``A*: paint a cell``
    A brush stroke adds an obstacle cell: the scene is rebuilt, the map redrawn.
``replan only (A*)``, ``replan only (APF)``
    :func:`hybridplan.viz.session.replan` alone: the planner, its metrics and drivability, no figure.

A last line counts the replans a 0.5 s slider drag of 50 events causes under
the explorer's throttle (at most one per 0.1 s): what "never replans more often
than the user can see" means here.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import platform
import statistics
import sys
import time
from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd

import hybridplan
from hybridplan import data_path, explore, load_scene
from hybridplan.viz.session import Query, replan

SCENE_FILE = "patrol-100x50.yaml"
TARGET_MS = 100.0


def time_changes(change, values, repeats: int) -> list[float]:
    """Timings (ms) of ``change(v)`` over ``values`` cycled ``repeats`` times, after one untimed call."""
    change(values[-1])
    out = []
    for i in range(repeats):
        t0 = time.perf_counter()
        change(values[i % len(values)])
        out.append((time.perf_counter() - t0) * 1e3)
    return out


def drag_replans(events: int = 50, seconds: float = 0.5) -> tuple[int, float]:
    """Replans caused by ``events`` slider changes spread over ``seconds`` in a running event loop, and the
    drag's wall-clock seconds (longer than ``seconds``: the replans run in the same loop)."""
    ex = explore(data_path(SCENE_FILE), planner="astar")
    count = [0]
    plain = ex.replan

    def counted():
        count[0] += 1
        plain()
    ex.request.fn = counted
    slider = ex.param_widgets["weight"][0]

    async def drag():
        for i in range(events):
            slider.value = 1.0 + 0.5 * (i % 2)
            await asyncio.sleep(seconds / events)
        await asyncio.sleep(2 * ex.request.interval)

    t0 = time.perf_counter()
    asyncio.run(drag())
    return count[0], time.perf_counter() - t0


def run(repeats: int) -> tuple[pd.DataFrame, dict]:
    scene = load_scene(data_path(SCENE_FILE))
    rows = {}
    astar = explore(scene, planner="astar")
    apf = explore(scene, planner="apf")
    for ex in (astar, apf):
        ex.fig.canvas.draw()     # as the browser's first request does

    def param(ex, name):
        return lambda v: setattr(ex.param_widgets[name][0], "value", v)

    rows["A*: weight"] = time_changes(param(astar, "weight"), [1.0, 1.2, 1.5], repeats)
    rows["APF: k_rep"] = time_changes(param(apf, "k_rep"), [80.0, 100.0, 120.0], repeats)
    goals = [(96.0, 45.0), (90.0, 44.0), (94.0, 30.0)]
    rows["A*: goal click"] = time_changes(lambda g: astar.set_goal(*g), goals, repeats)
    rows["APF: goal click"] = time_changes(lambda g: apf.set_goal(*g), goals, repeats)
    rows["A*: dilation"] = time_changes(lambda v: setattr(astar.dilation, "value", v), [2.0, 2.2, 2.4], repeats)
    spots = [(5.0 + (3 * k) % 90, 48.5) for k in range(repeats + 1)]   # along the top edge
    it = iter(spots)
    rows["A*: paint a cell"] = time_changes(lambda _: astar.paint_at(*next(it)), [0], repeats)
    rows["replan only (A*)"] = time_changes(lambda w: replan(scene, Query("astar", params={"weight": w})),
                                            [1.0, 1.2, 1.5], repeats)
    rows["replan only (APF)"] = time_changes(lambda k: replan(scene, Query("apf", params={"k_rep": k})),
                                             [80.0, 100.0, 120.0], repeats)
    table = pd.DataFrame([{"row": name, "median ms": statistics.median(t), "min ms": min(t), "max ms": max(t)}
                          for name, t in rows.items()])
    setup = {"scene": scene.name, "figure_px": [int(v) for v in astar.fig.bbox.size], "times_ms": rows,
             "drag_events": 50, "drag_seconds": 0.5}
    setup["drag_replans"], setup["drag_wall_s"] = drag_replans()
    return table, setup


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=30, help="timed changes per row (default 30)")
    ap.add_argument("--json", help="also write the numbers to this JSON file")
    args = ap.parse_args(argv)
    if args.repeats < 1:
        ap.error("--repeats must be at least 1")
    table, setup = run(args.repeats)
    w, h = setup["figure_px"]
    print(f"Explorer on {setup['scene']} ({w} x {h} px figure): change -> replanned, panel updated, figure redrawn "
          f"and encoded; median of {args.repeats}")
    print(table.to_string(index=False, float_format=lambda v: f"{v:.1f}"))
    for name in ("A*: weight", "APF: k_rep"):
        med = float(table.set_index("row").loc[name, "median ms"])
        print(f"target {name}: median {med:.1f} ms {'<=' if med <= TARGET_MS else '>'} {TARGET_MS:.0f} ms: "
              f"{'met' if med <= TARGET_MS else 'MISSED'}")
    print(f"a drag of {setup['drag_events']} slider events, {setup['drag_seconds']} s apart in all, replanned "
          f"{setup['drag_replans']} times in {setup['drag_wall_s']:.2f} s (the throttle allows one per 0.1 s)")
    if args.json:
        out = {**setup, "repeats": args.repeats, "rows": table.to_dict(orient="records"),
               "versions": {"python": platform.python_version(), "numpy": np.__version__,
                            "matplotlib": matplotlib.__version__, "hybridplan": hybridplan.__version__}}
        Path(args.json).write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
