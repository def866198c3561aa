#!/usr/bin/env python3
"""Benchmark Hybrid A* against OMPL's Reeds-Shepp RRT* for a car on paper 000's map and MovingAI maps.

The car is paper 000's Ackermann robot: wheelbase 1.2 m, largest steering
angle 30 degrees, so a smallest turning radius of 1.2 / tan 30 = 2.078 m, and
it may reverse (both planners plan Reeds-Shepp paths).  Maps:

* ``patrol-100x50`` (paper 000's map, 1 m cells, dilated by its 2 m), its one
  query (start (3, 5) facing +x, goal (96, 45) at any heading);
* the MovingAI maps in ``../shared/movingai`` read at 1 m per cell, obstacles
  dilated by 1 m (a robot of radius 0.5 m, with the neighbours of every wall
  cell blocked), ``--queries`` random pairs of free cells of one connected
  region, their straight-line distance in ``--span`` metres (the ``.scen``
  files' endpoints mostly sit beside walls, inside the dilation); the start
  faces the goal, the goal takes any heading.

Per planner and map the script reports how many runs reached the goal, the
median time to the first solution and the median length of that solution.

    python benchmarks/bench_car.py
    python benchmarks/bench_car.py --maps arena den520d --queries 5 --seeds 3 --json car.json

Rows
----
hybrid-astar
    :mod:`hybridplan.planners.hybrid_astar` with its defaults (72 heading
    bins, reverse and change penalties 2, an analytic expansion every 10
    expansions), ``--budget`` seconds.  It is deterministic and stops at its
    first solution: its time is the median of ``--repeats`` runs.
reeds-shepp-rrtstar
    OMPL's RRT* in Reeds-Shepp space (:mod:`hybridplan.planners.car_sampling`),
    one run per seed.  RRT* keeps improving until its termination checks run
    out and does not report when it first found a path, so the script runs it
    on a ladder of budgets (``--ladder``, termination checks): a seed's runs
    repeat exactly, so the run with the smaller budget is the beginning of the
    run with the larger one, and the first rung that reaches the goal gives the
    time to the first solution (an upper bound, to the ladder's step) and its
    length; ``best m`` is the length at the top rung.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import sys
from pathlib import Path

import numpy as np

import hybridplan
from hybridplan import data_path, load_scene, plan, read_movingai_map
from hybridplan.planners import PLANNERS, Problem
from hybridplan.repro.reproduce import shared_dir
from hybridplan.world.dilation import dilate
from hybridplan.world.grid import random_free_pairs
from hybridplan.world.vehicle import Vehicle

CAR = {"model": "ackermann", "wheelbase": 1.2, "max_steer_deg": 30, "reverse": True}
DEFAULT_MAPS = ("arena", "den520d", "Berlin_0_256")
RRT = "reeds-shepp-rrtstar"


def patrol_problem():
    scene = load_scene(data_path("patrol-100x50.yaml"))
    pb = Problem.from_scene(scene)
    pb.vehicle = Vehicle.from_dict(CAR, radius=scene.robot_radius)
    return [("patrol-100x50", pb)]


def movingai_problems(name, n, span, seed, radius=0.5, dilation=1.0):
    """``n`` queries on a MovingAI map: random pairs of free cells of one 4-connected region of the dilated map
    whose straight-line distance lies in ``span`` (most of the ``.scen`` files' endpoints sit beside walls,
    inside the dilation)."""
    shared = shared_dir()
    raw = read_movingai_map(shared / "movingai" / f"{name}.map")
    grid = dilate(raw, dilation)
    pairs = random_free_pairs(grid, 400 * n, seed=seed)
    dist = np.hypot(*(pairs[:, 0] - pairs[:, 1]).T) * grid.resolution
    pairs = pairs[(dist >= span[0]) & (dist <= span[1])][:n]
    out = []
    for i, (s, g) in enumerate(pairs):
        pb = Problem.from_grid(grid, tuple(s), tuple(g), collision_grid=raw, cells=True, name=name)
        pb.vehicle = Vehicle.from_dict(CAR, radius=radius)
        pb.dilation, pb.robot_radius = dilation, radius
        d = math.hypot(*(s - g)) * grid.resolution
        out.append((f"{name} q{i} ({d:.0f} m)", pb))
    return out


def run_hybrid(pb, repeats, budget):
    runs = [plan(pb, "hybrid-astar", time_budget=budget) for _ in range(repeats)]
    r = runs[0]
    return {"planner": "hybrid-astar", "reached": bool(r.reached), "outcome": r.outcome,
            "first_ms": statistics.median(x.time_ms for x in runs), "length": r.length if r.reached else None,
            "best_length": r.length if r.reached else None, "expanded": int(r.expanded),
            "cusps": r.info.get("cusps"), "analytic": r.info.get("analytic")}


def run_rrt(pb, seed, ladder):
    first, best, total_ms = None, None, 0.0
    for it in ladder:
        r = plan(pb, RRT, seed=seed, iterations=it)
        total_ms += r.time_ms
        if r.reached:
            if first is None:
                first = {"first_ms": r.time_ms, "length": r.length, "first_iterations": it,
                         "cusps": r.info.get("cusps")}
            best = r.length
    row = {"planner": RRT, "seed": seed, "reached": first is not None,
           "outcome": "reached" if first else "no_path", "first_ms": None, "length": None,
           "best_length": best, "ladder_ms": total_ms}
    if first:
        row.update(first)
    return row


def summary(runs):
    out = []
    for (m, name), rows in sorted(_group(runs).items(), key=lambda kv: (kv[0][0], kv[0][1])):
        ok = [r for r in rows if r["reached"]]
        med = (lambda k: statistics.median(r[k] for r in ok) if ok else math.nan)
        out.append({"map": m, "planner": name, "runs": len(rows), "reached": len(ok),
                    "success": len(ok) / len(rows), "first ms": med("first_ms"), "length m": med("length"),
                    "best m": med("best_length"), "cusps": med("cusps")})
    return out


def _group(runs):
    g = {}
    for r in runs:
        g.setdefault((r["map"], r["planner"]), []).append(r)
    return g


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="*", default=list(DEFAULT_MAPS), help="MovingAI maps in shared/movingai")
    ap.add_argument("--queries", type=int, default=4, help="queries per MovingAI map (default 4)")
    ap.add_argument("--span", type=float, nargs=2, default=(20.0, 60.0),
                    help="straight-line start-goal distance of the MovingAI queries, m (default 20 60)")
    ap.add_argument("--seeds", type=int, default=3, help="RRT* seeds per query (default 3)")
    ap.add_argument("--ladder", type=int, nargs="+", default=[150, 300, 600],
                    help="RRT* termination-check budgets, increasing (default 150 300 600)")
    ap.add_argument("--repeats", type=int, default=3, help="timed Hybrid A* runs per query (default 3)")
    ap.add_argument("--budget", type=float, default=5.0, help="Hybrid A*'s time budget, s (default 5)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the query choice")
    ap.add_argument("--json", help="also write the numbers to this JSON file")
    args = ap.parse_args(argv)
    if min(args.queries, args.seeds, args.repeats) < 1 or sorted(args.ladder) != args.ladder:
        ap.error("--queries, --seeds, --repeats must be positive and --ladder increasing")
    have_rrt = RRT in PLANNERS
    if not have_rrt:
        print(f"note: {RRT!r} is not registered: its rows are skipped", file=sys.stderr)
    problems = patrol_problem()
    if args.maps and shared_dir() is None:
        print("note: shared/movingai not found: MovingAI maps skipped", file=sys.stderr)
    elif args.maps:
        for name in args.maps:
            problems += movingai_problems(name, args.queries, args.span, args.seed)
    plan(problems[0][1], "hybrid-astar")  # compile / load the kernels before any clock
    runs = []
    for label, pb in problems:
        m = label.split(" ")[0]
        r = run_hybrid(pb, args.repeats, args.budget)
        runs.append({"map": m, "query": label, **r})
        line = f"{label:<28} hybrid-astar {r['outcome']:>8} {r['first_ms']:8.0f} ms"
        if have_rrt:
            for s in range(1, args.seeds + 1):
                rr = run_rrt(pb, s, args.ladder)
                runs.append({"map": m, "query": label, **rr})
                line += f" | rrt* s{s} {'ok' if rr['reached'] else '--'}"
        print(line, flush=True)
    table = summary(runs)
    print(f"\nCar: Ackermann, wheelbase 1.2 m, 30 deg, R = {1.2 / math.tan(math.radians(30)):.3f} m, may reverse. "
          f"MovingAI maps at 1 m per cell, dilated 1 m.")
    head = f"{'map':<16}{'planner':<22}{'runs':>5}{'reached':>8}{'first ms':>10}{'length m':>10}{'best m':>9}{'cusps':>7}"
    print(head)
    for t in table:
        print(f"{t['map']:<16}{t['planner']:<22}{t['runs']:>5}{t['reached']:>8}{t['first ms']:>10.0f}"
              f"{t['length m']:>10.2f}{t['best m']:>9.2f}{t['cusps']:>7.1f}")
    notes = [
        "first ms: median over the runs that reached of the time to the first solution (PlanResult.time_ms; "
        "Hybrid A*: median of the repeats; RRT*: the run at the first ladder rung that reached).",
        "length m: median length of that first solution; best m: RRT*'s at the top rung (Hybrid A* stops at its first).",
        f"RRT* ladder: {args.ladder} termination checks, seeds 1..{args.seeds}; Hybrid A* budget {args.budget:g} s.",
    ]
    if not have_rrt:
        notes.append(f"{RRT} was not registered: its rows are missing.")
    print("\nNotes")
    for n in notes:
        print(f"  - {n}")
    if args.json:
        doc = {"car": CAR, "maps": ["patrol-100x50", *args.maps], "queries": args.queries, "span": list(args.span),
               "seeds": args.seeds, "ladder": args.ladder, "repeats": args.repeats, "budget": args.budget,
               "table": table, "runs": runs, "notes": notes,
               "versions": {"python": platform.python_version(), "numpy": np.__version__,
                            "hybridplan": hybridplan.__version__}}
        Path(args.json).write_text(json.dumps(doc, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
