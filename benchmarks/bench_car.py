#!/usr/bin/env python3
"""Benchmark Hybrid A* against OMPL's car-like RRT* given 10 s, on PythonRobotics' world, paper 000's map and MovingAI maps.

Problems:

* ``pythonrobotics-60m``: PythonRobotics' Hybrid A* demo world rebuilt as a
  scene at 0.2 m cells (``data/pythonrobotics-60m.yaml``) with its car
  (wheelbase 3.0 m, steering 0.6 rad, R = 4.39 m, may reverse); PythonRobotics
  itself is not on PyPI, and its time on that world, 2.2 to 4.1 s measured by
  the issue that asked for this benchmark, is printed beside ours;
* ``patrol-100x50`` (paper 000's map, 1 m cells, dilated by its 2 m) with the
  scene's own car, which may not reverse (R = 2.078 m, a Dubins car), and
  ``patrol-100x50-rs``, the same car allowed to reverse;
* the MovingAI maps in ``../shared/movingai`` read at 1 m per cell, obstacles
  dilated by 1 m (a robot of radius 0.5 m), ``--queries`` random pairs of free
  cells of one connected region, their straight-line distance in ``--span``
  metres; the start faces the goal, the goal takes any heading; paper 000's
  car allowed to reverse.

Rows per problem:

hybrid-astar
    :mod:`hybridplan.planners.hybrid_astar` with its defaults.  ``warm ms``:
    median of ``--repeats`` runs with the goal's 2-D heuristic cached (a
    replanning query); ``cold ms``: one run on a fresh copy of the grid, which
    also computes that heuristic and the free radius of every cell.
    ``M exp/s``: expansions over the warm time.
RRT*
    OMPL's RRT* in Reeds-Shepp space (Dubins for the car that cannot reverse),
    ``--rrt-time`` seconds per seed (``--seeds`` seeds): the length it ends with.

``ratio`` is Hybrid A*'s length over RRT*'s median; the criterion, fixed before
the run, is a ratio of at most 1.05 on every map.

    python benchmarks/bench_car.py
    python benchmarks/bench_car.py --maps arena --queries 2 --seeds 2 --rrt-time 2 --json car.json
"""

from __future__ import annotations

import argparse
import copy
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
#: PythonRobotics' HybridAStar on its own demo world, pure Python (the issue's measurement, s).
PYTHONROBOTICS_S = (2.2, 4.1)
CRITERION = 1.05


def scene_problems():
    pr = Problem.from_scene(load_scene(data_path("pythonrobotics-60m.yaml")))
    scene = load_scene(data_path("patrol-100x50.yaml"))
    own = Problem.from_scene(scene)
    rs = Problem.from_scene(scene)
    rs.vehicle = Vehicle.from_dict(CAR, radius=scene.robot_radius)
    return [("pythonrobotics-60m", pr), ("patrol-100x50", own), ("patrol-100x50-rs", rs)]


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


def run_hybrid(pb, repeats):
    cold_pb = copy.copy(pb)
    cold_pb.grid = pb.grid.replace()  # no cached heuristic or free radius
    cold = plan(cold_pb, "hybrid-astar")
    runs = [plan(pb, "hybrid-astar") for _ in range(repeats + 1)][1:]
    r = runs[0]
    warm = statistics.median(x.time_ms for x in runs)
    drive = r.feasibility or {}
    return {"planner": "hybrid-astar", "reached": bool(r.reached), "outcome": r.outcome, "warm_ms": warm,
            "cold_ms": cold.time_ms, "length": r.length if r.reached else None, "expanded": int(r.expanded),
            "mexp_s": r.expanded / warm / 1e3 if warm > 0 else math.nan, "cusps": r.info.get("cusps"),
            "drivable": bool(drive.get("feasible")) and not drive.get("footprint_collides")}


def rrt_name(pb):
    return "reeds-shepp-rrtstar" if pb.vehicle.reverse else "dubins-rrtstar"


def run_rrt(pb, seed, seconds):
    r = plan(pb, rrt_name(pb), seed=seed, iterations=10**7, time_budget=seconds)
    return {"planner": rrt_name(pb), "seed": seed, "reached": bool(r.reached), "outcome": r.outcome,
            "time_ms": r.time_ms, "length": r.length if r.reached else None, "cusps": r.info.get("cusps")}


def summary(runs):
    """One row per map: Hybrid A*'s medians over its queries, RRT*'s over queries and seeds, and their ratio."""
    out = []
    for m in dict.fromkeys(r["map"] for r in runs):
        ha = [r for r in runs if r["map"] == m and r["planner"] == "hybrid-astar"]
        rrt = [r for r in runs if r["map"] == m and r["planner"] != "hybrid-astar"]
        ok = [r for r in ha if r["reached"]]
        med = (lambda rows, k: statistics.median(r[k] for r in rows) if rows else math.nan)
        # per query: Hybrid A*'s length over the median of RRT*'s seeds on that query
        ratios = []
        for h in ok:
            lens = [r["length"] for r in rrt if r["query"] == h["query"] and r["reached"]]
            if lens:
                ratios.append(h["length"] / statistics.median(lens))
        out.append({"map": m, "queries": len(ha), "reached": len(ok), "drivable": sum(r["drivable"] for r in ok),
                    "warm ms": med(ok, "warm_ms"), "cold ms": med(ok, "cold_ms"), "expanded": med(ok, "expanded"),
                    "M exp/s": med(ok, "mexp_s"), "length m": med(ok, "length"),
                    "rrt runs": len(rrt), "rrt reached": sum(r["reached"] for r in rrt),
                    "rrt length m": med([r for r in rrt if r["reached"]], "length"),
                    "ratio": statistics.median(ratios) if ratios else math.nan,
                    "worst ratio": max(ratios) if ratios else math.nan})
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--maps", nargs="*", default=list(DEFAULT_MAPS), help="MovingAI maps in shared/movingai")
    ap.add_argument("--queries", type=int, default=3, help="queries per MovingAI map (default 3)")
    ap.add_argument("--span", type=float, nargs=2, default=(20.0, 60.0),
                    help="straight-line start-goal distance of the MovingAI queries, m (default 20 60)")
    ap.add_argument("--seeds", type=int, default=2, help="RRT* seeds per query (default 2)")
    ap.add_argument("--rrt-time", type=float, default=10.0, help="RRT*'s time per run, s (default 10)")
    ap.add_argument("--repeats", type=int, default=5, help="timed warm Hybrid A* runs per query (default 5)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the query choice")
    ap.add_argument("--json", help="also write the numbers to this JSON file")
    args = ap.parse_args(argv)
    if min(args.queries, args.seeds, args.repeats) < 1 or args.rrt_time <= 0:
        ap.error("--queries, --seeds, --repeats and --rrt-time must be positive")
    problems = scene_problems()
    if args.maps and shared_dir() is None:
        print("note: shared/movingai not found: MovingAI maps skipped", file=sys.stderr)
    elif args.maps:
        for name in args.maps:
            problems += movingai_problems(name, args.queries, args.span, args.seed)
    plan(problems[0][1], "hybrid-astar")  # compile / load the kernels before any clock
    runs = []
    for label, pb in problems:
        m = label.split(" ")[0]
        r = run_hybrid(pb, args.repeats)
        runs.append({"map": m, "query": label, **r})
        line = f"{label:<28} hybrid-astar {r['outcome']:>8} {r['warm_ms']:7.1f} ms warm {r['cold_ms']:7.1f} ms cold"
        for s in range(1, args.seeds + 1):
            if rrt_name(pb) in PLANNERS:
                rr = run_rrt(pb, s, args.rrt_time)
                runs.append({"map": m, "query": label, **rr})
                line += f" | rrt* s{s} {rr['length'] or float('nan'):.1f} m"
        print(line, flush=True)
    table = summary(runs)
    print(f"\nHybrid A* (defaults) against OMPL's RRT* given {args.rrt_time:g} s per seed ({args.seeds} seeds). "
          f"Criterion: Hybrid A*'s length at most {CRITERION:g} x RRT*'s median on every map.")
    head = (f"{'map':<20}{'queries':>8}{'reached':>8}{'drivable':>9}{'warm ms':>9}{'cold ms':>9}{'expanded':>9}"
            f"{'M exp/s':>8}{'length m':>9}{'rrt m':>8}{'ratio':>7}{'worst':>7}")
    print(head)
    for t in table:
        print(f"{t['map']:<20}{t['queries']:>8}{t['reached']:>8}{t['drivable']:>9}{t['warm ms']:>9.1f}"
              f"{t['cold ms']:>9.1f}{t['expanded']:>9.0f}{t['M exp/s']:>8.2f}{t['length m']:>9.2f}"
              f"{t['rrt length m']:>8.2f}{t['ratio']:>7.3f}{t['worst ratio']:>7.3f}")
    ok = all(t["ratio"] <= CRITERION for t in table if not math.isnan(t["ratio"]))
    pr = next((t for t in table if t["map"] == "pythonrobotics-60m"), None)
    notes = [f"criterion (median ratio <= {CRITERION:g} on every map): {'met' if ok else 'not met'}"]
    if pr is not None:
        notes.append(f"pythonrobotics-60m: {pr['warm ms']:.1f} ms warm, {pr['cold ms']:.1f} ms cold, against "
                     f"PythonRobotics' {PYTHONROBOTICS_S[0]:g}-{PYTHONROBOTICS_S[1]:g} s: "
                     f"{PYTHONROBOTICS_S[0] * 1e3 / pr['cold ms']:.0f}x faster cold")
    print("\nNotes")
    for n in notes:
        print(f"  - {n}")
    if args.json:
        doc = {"car": CAR, "maps": [p[0] for p in scene_problems()] + list(args.maps), "queries": args.queries,
               "span": list(args.span), "seeds": args.seeds, "rrt_time": args.rrt_time, "repeats": args.repeats,
               "table": table, "runs": runs, "notes": notes,
               "versions": {"python": platform.python_version(), "numpy": np.__version__,
                            "hybridplan": hybridplan.__version__}}
        Path(args.json).write_text(json.dumps(doc, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
