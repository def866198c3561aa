#!/usr/bin/env python3
"""Benchmark OMPL's planners against hybridplan's A* and D* Lite on paper 000's map.

Every planner solves the same query on ``patrol-100x50`` (100 x 50 cells at
1 m, obstacles dilated by 2 m, start (3, 5), goal (96, 45)) in one process.
The OMPL planners (RRT, RRTConnect, RRT*, PRM, BIT*) run once per seed; A*
and D* Lite are deterministic and run ``--repeats`` times.  For each row the
script prints the median planning time, the median path length, how many runs
reached the goal, the work done (states checked, or nodes expanded) and the
time per unit of work, as one pandas table.

    python benchmarks/bench_ompl.py
    python benchmarks/bench_ompl.py --seeds 20 --iterations 5000 --json ompl.json

Rows
----
rrt, rrtconnect
    ``ompl.geometric.RRT`` / ``RRTConnect`` through
    :func:`hybridplan.planners.sampling.ompl_plan`: they stop at the first solution.
rrtstar, bitstar
    ``RRTstar`` / ``BITstar``, stopped after ``--iterations`` termination
    checks (so that a seed repeats exactly), keeping the best path found.
prm
    ``PRM``, stopped by OMPL at its first solution or after ``--prm-time``
    seconds; its roadmap grows in a second thread, so runs do not repeat.
astar
    :func:`hybridplan.planners.grid_search.astar`, eight directions, octile heuristic,
    compiled with numba.
dstar
    :class:`hybridplan.planners.dstar.DStarLite`, one plan from scratch; compiled with numba.

Notes
-----
Time is ``PlanResult.time_ms``: for OMPL the whole :func:`ompl_plan` call
(building the space and the planner, solving, extracting and checking the
path; OMPL's own solve time is the ``solve ms`` column), for A* and D* Lite the
search and the path.  Clearance measurement and map dilation, common to all,
are not counted.  Every row runs once untimed before it is measured.

OMPL calls a Python function for every state it checks (the grid lookup of
:mod:`hybridplan.planners.sampling`), so its times measure that callback as much as the
algorithms; ``work`` and ``us/work`` separate the two: ``work`` is OMPL's
validity checks (motion checks included) or the search's expanded nodes times
the eight neighbours each one tests.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
from pathlib import Path

import numpy as np
import pandas as pd

import hybridplan
from hybridplan import data_path, load_scene
from hybridplan import compare

SCENE_FILE = "patrol-100x50.yaml"
OMPL_ROWS = ("rrt", "rrtconnect", "rrtstar", "prm", "bitstar")
GRID_ROWS = ("astar", "dstar")


def planner_specs(iterations: int, prm_time: float) -> dict:
    """Label -> (planner name, parameters), in table order."""
    opt = {"iterations": iterations}
    params = {"rrt": {}, "rrtconnect": {}, "rrtstar": opt, "prm": {"time_limit": prm_time}, "bitstar": opt,
              "astar": {"moves": 8, "heuristic": "octile"}, "dstar": {}}
    return {name: (name, params[name]) for name in (*OMPL_ROWS, *GRID_ROWS)}


def run(scene, seeds: list[int], repeats: int, iterations: int, prm_time: float) -> pd.DataFrame:
    """All runs, one row each (a :func:`hybridplan.compare` table)."""
    specs = planner_specs(iterations, prm_time)
    ompl = compare(scene, {k: specs[k] for k in OMPL_ROWS}, seeds=seeds,
                            info_columns=("solve_ms", "validity_checks", "simplified_length"))
    grid = compare(scene, {k: specs[k] for k in GRID_ROWS}, runs=repeats,
                            info_columns=("solve_ms", "validity_checks", "simplified_length"))
    return pd.concat([ompl, grid], ignore_index=True)


def table(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per planner: medians over its runs, and its time relative to A*'s."""
    rows = []
    for name, g in runs.groupby("planner", sort=False):
        ok = g[g["reached"]]
        seeded = g["seed"].notna().all()
        work = ok["validity_checks"].astype(float) if seeded else ok["expanded"].astype(float) * 8
        med = float(g["time_ms"].median())
        rows.append({"planner": name, "runs": len(g), "reached": int(g["reached"].sum()),
                     "median ms": med,
                     "solve ms": float(ok["solve_ms"].astype(float).median()) if seeded else np.nan,
                     "length m": float(ok["length"].median()), "simplified m": float(ok["simplified_length"].median()),
                     "length spread m": float(ok["length"].max() - ok["length"].min()),
                     "work": float(work.median()), "us/work": 1e3 * med / float(work.median())})
    out = pd.DataFrame(rows)
    out["x A* time"] = out["median ms"] / float(out.loc[out["planner"] == "astar", "median ms"].iloc[0])
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20, help="seeds per OMPL planner (default 20)")
    ap.add_argument("--repeats", type=int, default=20, help="timed runs of A* and D* Lite (default 20)")
    ap.add_argument("--iterations", type=int, default=5000,
                    help="termination checks before RRT* and BIT* stop (default 5000)")
    ap.add_argument("--prm-time", type=float, default=1.0, help="PRM's time limit in seconds (default 1)")
    ap.add_argument("--json", help="also write the numbers to this JSON file")
    args = ap.parse_args(argv)
    if args.seeds < 1 or args.repeats < 1 or args.iterations < 1 or not args.prm_time > 0:
        ap.error("--seeds, --repeats, --iterations and --prm-time must be positive")

    scene = load_scene(data_path(SCENE_FILE))
    grid = scene.planning_grid()
    seeds = list(range(1, args.seeds + 1))
    runs = run(scene, seeds, args.repeats, args.iterations, args.prm_time)
    out = table(runs)
    print(f"Planners on {scene.name} ({grid.width}x{grid.height} cells at {grid.resolution:g} m, dilated by "
          f"{scene.dilation:g} m), start {scene.start_xy}, goal {scene.goal_xy}; OMPL: {args.seeds} seeds, "
          f"A* and D* Lite: {args.repeats} runs")
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(out.to_string(index=False, float_format=lambda v: f"{v:.3f}" if abs(v) < 100 else f"{v:.1f}"))
    notes = [
        "median ms: PlanResult.time_ms (OMPL: the whole ompl_plan call; solve ms: OMPL's own solve time).",
        "length m: median raw path length of the runs that reached; simplified m: after OMPL's simplifySolution "
        "(not counted in the time); length spread m: longest minus shortest over the seeds.",
        f"RRT* and BIT* stop after {args.iterations} termination checks; PRM at its first solution or after "
        f"{args.prm_time:g} s (its runs do not repeat: the roadmap grows in a thread).",
        "work: OMPL's validity checks (motion checks included), or the search's expanded nodes x 8 neighbour tests; "
        "us/work = median ms / work, in microseconds: OMPL's per-check cost is a call into Python.",
        "x A* time: median ms over hybridplan A*'s (8 directions, octile, numba-compiled).",
    ]
    print("\nNotes")
    for n in notes:
        print(f"  - {n}")
    if args.json:
        doc = {"scene": scene.name, "seeds": seeds, "repeats": args.repeats, "iterations": args.iterations,
               "prm_time": args.prm_time, "table": out.to_dict("records"),
               "runs": runs.drop(columns=["error"]).astype(object).where(runs.notna(), None).to_dict("records"),
               "notes": notes,
               "versions": {"python": platform.python_version(), "numpy": np.__version__, "pandas": pd.__version__,
                            "hybridplan": hybridplan.__version__}}
        Path(args.json).write_text(json.dumps(doc, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
